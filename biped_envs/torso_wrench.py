"""The upper body's wrench at its embedding point O and the torso mechanisms that emulate it.

Primary source: B. Mohamed, F. Gravez, F. B. Ouezdou, "Emulation of the Human Torso Dynamic Effects During Walking
Gait", IEEE International Workshop on Robot and Human Interactive Communication (RO-MAN), Laboratoire de Robotique
de Paris.  The paper isolates the upper body of a 27-DOF walking manikin (80 kg, 54 kg of it above the waist),
embeds it at O and measures the wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` at O (its Fig. 3); two couplings hold,
``Mx = k1 Fz`` (k1 > 0) and ``Mz = k2 Fx`` (k2 < 0) (its eqs. 1-2), so four components are independent.  Three
mechanisms are studied with the General State Equation (GSE: state ``[q, qd]``, inputs = chosen wrench
components, ``qdd = g(q, qd, u)`` from Newton-Euler at O): RR (inputs My, Mz; Fig. 4, Table 1), RPP (inputs My, Fy,
Fz; Fig. 6, Table 2) and RPPP (inputs My, Fx, Fy, Fz; Fig. 8, Table 3, the one that reproduces all six).

Axes.  The paper uses x = walking direction, y = vertical, z = lateral (a right-handed frame: its RPPP equations
are those of a rotation about +y).  This package uses x forward, y left, z up.  The change of frame is the proper
rotation ``v_pkg = R v_paper`` with ``R = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]`` (x -> x, paper y -> z,
paper z -> -y), applied to forces and to moments alike, so::

    (Fx, Fy, Fz, Mx, My, Mz)_pkg = (Fx, -Fz, Fy, Mx, -Mz, My)_paper

The paper's vertical moment My is this package's Mz, its lateral force Fz is -Fy here, its Mz (about the lateral
axis) is -My here.  Every function below takes and returns wrenches in the package axes; :func:`paper_to_package`
and :func:`package_to_paper` convert (:data:`PAPER_COMPONENT` names the paper component of each package column).

Sign of the wrench.  ``W`` is the wrench that the base (the lower body) exerts ON the upper body at O -- the
paper's convention, in which the vertical force at rest is ``+M g`` -- and also MuJoCo's: a ``force``/``torque``
sensor on a site of body b reads ``cfrc_int[b]``, the wrench b's parent exerts on b's subtree, in the site frame
(moment about the site).  The wrench the upper body exerts on the lower body is ``-W``.

RPPP in this package's axes (joint vector ``q = (q1, q2, q3, q4)``): q1 yaw of the platform about +z at O (the
paper's q1 about +y, the same sense); q2 slider along the platform's x1 axis (fore-aft, mass m3); q3 slider along
z (vertical, m4); q4 slider along the platform's y1 axis (lateral, LEFT positive, m5: the paper's q4 points along
its z1, i.e. to the right, so ``q4_pkg = -q4_paper``).  The yaw axis may be offset horizontally from O by
``(dx, dy)`` (the paper: 0); the platform and all sliders' centres of mass sit at height ``a`` above O at q = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_envs.validation import check_choice, check_positive, check_real

__all__ = [
    "COMPONENTS",
    "DIVERGED_Q",
    "GRAVITY",
    "MECHANISMS",
    "MECHANISM_INPUTS",
    "PAPER_COMPONENT",
    "PAPER_TO_PACKAGE",
    "InverseSolution",
    "NoPeriodicSolution",
    "RPPParams",
    "RPPPParams",
    "RRParams",
    "fit_couplings",
    "mechanism_wrench",
    "package_to_paper",
    "paper_to_package",
    "reproduction_errors",
    "reproduction_table",
    "rpp_wrench",
    "rppp_accelerations",
    "rppp_inverse_momentum",
    "rppp_wrench",
    "rr_wrench",
    "solve_inverse",
]

FloatArray = NDArray[np.float64]
GRAVITY: float = 9.81
#: wrench columns, package axes.
COMPONENTS: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: package column -> (paper component, sign): package value = sign x paper value.
PAPER_COMPONENT: dict[str, tuple[str, float]] = {
    "Fx": ("Fx", 1.0), "Fy": ("Fz", -1.0), "Fz": ("Fy", 1.0),
    "Mx": ("Mx", 1.0), "My": ("Mz", -1.0), "Mz": ("My", 1.0),
}
#: ``v_pkg = PAPER_TO_PACKAGE @ v_paper`` (forces and moments).
PAPER_TO_PACKAGE: FloatArray = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_IDX = {name: i for i, name in enumerate(COMPONENTS)}


def paper_to_package(wrench: ArrayLike) -> FloatArray:
    """``(N, 6)`` wrench in the paper's axes (x walk, y up, z lateral) -> this package's axes (x fwd, y left, z up)."""
    w = np.asarray(wrench, dtype=float)
    r = PAPER_TO_PACKAGE
    return np.concatenate([w[..., :3] @ r.T, w[..., 3:] @ r.T], axis=-1)


def package_to_paper(wrench: ArrayLike) -> FloatArray:
    """Inverse of :func:`paper_to_package`."""
    w = np.asarray(wrench, dtype=float)
    r = PAPER_TO_PACKAGE
    return np.concatenate([w[..., :3] @ r, w[..., 3:] @ r], axis=-1)


# --- parameters ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RPPPParams:
    """RPPP torso emulator (paper Fig. 8, Table 3: a 0.35 m, m1+m2 35 kg, m3 7, m4 5, m5 7 kg, Iy 3 kg m^2).

    Attributes:
        m12: platform mass m1 + m2 (kg), on the yaw axis at height ``a``.
        m3, m4, m5: fore-aft, vertical and lateral slider masses (kg).
        inertia: the paper's Iy -- the sum of the five links' inertias about the vertical (yaw) axis at q = 0
            (kg m^2); here about z.
        a: height of the platform (and of the sliders' centres of mass at q = 0) above O (m).
        offset: horizontal offset (dx, dy) of the yaw axis from O (m); the paper: (0, 0).
        g: gravitational acceleration (m/s^2).
    """

    m12: float = 35.0
    m3: float = 7.0
    m4: float = 5.0
    m5: float = 7.0
    inertia: float = 3.0
    a: float = 0.35
    offset: tuple[float, float] = (0.0, 0.0)
    g: float = GRAVITY

    @property
    def mass(self) -> float:
        return self.m12 + self.m3 + self.m4 + self.m5

    @classmethod
    def scaled(cls, mass: float, a: float, offset: tuple[float, float] = (0.0, 0.0)) -> "RPPPParams":
        """The paper's RPPP scaled to an upper body of ``mass`` (kg) with its CoM ``a`` (m) above O.

        Masses keep the paper's ratios 35 : 7 : 5 : 7 (of 54 kg) and sum to ``mass`` exactly; the yaw inertia
        scales with ``m a^2``: ``I = 3 kg m^2 x (mass a^2) / (54 kg x (0.35 m)^2)`` (the inertia of a body of
        similar shape scales with its mass times the square of its size, and ``a`` is the size here).
        """
        m = check_positive("mass", mass)
        h = check_positive("a", a)
        m3, m4, m5 = 7.0 / 54.0 * m, 5.0 / 54.0 * m, 7.0 / 54.0 * m
        inertia = 3.0 * (m * h * h) / (54.0 * 0.35 * 0.35)
        off = (check_real("offset[0]", offset[0]), check_real("offset[1]", offset[1]))
        return cls(m12=m - m3 - m4 - m5, m3=m3, m4=m4, m5=m5, inertia=inertia, a=h, offset=off)


@dataclass(frozen=True)
class RRParams:
    """RR mechanism (paper Fig. 4, Table 1).  Package axes: q1 yaw about z at O; q2 pitch about the yawed y1 axis
    at A, ``a`` above O (positive leans forward); link 3's CoM G is ``b`` from A along the pitched z axis.

    ``m12`` (links 1 and 2) sits on the yaw axis; ``i2z`` is link 2's inertia about the vertical (the paper's
    I2y); link 3's principal inertias in package order (about its x, y = pitch axis, z) are the paper's
    (I3x, I3z, I3y) = (3, 3, 2) kg m^2.
    """

    a: float = 0.1
    b: float = 0.25
    m12: float = 24.0
    m3: float = 30.0
    i2z: float = 1.0
    i3: tuple[float, float, float] = (3.0, 3.0, 2.0)
    g: float = GRAVITY


@dataclass(frozen=True)
class RPPParams:
    """RPP mechanism (paper Fig. 6, Table 2).  Package axes: q1 yaw about z at O; q2 vertical slider (mass m3) on
    the axis; q3 lateral slider (m4) along the yawed y1 axis (left positive), at height ``a``.  ``inertia`` is the
    paper's Iy (all links about the vertical axis at q = 0)."""

    a: float = 0.35
    m12: float = 35.0
    m3: float = 7.0
    m4: float = 5.0
    inertia: float = 3.0
    g: float = GRAVITY


# --- forward wrenches ------------------------------------------------------------------------------------------


def _cols(x: ArrayLike, n: int, name: str) -> FloatArray:
    arr = np.atleast_2d(np.asarray(x, dtype=float))
    if arr.ndim != 2 or arr.shape[1] != n:
        raise ValueError(f"{name} must have shape (N, {n}), got {np.shape(x)}")
    return arr


def rppp_wrench(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, params: RPPPParams = RPPPParams()) -> FloatArray:
    """``(N, 6)`` wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` (package axes) the base exerts on the RPPP at O, fixed base.

    With ``c, s = cos q1, sin q1``, ``e1 = (c, s, 0)``, ``e2 = (-s, c, 0)`` and, for a slider at ``q e`` on the
    turning platform, the acceleration ``(qdd - q qd1^2) e + (q qdd1 + 2 qd1 qd) (z x e)``::

        Fx = m3 [(qdd2 - q2 qd1^2) c - (q2 qdd1 + 2 qd1 qd2) s] - m5 [(qdd4 - q4 qd1^2) s + (q4 qdd1 + 2 qd1 qd4) c]
        Fy = m3 [(qdd2 - q2 qd1^2) s + (q2 qdd1 + 2 qd1 qd2) c] + m5 [(qdd4 - q4 qd1^2) c - (q4 qdd1 + 2 qd1 qd4) s]
        Fz = (m12 + m3 + m4 + m5) g + m4 qdd3

    -- the paper's Fx, Fy, Fz (its reduced dynamics at O) in these axes (its Fz = -Fy here, its q4 = -q4 here).
    Moments about O (own derivation: ``M = sum_i r_i x m_i (a_i + g z) + I qdd1 z``, with the platform at
    ``p = (dx, dy, a)`` and every body spinning about z only, so the spin terms reduce to ``I qdd1``)::

        Mx = dy Fz - a Fy + g (m3 q2 s + m5 q4 c)
        My = a Fx - dx Fz - g (m3 q2 c - m5 q4 s)
        Mz = dx Fy - dy Fx + I qdd1 + m3 (q2^2 qdd1 + 2 qd1 q2 qd2) + m5 (q4^2 qdd1 + 2 qd1 q4 qd4)

    Mx and My are the lever arm of the platform height (``-a Fy``, ``a Fx``: in the paper's axes ``Mx = a Fz``
    and ``Mz = -a Fx``, the couplings k1 > 0, k2 < 0) plus the gravity moments of the offset sliders.  Mz is the
    paper's My with both slider terms ADDED: the angular momentum about the vertical of a point mass m at radius
    q on the turning platform is ``m q^2 qd1`` for either slider (the paper prints a minus before the m5 term,
    a misprint; ``tests/test_torso.py`` checks both against MuJoCo).
    """
    q, qd, qdd = (_cols(x, 4, n) for x, n in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
    p = params
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    w1, al = qd[:, 0], qdd[:, 0]
    rad3 = qdd[:, 1] - q[:, 1] * w1 * w1  # along e1
    tan3 = q[:, 1] * al + 2.0 * w1 * qd[:, 1]  # along e2
    rad5 = qdd[:, 3] - q[:, 3] * w1 * w1  # along e2
    tan5 = q[:, 3] * al + 2.0 * w1 * qd[:, 3]  # along -e1
    out = np.empty((q.shape[0], 6))
    fx = p.m3 * (rad3 * c - tan3 * s) - p.m5 * (rad5 * s + tan5 * c)
    fy = p.m3 * (rad3 * s + tan3 * c) + p.m5 * (rad5 * c - tan5 * s)
    fz = p.mass * p.g + p.m4 * qdd[:, 2]
    dx, dy = p.offset
    out[:, 0], out[:, 1], out[:, 2] = fx, fy, fz
    out[:, 3] = dy * fz - p.a * fy + p.g * (p.m3 * q[:, 1] * s + p.m5 * q[:, 3] * c)
    out[:, 4] = p.a * fx - dx * fz - p.g * (p.m3 * q[:, 1] * c - p.m5 * q[:, 3] * s)
    out[:, 5] = dx * fy - dy * fx + p.inertia * al + p.m3 * q[:, 1] * tan3 + p.m5 * q[:, 3] * tan5
    return out


def rppp_accelerations(q: ArrayLike, qd: ArrayLike, wrench: ArrayLike,
                       params: RPPPParams = RPPPParams()) -> FloatArray:
    """The RPPP's GSE: ``(N, 4)`` joint accelerations from its four inputs (the paper's My, Fx, Fy, Fz; here Mz,
    Fx, Fz, Fy of the ``(N, 6)`` package-axes ``wrench``; the other two columns are not used).

    Inverting :func:`rppp_wrench` in closed form: the vertical force gives ``qdd3 = (Fz - M g) / m4``; the vertical
    moment gives ``qdd1 = (Mz - dx Fy + dy Fx - 2 qd1 (m3 q2 qd2 + m5 q4 qd4)) / (I + m3 q2^2 + m5 q4^2)``; the
    horizontal force rotated into the platform frame, ``f1 = c Fx + s Fy`` and ``f2 = -s Fx + c Fy``, gives
    ``qdd2 = q2 qd1^2 + (f1 + m5 (q4 qdd1 + 2 qd1 qd4)) / m3`` and ``qdd4 = q4 qd1^2 + (f2 - m3 (q2 qdd1 + 2 qd1
    qd2)) / m5``.
    """
    q, qd, w = _cols(q, 4, "q"), _cols(qd, 4, "qd"), _cols(wrench, 6, "wrench")
    p = params
    dx, dy = p.offset
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    w1 = qd[:, 0]
    out = np.empty_like(q)
    out[:, 2] = (w[:, 2] - p.mass * p.g) / p.m4
    num = w[:, 5] - dx * w[:, 1] + dy * w[:, 0] - 2.0 * w1 * (p.m3 * q[:, 1] * qd[:, 1] + p.m5 * q[:, 3] * qd[:, 3])
    out[:, 0] = num / (p.inertia + p.m3 * q[:, 1] ** 2 + p.m5 * q[:, 3] ** 2)
    f1 = c * w[:, 0] + s * w[:, 1]
    f2 = -s * w[:, 0] + c * w[:, 1]
    out[:, 1] = q[:, 1] * w1 * w1 + (f1 + p.m5 * (q[:, 3] * out[:, 0] + 2.0 * w1 * qd[:, 3])) / p.m3
    out[:, 3] = q[:, 3] * w1 * w1 + (f2 - p.m3 * (q[:, 1] * out[:, 0] + 2.0 * w1 * qd[:, 1])) / p.m5
    return out


def rppp_inverse_momentum(com_offset: ArrayLike, ang_mom_z: ArrayLike, dt: float,
                          params: RPPPParams = RPPPParams(), iterations: int = 20) -> FloatArray:
    """``(N, 4)`` RPPP joint positions from the GSE's first integrals (the inverse problem in closed form).

    The RPPP's inputs are the force and the vertical moment; Newton-Euler at O integrates once to
    ``F - M g z = M c''`` and ``Mz = dL_z / dt`` (``L_z``: angular momentum about the vertical through O; gravity
    has no vertical moment).  So a body with CoM offset ``dc(t)`` (from the emulator's rest CoM ``(dx, dy, a)``)
    and vertical angular momentum ``L_z(t)`` about O has the emulator's four inputs exactly when the emulator's
    CoM and momentum match:

        m3 q2 e1(q1) + m5 q4 e2(q1) = M dc_h,    m4 q3 = M dc_z,
        (I + m3 q2^2 + m5 q4^2) qd1 = L_z - (d x M dc')_z,   d = (dx, dy)

    (the sliders' momentum about the axis is ``m q^2 qd1``, their radial motion has none).  Solved by fixed-point
    iteration on q1 (sliders from the CoM rotated by ``-q1``, ``qd1`` integrated by the trapezoidal rule from 0;
    ``dc'`` by central differences).  No double integration of a force, so no drift: a periodic ``dc``, ``L_z``
    gives periodic joints.

    Args:
        com_offset: ``(N, 3)`` CoM offset ``dc`` (m, package axes) sampled every ``dt`` s.
        ang_mom_z: ``(N,)`` vertical angular momentum about O (kg m^2 / s).
    """
    dc = _cols(com_offset, 3, "com_offset")
    lz = np.asarray(ang_mom_z, dtype=float).reshape(-1)
    step = check_positive("dt", dt)
    p = params
    dx, dy = p.offset
    dcd = np.gradient(dc, step, axis=0)
    h = lz - p.mass * (dx * dcd[:, 1] - dy * dcd[:, 0])
    n = dc.shape[0]
    q = np.zeros((n, 4))
    q[:, 2] = p.mass * dc[:, 2] / p.m4
    for _ in range(iterations):
        c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
        q[:, 1] = p.mass * (c * dc[:, 0] + s * dc[:, 1]) / p.m3
        q[:, 3] = p.mass * (-s * dc[:, 0] + c * dc[:, 1]) / p.m5
        rate = h / (p.inertia + p.m3 * q[:, 1] ** 2 + p.m5 * q[:, 3] ** 2)
        q1 = np.concatenate([[0.0], np.cumsum(0.5 * step * (rate[1:] + rate[:-1]))])
        if np.max(np.abs(q1 - q[:, 0])) < 1e-13:
            q[:, 0] = q1
            break
        q[:, 0] = q1
    return q


def _rigid_bodies_wrench(bodies: list[tuple[float, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]],
                         g: float) -> FloatArray:
    """Newton-Euler at O for rigid bodies ``(m, r, a, I_world, w, alpha)`` (batched): the wrench on them at O.

    ``F = sum m (a + g z)``, ``M = sum [r x m (a + g z) + I alpha + w x (I w)]``.
    """
    n = bodies[0][1].shape[0]
    force, moment = np.zeros((n, 3)), np.zeros((n, 3))
    for m, r, acc, inertia, w, alpha in bodies:
        f = m * (acc + np.array([0.0, 0.0, g]))
        iw = np.einsum("nij,nj->ni", inertia, w)
        force += f
        moment += np.cross(r, f) + np.einsum("nij,nj->ni", inertia, alpha) + np.cross(w, iw)
    return np.concatenate([force, moment], axis=1)


def _diag_world(rot: FloatArray, diag: ArrayLike) -> FloatArray:
    return np.einsum("nij,j,nkj->nik", rot, np.asarray(diag, dtype=float), rot)


def rr_wrench(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, params: RRParams = RRParams()) -> FloatArray:
    """``(N, 6)`` wrench (package axes) on the RR (paper Fig. 4) at O, fixed base, by Newton-Euler.

    Link 3: ``r = (0, 0, a) + b u`` with ``u = Rz(q1) Ry(q2) z = (c1 s2, s1 s2, c2)``, angular velocity
    ``w = qd1 z + qd2 y1`` (``y1 = (-s1, c1, 0)``), ``alpha = qdd1 z + qdd2 y1 + qd1 qd2 (z x y1)``,
    ``a_G = b (alpha x u + w x (w x u))``; link 2 spins about z (``i2z qdd1``); links 1-2 weigh on the axis.
    """
    q, qd, qdd = (_cols(x, 2, n) for x, n in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
    p = params
    n = q.shape[0]
    c1, s1, c2, s2 = np.cos(q[:, 0]), np.sin(q[:, 0]), np.cos(q[:, 1]), np.sin(q[:, 1])
    z = np.tile([0.0, 0.0, 1.0], (n, 1))
    y1 = np.stack([-s1, c1, np.zeros(n)], axis=1)
    u = np.stack([c1 * s2, s1 * s2, c2], axis=1)
    w3 = qd[:, :1] * z + qd[:, 1:2] * y1
    al3 = qdd[:, :1] * z + qdd[:, 1:2] * y1 + (qd[:, 0] * qd[:, 1])[:, None] * np.cross(z, y1)
    acc3 = p.b * (np.cross(al3, u) + np.cross(w3, np.cross(w3, u)))
    r3 = np.array([0.0, 0.0, p.a]) + p.b * u
    rot1 = np.zeros((n, 3, 3))
    rot1[:, 0, 0], rot1[:, 0, 1], rot1[:, 1, 0], rot1[:, 1, 1], rot1[:, 2, 2] = c1, -s1, s1, c1, 1.0
    roty = np.zeros((n, 3, 3))
    roty[:, 0, 0], roty[:, 0, 2], roty[:, 2, 0], roty[:, 2, 2], roty[:, 1, 1] = c2, s2, -s2, c2, 1.0
    rot3 = rot1 @ roty
    zero = np.zeros((n, 3))
    inertia2 = np.zeros((n, 3, 3))
    inertia2[:, 2, 2] = p.i2z
    return _rigid_bodies_wrench([
        (p.m12, np.tile([0.0, 0.0, p.a], (n, 1)), zero, inertia2, qd[:, :1] * z, qdd[:, :1] * z),
        (p.m3, r3, acc3, _diag_world(rot3, p.i3), w3, al3),
    ], p.g)


def rpp_wrench(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, params: RPPParams = RPPParams()) -> FloatArray:
    """``(N, 6)`` wrench (package axes) on the RPP (paper Fig. 6) at O, fixed base: the RPPP of
    :func:`rppp_wrench` without its fore-aft slider (q2 here is the vertical slider, q3 the lateral one).

    The paper's RPP equations (its Fy, Fz, My) carry the same misprinted minus before the lateral slider's term
    of My as its RPPP equations; the angular momentum argument gives a plus here too.
    """
    q, qd, qdd = (_cols(x, 3, n) for x, n in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
    p = params
    four = RPPPParams(m12=p.m12, m3=0.0, m4=p.m3, m5=p.m4, inertia=p.inertia, a=p.a, g=p.g)
    zeros = np.zeros((q.shape[0], 1))

    def embed(x: FloatArray) -> FloatArray:
        return np.concatenate([x[:, :1], zeros, x[:, 1:]], axis=1)

    return rppp_wrench(embed(q), embed(qd), embed(qdd), four)


#: mechanism -> its GSE inputs (package-axes columns of the wrench; the paper's names in the comments).
MECHANISM_INPUTS: dict[str, tuple[str, ...]] = {
    "RR": ("Mz", "My"),  # paper: My (vertical), Mz (lateral axis)
    "RPP": ("Mz", "Fz", "Fy"),  # paper: My, Fy, Fz
    "RPPP": ("Mz", "Fx", "Fz", "Fy"),  # paper: My, Fx, Fy, Fz
}
MECHANISMS: tuple[str, ...] = tuple(MECHANISM_INPUTS)
_FORWARD: dict[str, tuple[Callable[..., FloatArray], int, type]] = {
    "RR": (rr_wrench, 2, RRParams),
    "RPP": (rpp_wrench, 3, RPPParams),
    "RPPP": (rppp_wrench, 4, RPPPParams),
}


def mechanism_wrench(mechanism: str, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                     params: RRParams | RPPParams | RPPPParams | None = None) -> FloatArray:
    """Forward wrench of ``mechanism`` (one of :data:`MECHANISMS`) with its paper parameters by default."""
    check_choice("mechanism", mechanism, MECHANISMS)
    fn, _, default = _FORWARD[mechanism]
    return fn(q, qd, qdd, params if params is not None else default())


def _accelerations(mechanism: str, params: object) -> Callable[[FloatArray, FloatArray, FloatArray], FloatArray]:
    """The GSE ``qdd = g(q, qd, u)`` of ``mechanism`` (``u``: the full (N, 6) wrench, only its inputs used).

    RPPP: closed form (:func:`rppp_accelerations`).  RR, RPP: the Newton-Euler wrench is affine in ``qdd``,
    ``W = W0(q, qd) + J(q) qdd`` with ``J``'s columns ``W(q, qd, e_i) - W0``; the input rows ``S`` give the square
    system ``S J qdd = u - S W0``, solved per sample.
    """
    if mechanism == "RPPP":
        return lambda q, qd, w: rppp_accelerations(q, qd, w, params)  # type: ignore[arg-type]
    fn, n, _ = _FORWARD[mechanism]
    rows = [_IDX[c] for c in MECHANISM_INPUTS[mechanism]]

    def accel(q: FloatArray, qd: FloatArray, w: FloatArray) -> FloatArray:
        zero = np.zeros_like(q)
        w0 = fn(q, qd, zero, params)[:, rows]
        jac = np.stack([fn(q, qd, np.tile(np.eye(n)[i], (q.shape[0], 1)), params)[:, rows] - w0
                        for i in range(n)], axis=2)
        return np.linalg.solve(jac, (w[:, rows] - w0)[:, :, None])[:, :, 0]

    return accel


# --- the inverse problem ---------------------------------------------------------------------------------------


class InverseSolution(NamedTuple):
    """Joint trajectories solved from a wrench series: ``q, qd, qdd`` ``(N, n)``; ``drift`` ``(n,)``: the constant
    acceleration removed by the periodicity enforcement (zero for a consistent periodic input; zeros otherwise)."""

    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    drift: FloatArray


DRIFT_MODES: tuple[str, ...] = ("periodic", "highpass", "none")
#: the periodic iteration counts as diverged once a joint passes this (rad or m) from ``q_mean``
DIVERGED_Q: float = 1e3


class NoPeriodicSolution(RuntimeError):
    """The periodic inverse iteration (``solve_inverse(drift="periodic")``) diverged: the mechanism has no bounded
    periodic motion near ``q_mean`` that reproduces its inputs (e.g. its yaw inertia too small for the vertical
    moment, so the required rotation runs into the nonlinear terms)."""


def solve_inverse(
    wrench: ArrayLike,
    dt: float,
    mechanism: str = "RPPP",
    params: RRParams | RPPParams | RPPPParams | None = None,
    drift: str = "periodic",
    q_mean: ArrayLike | None = None,
    cutoff_hz: float | None = None,
    x0: tuple[ArrayLike, ArrayLike] | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> InverseSolution:
    """Joint trajectories of ``mechanism`` whose wrench at O reproduces its inputs of ``wrench`` (the GSE).

    Args:
        wrench: ``(N, 6)`` package-axes wrench on the upper body at O, sampled every ``dt`` seconds.
        mechanism: ``"RPPP"`` (inputs Mz, Fx, Fz, Fy here = the paper's My, Fx, Fy, Fz), ``"RPP"`` or ``"RR"``.
        params: the mechanism's parameters (default: the paper's tables).
        drift: how the double integration is kept from drifting --
            ``"periodic"``: the window is taken as one period (a whole number of gait periods, uniformly
            sampled): fixed-point iteration ``qdd = g(q, qd, u)`` -> ``q`` by integrating twice in the frequency
            domain, with the mean of ``qdd`` removed (a periodic ``qd`` has a mean-zero derivative; the removed
            mean, returned as ``drift``, absorbs inconsistent input offsets) and the mean of ``q`` set to
            ``q_mean``.  The GSE's linearization at ``(q_mean, 0)``, ``qdd ~ g0 + Gq q + Gv qd``, is moved to the
            left (harmonic balance: ``(-w^2 - i w Gv - Gq) Q(w) = FFT(g - Gq q - Gv qd)`` per frequency), so only
            the nonlinear remainder (Coriolis, centripetal, large-angle terms) is iterated; that also keeps an
            inverted-pendulum gravity term (RR) from diverging.
            ``"highpass"``: forward RK4 from ``q = q_mean``, ``qd = 0`` with a washout ``- wc^2 (q - q_mean) -
            sqrt(2) wc qd`` added to ``qdd`` (``wc = 2 pi cutoff_hz``; a second-order high-pass of the motion).
            ``"none"``: plain forward RK4 (inputs linearly interpolated between samples).
        q_mean: mean joint positions (default zeros); the inputs do not determine them (e.g. the vertical
            slider's offset never shows in the wrench).
        cutoff_hz: the washout cutoff, required with ``drift="highpass"``.
        x0: ``(q0, qd0)``, the initial state of the forward modes (default ``(q_mean, 0)``).
        tol, max_iter: convergence of the periodic iteration (max change of ``q``, m or rad).

    Returns:
        :class:`InverseSolution`.

    Raises:
        NoPeriodicSolution: with ``drift="periodic"``, when the iteration diverges (a joint beyond
            :data:`DIVERGED_Q` from ``q_mean``, or a singular configuration on the way).
    """
    check_choice("mechanism", mechanism, MECHANISMS)
    check_choice("drift", drift, DRIFT_MODES)
    step = check_positive("dt", dt)
    w = _cols(wrench, 6, "wrench")
    _, n, default = _FORWARD[mechanism]
    prm = params if params is not None else default()
    accel = _accelerations(mechanism, prm)
    mean = np.zeros(n) if q_mean is None else np.asarray(q_mean, dtype=float).reshape(n)
    nsamp = w.shape[0]
    if drift == "periodic":
        return _solve_periodic(accel, w, step, mean, tol, max_iter)
    wc = 0.0
    if drift == "highpass":
        if cutoff_hz is None:
            raise ValueError("drift='highpass' needs cutoff_hz (the washout cutoff frequency, Hz)")
        wc = 2.0 * np.pi * check_positive("cutoff_hz", cutoff_hz)

    def f(x: FloatArray, u: FloatArray) -> FloatArray:
        qq, vv = x[:, :n], x[:, n:]
        acc = accel(qq, vv, u) - wc * wc * (qq - mean) - np.sqrt(2.0) * wc * vv
        return np.concatenate([vv, acc], axis=1)

    if x0 is None:
        x = np.concatenate([mean, np.zeros(n)])[None]
    else:
        x = np.concatenate([np.asarray(x0[0], dtype=float).reshape(n), np.asarray(x0[1], dtype=float).reshape(n)])[None]
    states = np.empty((nsamp, 2 * n))
    states[0] = x[0]
    for k in range(nsamp - 1):
        u0, u1 = w[k : k + 1], w[k + 1 : k + 2]
        um = 0.5 * (u0 + u1)
        k1 = f(x, u0)
        k2 = f(x + 0.5 * step * k1, um)
        k3 = f(x + 0.5 * step * k2, um)
        k4 = f(x + step * k3, u1)
        x = x + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        states[k + 1] = x[0]
    q, qd = states[:, :n], states[:, n:]
    qdd = f(states, w)[:, n:]
    return InverseSolution(q, qd, qdd, np.zeros(n))


def _solve_periodic(accel: Callable[[FloatArray, FloatArray, FloatArray], FloatArray], w: FloatArray, step: float,
                    mean: FloatArray, tol: float, max_iter: int) -> InverseSolution:
    nsamp, n = w.shape[0], mean.shape[0]
    omega = 2.0 * np.pi * np.fft.rfftfreq(nsamp, step)
    deriv = 1j * omega
    if nsamp % 2 == 0:
        deriv[-1] = 0.0  # the Nyquist bin has no odd part
    # linearization at the mean state and the mean input (central differences)
    q0, v0, u0 = mean[None], np.zeros((1, n)), w.mean(axis=0, keepdims=True)
    eps = 1e-6
    gq, gv = np.zeros((n, n)), np.zeros((n, n))
    for i in range(n):
        d = np.zeros((1, n))
        d[0, i] = eps
        gq[:, i] = (accel(q0 + d, v0, u0) - accel(q0 - d, v0, u0))[0] / (2.0 * eps)
        gv[:, i] = (accel(q0, v0 + d, u0) - accel(q0, v0 - d, u0))[0] / (2.0 * eps)
    lhs = -(omega**2)[:, None, None] * np.eye(n) - deriv[:, None, None] * gv - gq  # (K, n, n)
    lhs[0] = np.eye(n)
    q = np.tile(mean, (nsamp, 1))
    qd = np.zeros((nsamp, n))
    first = 0.0  # max |q - q_mean| of the first iterate (the linearized solution), for the error message

    def checked_accel(it: int) -> FloatArray:
        """``accel`` at the current iterate, or :class:`NoPeriodicSolution` once it has diverged."""
        reach = float(np.max(np.abs(q - mean)))
        if not np.isfinite(reach) or reach > DIVERGED_Q:
            raise NoPeriodicSolution(f"the periodic inverse iteration diverged at iteration {it} (max |q - q_mean| "
                                     f"= {reach:.3g}, first iterate {first:.3g}): no bounded periodic solution")
        try:
            return accel(q, qd, w)
        except np.linalg.LinAlgError as err:
            raise NoPeriodicSolution(f"the periodic inverse iteration met a singular configuration at iteration "
                                     f"{it} (max |q - q_mean| = {reach:.3g}): {err}") from err

    for it in range(max_iter):
        rhs = checked_accel(it) - q @ gq.T - qd @ gv.T
        spec = np.fft.rfft(rhs, axis=0)
        qspec = np.linalg.solve(lhs, spec[:, :, None])[:, :, 0]
        qspec[0] = mean * nsamp
        q_new = np.fft.irfft(qspec, nsamp, axis=0)
        qd = np.fft.irfft(qspec * deriv[:, None], nsamp, axis=0)
        change = float(np.max(np.abs(q_new - q)))
        q = q_new
        if it == 0:
            first = float(np.max(np.abs(q - mean)))
        if change < tol:
            break
    qdd_raw = checked_accel(it + 1)
    bias = qdd_raw.mean(axis=0)
    return InverseSolution(q, qd, qdd_raw - bias, bias)


# --- couplings and reproduction --------------------------------------------------------------------------------


def _fit_line(x: FloatArray, y: FloatArray) -> tuple[float, float]:
    design = np.stack([x, np.ones_like(x)], axis=1)
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss_tot if ss_tot > 0.0 else float("nan")
    return float(coef[0]), r2


def fit_couplings(wrench: ArrayLike) -> dict[str, float]:
    """Least-squares fits of the paper's couplings (its eqs. 1-2) ``Mx = k1 Fz`` and ``Mz = k2 Fx`` (paper axes).

    From a package-axes ``(N, 6)`` wrench: ``k1`` is the slope of Mx against the paper's lateral force
    ``Fz_paper = -Fy``, ``k2`` the slope of the paper's ``Mz = -My`` against Fx.  Each line has an intercept
    (static moments, e.g. of an off-centre CoM, are not couplings); R^2 is that line's coefficient of
    determination.  The paper finds k1 > 0, k2 < 0; a body whose CoM sits ``h`` above O has k1 = -k2 = h.

    Returns:
        ``{"k1", "k2", "r2_k1", "r2_k2"}``.
    """
    w = _cols(wrench, 6, "wrench")
    k1, r1 = _fit_line(-w[:, 1], w[:, 3])
    k2, r2 = _fit_line(w[:, 0], -w[:, 4])
    return {"k1": k1, "k2": k2, "r2_k1": r1, "r2_k2": r2}


def _relative_rms(model: FloatArray, target: FloatArray) -> FloatArray:
    """Per column: RMS(model - target) / std(target) (std, not RMS: the vertical force's weight would hide the
    error); a column with no variation gets RMS(error) / (1 + |mean|)."""
    err = np.sqrt(np.mean((model - target) ** 2, axis=0))
    std = np.std(target, axis=0)
    scale = np.where(std > 1e-12, std, 1.0 + np.abs(np.mean(target, axis=0)))
    return err / scale


def reproduction_errors(
    wrench: ArrayLike,
    dt: float,
    mechanism: str,
    params: RRParams | RPPParams | RPPPParams | None = None,
    q_mean: ArrayLike | None = None,
    centred: bool = False,
) -> tuple[dict[str, float], InverseSolution]:
    """Solve ``mechanism``'s inverse problem for its inputs of ``wrench`` (``drift="periodic"``), compute its full
    six-component wrench and return the per-component relative RMS error (package component names) with the
    solution.  The error is ``RMS(W_mech - W) / std(W)`` per component: about 0 where the mechanism reproduces the
    component, about 1 or more where it does not.  With ``centred`` each component's mean is removed from both
    first (the dynamic part only: a mechanism's static moments depend on where its axis stands, the paper's at
    O)."""
    _, _, default = _FORWARD[check_choice("mechanism", mechanism, MECHANISMS)]
    prm = params if params is not None else default()
    target = _cols(wrench, 6, "wrench")
    sol = solve_inverse(target, dt, mechanism, prm, drift="periodic", q_mean=q_mean)
    model = mechanism_wrench(mechanism, sol.q, sol.qd, sol.qdd, prm)
    if centred:
        model, target = model - model.mean(axis=0), target - target.mean(axis=0)
    errs = _relative_rms(model, target)
    return {name: float(e) for name, e in zip(COMPONENTS, errs)}, sol


def reproduction_table(
    wrench: ArrayLike,
    dt: float,
    params: Mapping[str, RRParams | RPPParams | RPPPParams] | None = None,
    centred: bool = False,
) -> dict[str, dict[str, float]]:
    """Which components each mechanism reproduces (the paper's sections 4.1-4.3): mechanism -> component ->
    relative RMS error (:func:`reproduction_errors`), for RR, RPP and RPPP with the paper's parameters (or
    ``params[mechanism]``).  Components are named in this package's axes (:data:`PAPER_COMPONENT` maps them);
    ``centred``: see :func:`reproduction_errors`."""
    given = dict(params or {})
    return {m: reproduction_errors(wrench, dt, m, given.get(m), centred=centred)[0] for m in MECHANISMS}

