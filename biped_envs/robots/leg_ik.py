"""Analytic 6-DOF leg inverse kinematics (hip yaw-roll-pitch, knee, ankle pitch-roll).

Leg structure (pelvis frame, zero pose, axes world-aligned)::

    hip yaw (z) at ``hip_offset``
      -> (0, 0, -hip_yaw_to_roll) -> hip roll (x) and hip pitch (y), intersecting at the hip centre H
      -> (0, 0, -thigh)           -> knee pitch (y)
      -> (0, shank_jog, -shank)   -> ankle pitch (y) and ankle roll (x), intersecting at the ankle centre A
      -> ankle_to_sole            -> sole frame (the IK target)

i.e. the sole pose in the pelvis frame is (``Rz, Rx, Ry`` elementary rotations, ``T`` a translation)::

    T(hip_offset) Rz(q1) T(0,0,-d) Rx(q2) Ry(q3) T(0,0,-L1) Ry(q4) T(0,j,-L2) Ry(q5) Rx(q6) T(s)

Signs (TEO's joint tables and the HOAP-3 instruction manual's Table 6.4-1 agree): knee + = flexion, hip pitch + = the
leg swings backward, ankle pitch + = toes down.  One :class:`LegGeometry` describes any such leg; the robots' own
are in their modules:

* TEO: hip yaw 0.092 m above the roll/pitch centre, thigh 0.330, shank 0.300 with a 0.0175 m jog towards the
  mid-line, sole 0.123 m below the ankle (:func:`biped_envs.robots.teo.teo_leg_geometry`);
* HOAP-3: hip yaw, roll and pitch intersecting 0.035 m behind, 0.039 m beside and 0.055 m below the waist joint,
  thigh 0.105, shank 0.105, no jog, sole centre 0.040 m below, 0.014 m ahead of and 0.005 m outward of the ankle
  (:func:`biped_envs.robots.hoap3.hoap3_leg_geometry`; HOAP-3 instruction manual Table 6.1-2 and the SL HOAP-3 foot
  constants).

Closed form.  Without the lateral jog ``j`` this is the classic analytic solution (S. Kajita et al., *Introduction
to Humanoid Robotics*, Springer 2014, sec. 2.5: the hip-ankle vector seen from the foot gives the knee by the law of
cosines, the ankle roll and pitch by two ``atan2``, and the hip yaw-roll-pitch by decomposing the remaining rotation).
The jog is handled exactly, not iteratively: a translation along ``y`` commutes with every pitch rotation, so the jog
can be moved to just above the ankle roll joint.  With ``R`` the sole rotation and ``A`` the ankle centre
(``A = p - R s``), the hip seen from the ankle in the foot frame is::

    r = R^T (H - A) = Rx(-q6) (v - j e_y),   v = (v_x, 0, v_z) = the hip in the ankle-pitch frame (no jog)

so ``v_x = r_x``, ``v_z = sqrt(r_y^2 + r_z^2 - j^2)`` (hip above the ankle, ``v_z > 0``) and, from
``r_z + i r_y = (v_z - i j) exp(i q6)``::

    q6 = atan2(r_y, r_z) + atan2(j, v_z)                                      (ankle roll)
    q4 = acos((|v|^2 - L1^2 - L2^2) / (2 L1 L2))  in [0, pi]                  (knee, flexed branch)
    q5 = atan2(-L1 sin q4, L1 cos q4 + L2) - atan2(v_x, v_z)                   (ankle pitch)
    M  = R Rx(-q6) Ry(-(q4 + q5)) = Rz(q1) Rx(q2) Ry(q3)
    q1 = atan2(-M01, M11),  q2 = atan2(M21, -M01 sin q1 + M11 cos q1),  q3 = atan2(-M20, M22)

Branch: knee flexed (q4 >= 0), hip roll in (-90, 90) deg and the hip above the ankle in the ankle-pitch frame; the
round trip FK -> IK -> FK is exact to rounding for every such configuration.  Joint limits are not applied.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_envs import kernels
from biped_envs.robots import SIDES

__all__ = [
    "LegGeometry",
    "mirrored_leg_geometry",
    "leg_fk",
    "leg_ik",
    "leg_fk_batch",
    "leg_ik_batch",
    "rotation",
]

FloatArray = NDArray[np.float64]
Pose = tuple[ArrayLike, ArrayLike]

_REACH_TOL = 1e-12  # m: rounding slack at full stretch / full fold


@dataclass(frozen=True)
class LegGeometry:
    """Kinematic parameters of one leg (m), in the pelvis frame at the zero pose.

    Attributes:
        hip_offset: hip-yaw axis origin in the pelvis frame.
        hip_yaw_to_roll: drop along -z from the hip-yaw origin to the hip roll/pitch centre.
        thigh: hip centre to knee (along -z at the zero pose).
        shank: knee to ankle centre, vertical part.
        shank_jog: signed lateral (y) offset of the ankle centre from the knee (TEO: towards the mid-line).
        ankle_to_sole: ankle centre to the sole frame origin, in the foot frame.
    """

    hip_offset: tuple[float, float, float]
    hip_yaw_to_roll: float
    thigh: float
    shank: float
    shank_jog: float = 0.0
    ankle_to_sole: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("thigh", "shank"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ValueError(f"LegGeometry.{name}={value!r} must be a positive finite length")
        for name in ("hip_offset", "ankle_to_sole"):
            value = getattr(self, name)
            if len(value) != 3:
                raise ValueError(f"LegGeometry.{name}={value!r} must have 3 components")
            object.__setattr__(self, name, tuple(float(v) for v in value))

    @property
    def hip_centre(self) -> tuple[float, float, float]:
        """Hip roll/pitch centre in the pelvis frame (independent of the hip yaw)."""
        x, y, z = self.hip_offset
        return (x, y, z - self.hip_yaw_to_roll)

    @property
    def max_reach(self) -> float:
        """Largest hip-centre to ankle-centre distance (straight knee)."""
        return math.hypot(self.thigh + self.shank, self.shank_jog)

    @property
    def min_reach(self) -> float:
        """Smallest hip-centre to ankle-centre distance (knee folded completely)."""
        return math.hypot(self.thigh - self.shank, self.shank_jog)


def mirrored_leg_geometry(
    side: str,
    *,
    hip_offset: tuple[float, float, float],
    hip_yaw_to_roll: float,
    thigh: float,
    shank: float,
    ankle_to_sole: tuple[float, float, float],
    shank_jog: float = 0.0,
) -> LegGeometry:
    """The ``side`` (``"right"`` or ``"left"``) leg of a robot symmetric about its sagittal (x-z) plane.

    Every argument is the RIGHT leg's value (:class:`LegGeometry` fields); the left leg negates the y components
    of ``hip_offset`` and ``ankle_to_sole`` and the sign of ``shank_jog``.

    Raises:
        ValueError: for another ``side``.
    """
    if side not in SIDES:
        raise ValueError(f"side={side!r} is not allowed; choose one of 'right', 'left'")
    flip = 1.0 if side == "right" else -1.0
    hx, hy, hz = hip_offset
    sx, sy, sz = ankle_to_sole
    return LegGeometry(
        hip_offset=(hx, flip * hy, hz),
        hip_yaw_to_roll=hip_yaw_to_roll,
        thigh=thigh,
        shank=shank,
        shank_jog=flip * shank_jog,
        ankle_to_sole=(sx, flip * sy, sz),
    )


# ----------------------------------------------------------------------------------------------------------------
# elementary rotations (batched over a leading axis)
# ----------------------------------------------------------------------------------------------------------------


def rotation(axis: int, angle: ArrayLike) -> FloatArray:
    """(..., 3, 3) elementary rotations about ``axis`` (0 x, 1 y, 2 z) by ``angle`` (...,)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def leg_fk_batch(geom: LegGeometry, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Sole pose in the pelvis frame for joint angles ``q`` of shape ``(N, 6)``: ``(pos (N, 3), rot (N, 3, 3))``."""
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 6:
        raise ValueError(f"q must have shape (N, 6), got {q.shape}")
    n = q.shape[0]
    hip = np.asarray(geom.hip_offset)
    r1 = rotation(2, q[:, 0])
    r2 = r1 @ rotation(0, q[:, 1])
    r3 = r2 @ rotation(1, q[:, 2])
    r4 = r3 @ rotation(1, q[:, 3])
    r5 = r4 @ rotation(1, q[:, 4])
    r6 = r5 @ rotation(0, q[:, 5])
    pos = np.broadcast_to(hip, (n, 3)) + r1 @ np.array([0.0, 0.0, -geom.hip_yaw_to_roll])
    pos = pos + r3 @ np.array([0.0, 0.0, -geom.thigh])
    pos = pos + r4 @ np.array([0.0, geom.shank_jog, -geom.shank])
    pos = pos + r6 @ np.asarray(geom.ankle_to_sole)
    return pos, r6


def leg_fk(geom: LegGeometry, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Sole pose ``(pos (3,), rot (3, 3))`` in the pelvis frame for the 6 joint angles ``q`` (rad)."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (6,):
        raise ValueError(f"q must have shape (6,), got {q.shape}")
    pos, rot = leg_fk_batch(geom, q[None])
    return pos[0], rot[0]


# ----------------------------------------------------------------------------------------------------------------
# inverse kinematics
# ----------------------------------------------------------------------------------------------------------------


def _unreachable(geom: LegGeometry, dist: float, where: str = "") -> ValueError:
    if dist > geom.max_reach:
        what = f"exceeds the leg's reach {geom.max_reach:.6g} m"
    else:
        what = f"is below the leg's shortest reach {geom.min_reach:.6g} m"
    return ValueError(
        f"unreachable foot target{where}: hip-to-ankle distance {dist:.6g} m {what} "
        f"(thigh {geom.thigh:g} m, shank {geom.shank:g} m, shank jog {geom.shank_jog:g} m)"
    )


def leg_ik(geom: LegGeometry, pelvis_pose: Pose, foot_pose: Pose) -> FloatArray:
    """Joint angles (hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll) placing the sole frame.

    Args:
        geom: the leg.
        pelvis_pose: ``(position (3,), rotation (3, 3))`` of the pelvis frame, in any common frame (e.g. world).
        foot_pose: ``(position (3,), rotation (3, 3))`` of the sole frame, in the same frame.

    Returns:
        ``q`` (6,), rad; see the module docstring for the formulas and the branch chosen.

    Raises:
        ValueError: if the hip-to-ankle distance is outside ``[geom.min_reach, geom.max_reach]``.
    """
    p0 = np.asarray(pelvis_pose[0], dtype=np.float64)
    r0 = np.asarray(pelvis_pose[1], dtype=np.float64)
    p7 = np.asarray(foot_pose[0], dtype=np.float64)
    r7 = np.asarray(foot_pose[1], dtype=np.float64)
    # foot pose in the pelvis frame
    rf = r0.T @ r7
    pf = r0.T @ (p7 - p0)
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = rf.tolist()
    px, py, pz = pf.tolist()
    sx, sy, sz = geom.ankle_to_sole
    hx, hy, hz = geom.hip_centre
    # hip centre minus ankle centre (pelvis frame), then in the foot frame: r = Rf^T (H - p) + s
    dx, dy, dz = hx - px, hy - py, hz - pz
    rx = a00 * dx + a10 * dy + a20 * dz + sx
    ry = a01 * dx + a11 * dy + a21 * dz + sy
    rz = a02 * dx + a12 * dy + a22 * dz + sz

    j = geom.shank_jog
    l1, l2 = geom.thigh, geom.shank
    rho2 = ry * ry + rz * rz
    dist = math.sqrt(rx * rx + rho2)
    vz2 = rho2 - j * j
    v2 = rx * rx + vz2
    lo, hi = (l1 - l2) ** 2, (l1 + l2) ** 2
    if vz2 <= 0.0 or v2 > hi + _REACH_TOL or v2 < lo - _REACH_TOL:
        raise _unreachable(geom, dist)
    vz = math.sqrt(vz2)
    q6 = math.atan2(ry, rz) + math.atan2(j, vz)
    c4 = (v2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    q4 = math.acos(min(1.0, max(-1.0, c4)))
    s4 = math.sin(q4)
    q5 = math.atan2(-l1 * s4, l1 * math.cos(q4) + l2) - math.atan2(rx, vz)
    # M = Rf Rx(-q6) Ry(-(q4 + q5)); only the entries M01, M11, M20, M21, M22 are needed
    c6, s6 = math.cos(q6), math.sin(q6)
    b = q4 + q5
    cb, sb = math.cos(b), math.sin(b)
    # N = Rf Rx(-q6): columns n0 = a_col0, n1 = c6 a_col1 - s6 a_col2, n2 = s6 a_col1 + c6 a_col2
    n01, n11, n21 = c6 * a01 - s6 * a02, c6 * a11 - s6 * a12, c6 * a21 - s6 * a22
    n22 = s6 * a21 + c6 * a22
    n20 = a20
    # M = N Ry(-b): col0 = cb n0 + sb n2, col1 = n1, col2 = -sb n0 + cb n2
    m01, m11, m21 = n01, n11, n21
    m20 = cb * n20 + sb * n22
    m22 = -sb * n20 + cb * n22
    q1 = math.atan2(-m01, m11)
    q2 = math.atan2(m21, -m01 * math.sin(q1) + m11 * math.cos(q1))
    q3 = math.atan2(-m20, m22)
    return np.array([q1, q2, q3, q4, q5, q6])


def leg_ik_batch(geom: LegGeometry, pelvis_pose: Pose, foot_pose: Pose,
                 use_kernel: bool | None = None) -> FloatArray:
    """:func:`leg_ik` over a leading batch axis: positions ``(N, 3)``, rotations ``(N, 3, 3)`` -> ``q (N, 6)``.

    ``use_kernel`` (default :data:`biped_envs.kernels.AVAILABLE`): one compiled pass over the rows
    (:func:`biped_envs.kernels.leg_ik`, the same formulas in the same order; its ``atan2``/``acos``/``sin``/
    ``cos`` may differ from NumPy's by an ulp) instead of the NumPy expressions below, which stay as the
    reference and the fallback. Every batch size takes the same path, so a row's angles do not depend on N.

    Raises:
        ValueError: naming the first unreachable row, its hip-to-ankle distance and the reach limits.
    """
    p0 = np.asarray(pelvis_pose[0], dtype=np.float64)
    r0 = np.asarray(pelvis_pose[1], dtype=np.float64)
    p7 = np.asarray(foot_pose[0], dtype=np.float64)
    r7 = np.asarray(foot_pose[1], dtype=np.float64)
    p0, p7 = np.atleast_2d(p0), np.atleast_2d(p7)
    r0 = r0.reshape(-1, 3, 3)
    r7 = r7.reshape(-1, 3, 3)
    if kernels.AVAILABLE if use_kernel is None else use_kernel:
        n = p0.shape[0]
        if not n == r0.shape[0] == p7.shape[0] == r7.shape[0]:
            n = max(n, r0.shape[0], p7.shape[0], r7.shape[0])
            p0, r0, p7, r7 = (np.broadcast_to(x, (n,) + x.shape[1:]).copy() for x in (p0, r0, p7, r7))
        q, bad, dist = kernels.leg_ik(p0, r0, p7, r7, np.asarray(geom.hip_centre), np.asarray(geom.ankle_to_sole),
                                      geom.shank_jog, geom.thigh, geom.shank, _REACH_TOL)
        if bad >= 0:
            raise _unreachable(geom, dist, f" at row {bad}")
        return q
    r0t = np.swapaxes(r0, -1, -2)
    rf = r0t @ r7
    pf = np.einsum("nij,nj->ni", r0t, p7 - p0)
    h = np.asarray(geom.hip_centre)
    r = np.einsum("nji,nj->ni", rf, h - pf) + np.asarray(geom.ankle_to_sole)
    rx, ry, rz = r[:, 0], r[:, 1], r[:, 2]

    j = geom.shank_jog
    l1, l2 = geom.thigh, geom.shank
    rho2 = ry * ry + rz * rz
    vz2 = rho2 - j * j
    v2 = rx * rx + vz2
    bad = (vz2 <= 0.0) | (v2 > (l1 + l2) ** 2 + _REACH_TOL) | (v2 < (l1 - l2) ** 2 - _REACH_TOL)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise _unreachable(geom, float(np.sqrt(rx[k] ** 2 + rho2[k])), f" at row {k}")
    vz = np.sqrt(vz2)
    q6 = np.arctan2(ry, rz) + np.arctan2(j, vz)
    c4 = np.clip((v2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0)
    q4 = np.arccos(c4)
    q5 = np.arctan2(-l1 * np.sin(q4), l1 * np.cos(q4) + l2) - np.arctan2(rx, vz)
    m = rf @ rotation(0, -q6) @ rotation(1, -(q4 + q5))
    q1 = np.arctan2(-m[:, 0, 1], m[:, 1, 1])
    q2 = np.arctan2(m[:, 2, 1], -m[:, 0, 1] * np.sin(q1) + m[:, 1, 1] * np.cos(q1))
    q3 = np.arctan2(-m[:, 2, 0], m[:, 2, 2])
    return np.stack([q1, q2, q3, q4, q5, q6], axis=1)
