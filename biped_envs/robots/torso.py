"""Torso variants of a walking robot as :class:`mujoco.MjSpec` transformations: ``full``, ``rigid``, ``emulator``.

Any robot works whose upper body is the subtree of one *waist body* (the child of the pelvis on the waist joint;
HOAP-3: ``"chest"``, TEO: :data:`TEO_WAIST_BODY`).  The embedding point O is the waist point: the anchor of the
waist body's first joint (its frame origin if it has none).

* ``full``: the articulated upper body as authored.
* ``rigid``: the waist joint(s) welded at the nominal angle and every body of the upper body lumped into the waist
  body -- one rigid body with the subtree's total mass, CoM and inertia about the waist (composite inertia at the
  nominal pose, parallel-axis theorem), carrying the subtree's geoms and sites.
* ``emulator``: the RPPP torso emulator of B. Mohamed, F. Gravez, F. B. Ouezdou, "Emulation of the Human Torso
  Dynamic Effects During Walking Gait" (IEEE RO-MAN workshop; its Fig. 8 and Table 3) replaces the upper body,
  scaled to it (:func:`emulator_design`).  The paper's axes (x walking, y vertical, z lateral) become this
  package's (x forward, y left, z up) as in :mod:`biped_envs.torso_wrench`: the yaw joint turns about +z; the
  sliders run along the platform's x (fore-aft), z (vertical) and y (lateral, left positive: the paper's q4 is
  to the right, ``q4_pkg = -q4_paper``).

Every variant carries a 6-axis wrench sensor at O: MuJoCo ``force`` :data:`FORCE_SENSOR` and ``torque``
:data:`TORQUE_SENSOR` on the site :data:`WRENCH_SITE` of the waist body.  They read ``cfrc_int`` of the waist body:
the force and the moment about O that the pelvis exerts ON the upper body, in the site frame -- the paper's sign
(vertical force ``+M g`` at rest).  In ``rigid`` and ``emulator`` the waist body is welded to the pelvis with the
pelvis' orientation, so the site frame is the pelvis frame; in ``full`` the site rides on the waist body and turns
with the waist joint (:func:`waist_wrench` rotates any variant's reading into the pelvis frame).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from dataclasses import dataclass
from typing import Mapping

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped_envs.torso_wrench import RPPPParams
from biped_envs.validation import check_choice, check_positive, check_real

__all__ = [
    "EMULATOR_CONTROLS",
    "EMULATOR_JOINTS",
    "FORCE_SENSOR",
    "TEO_WAIST_BODY",
    "TORQUE_SENSOR",
    "TORSO_VARIANTS",
    "TRAJECTORY_ACTUATOR_GROUP",
    "WRENCH_SITE",
    "EmulatorDesign",
    "UpperBodyInertia",
    "apply_torso",
    "check_torso_options",
    "emulator_design",
    "emulator_torso",
    "full_torso",
    "nominal_upper_body",
    "released_inertia",
    "released_yaw_inertia",
    "rigid_torso",
    "teo_torso",
    "trajectory_actuator",
    "upper_body_inertia",
    "waist_wrench",
]

FloatArray = NDArray[np.float64]
TORSO_VARIANTS: tuple[str, ...] = ("full", "rigid", "emulator")
#: how the emulator's inertia is sized (:func:`emulator_design`)
EMULATOR_INERTIAS: tuple[str, ...] = ("upper_body", "paper")
EMULATOR_CONTROLS: tuple[str, ...] = ("trajectory", "policy")
#: the emulator's joints: yaw q1, fore-aft slider q2, vertical q3, lateral q4 (the paper's q1..q4).
EMULATOR_JOINTS: tuple[str, ...] = ("torso_yaw", "torso_fore_aft", "torso_vertical", "torso_lateral")
#: actuator group of the emulator's trajectory servos (not policy actions; ``ctrl`` = joint target in m / rad).
TRAJECTORY_ACTUATOR_GROUP: int = 3
WRENCH_SITE: str = "torso_wrench"
FORCE_SENSOR: str = "torso_force"
TORQUE_SENSOR: str = "torso_torque"
#: TEO's waist body: the trunk-yaw link, whose subtree is trunk, arms and head (``assets/teo.xml``).
TEO_WAIST_BODY: str = "trunk_yaw_link"

# Emulator sizing constants (see emulator_design).
_PAPER_A = 0.35  # m, Table 3
_PAPER_MASS = 54.0  # kg, the manikin's upper part (paper section 2)
_PAPER_SLIDER_RANGE = 0.3  # m, the span of the slider motions axis of Fig. 11
_YAW_RANGE = 0.5  # rad, covers the -0.1 .. 0.3 rad axis of Fig. 11 with margin
#: peak dynamic load per joint of the paper's manikin (Fig. 3): fore-aft force 200 N, vertical 45 N about the
#: weight (500-575 N), lateral 100 N, vertical moment 20 N m.
_PAPER_PEAK = {"torso_yaw": 20.0, "torso_fore_aft": 200.0, "torso_vertical": 45.0, "torso_lateral": 100.0}
_LOAD_MARGIN = 2.0
_SLIDER_EDGE = 0.12  # m at the paper's scale: the sliders are cubes of this edge
_STATOR_MAX = 0.95  # largest share of the platform link on the stator (emulator_design)
_SERVO_HZ = 5.0  # servo bandwidth at the paper's scale (6x its 0.83 Hz gait frequency)


@dataclass(frozen=True)
class UpperBodyInertia:
    """Mass properties of an upper body in its pelvis (parent) frame.

    Attributes:
        mass: total mass (kg).
        com: CoM relative to the waist point O (m).
        inertia: ``(3, 3)`` inertia tensor about O (kg m^2).
        waist: O in world coordinates (m).
    """

    mass: float
    com: FloatArray
    inertia: FloatArray
    waist: FloatArray

    def inertia_about_com(self) -> FloatArray:
        """Parallel-axis theorem: ``I_G = I_O - m (|c|^2 E - c c^T)``."""
        c = self.com
        return self.inertia - self.mass * (float(c @ c) * np.eye(3) - np.outer(c, c))


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    out = []
    for b in range(model.nbody):
        a = b
        while a > 0 and a != root:
            a = model.body_parentid[a]
        if a == root:
            out.append(b)
    return out


def _waist_point(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> FloatArray:
    if model.body_jntnum[body] > 0:
        return data.xanchor[model.body_jntadr[body]].copy()
    return data.xpos[body].copy()


def upper_body_inertia(model: mujoco.MjModel, data: mujoco.MjData, waist_body: str) -> UpperBodyInertia:
    """Composite mass, CoM and inertia about the waist point of ``waist_body``'s subtree (after mj_kinematics).

    From MuJoCo's ``xipos``, ``ximat``, ``body_mass`` and ``body_inertia`` (principal, in the inertial frame):
    ``m = sum m_b``, ``c = sum m_b d_b / m`` and ``I_O = sum [R_b diag(I_b) R_b^T + m_b (|d_b|^2 E - d_b d_b^T)]``
    with ``d_b = x_b - O``, all expressed in the parent (pelvis) frame.
    """
    wid = model.body(waist_body).id
    rp = data.xmat[model.body_parentid[wid]].reshape(3, 3)
    origin = _waist_point(model, data, wid)
    mass, first, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for b in _subtree(model, wid):
        m = float(model.body_mass[b])
        d = rp.T @ (data.xipos[b] - origin)
        rb = rp.T @ data.ximat[b].reshape(3, 3)
        mass += m
        first += m * d
        inertia += rb @ np.diag(model.body_inertia[b]) @ rb.T + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return UpperBodyInertia(mass, first / mass, inertia, origin)


def released_inertia(model: mujoco.MjModel, data: mujoco.MjData, waist_body: str) -> FloatArray:
    """``(6, 6)`` spatial inertia at the waist point O that the joints of ``waist_body``'s subtree release
    (runs mj_forward on ``data``); rows and columns: rotations about x, y, z through O, then translations along
    x, y, z (world axes; kg m^2, kg m, kg).

    Move the upper body rigidly with the unit twist ``k`` (angular velocity ``w_k``, velocity of O ``v_k``):
    body b's CoM moves with ``v_k + w_k x (x_b - O)`` and turns with ``w_k``.  The joints couple to that motion
    by the generalized momentum ``h_k = sum_b Jp_b^T m_b (v_k + w_k x (x_b - O)) + Jr_b^T I_b w_k`` (CoM
    Jacobians over the subtree's joint dofs, ``I_b`` the body's world-frame inertia).  With the joints free of
    applied torque -- a servo's spring acts through a deflection, not instantaneously -- an acceleration of the
    pelvis along ``k`` leaves ``h_k^T M_uu^-1 h_k`` of the composite inertia behind (``M_uu``: the joint-space
    inertia of those dofs, armature included): ``S = H^T M_uu^-1 H``, the Schur complement of the joint block
    of the mass matrix, i.e. composite minus articulated-body inertia (Featherstone, "Rigid Body Dynamics
    Algorithms", Springer 2008, ch. 7).  Zero for a subtree without joints.
    """
    mujoco.mj_forward(model, data)
    wid = model.body(waist_body).id
    bodies = _subtree(model, wid)
    dofs = [d for d in range(model.nv) if model.dof_bodyid[d] in bodies]
    if not dofs:
        return np.zeros((6, 6))
    origin = _waist_point(model, data, wid)
    basis = np.eye(6)
    h = np.zeros((model.nv, 6))
    jp, jr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for b in bodies:
        mujoco.mj_jacBodyCom(model, data, jp, jr, b)
        rot = data.ximat[b].reshape(3, 3)
        inertia = rot @ np.diag(model.body_inertia[b]) @ rot.T
        lever = data.xipos[b] - origin
        for k in range(6):
            w, v = basis[k, :3], basis[k, 3:]
            h[:, k] += jp.T @ (model.body_mass[b] * (v + np.cross(w, lever))) + jr.T @ (inertia @ w)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    hu = h[dofs]
    return hu.T @ np.linalg.solve(full[np.ix_(dofs, dofs)], hu)


def released_yaw_inertia(model: mujoco.MjModel, data: mujoco.MjData, waist_body: str) -> float:
    """The yaw inertia (kg m^2, about the vertical through O) that the joints of ``waist_body``'s subtree
    release: the z-rotation entry of :func:`released_inertia`."""
    return float(released_inertia(model, data, waist_body)[2, 2])


def nominal_upper_body(
    spec: mujoco.MjSpec, waist_body: str, pose: Mapping[str, float] | None = None
) -> tuple[UpperBodyInertia, mujoco.MjModel, mujoco.MjData]:
    """Compile ``spec`` (unchanged), put the joints of ``pose`` (name -> rad or m; the rest at ``qpos0``) and
    return the upper body's :func:`upper_body_inertia` with the model and data (kinematics done)."""
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    for name, value in (pose or {}).items():
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
    mujoco.mj_kinematics(model, data)
    return upper_body_inertia(model, data, waist_body), model, data


def _add_wrench_sensor(spec: mujoco.MjSpec, body: mujoco.MjsBody, pos: FloatArray) -> None:
    body.add_site(name=WRENCH_SITE, pos=list(pos), group=4, size=[0.008, 0.0, 0.0], rgba=[0.2, 0.9, 0.2, 1.0])
    for name, kind in ((FORCE_SENSOR, mujoco.mjtSensor.mjSENS_FORCE), (TORQUE_SENSOR, mujoco.mjtSensor.mjSENS_TORQUE)):
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=WRENCH_SITE)


def waist_wrench(model: mujoco.MjModel, data: mujoco.MjData) -> FloatArray:
    """``(6,)`` wrench ``[F, M]`` the pelvis exerts on the upper body at O, in the pelvis (the waist body's
    parent) frame: the :data:`WRENCH_SITE` readings rotated by ``R_parent^T R_site`` (the moment point stays O).
    The same quantity in every torso variant (in ``full`` the site turns with the waist joint)."""
    site = model.site(WRENCH_SITE)
    body = int(site.bodyid[0])
    rot = data.xmat[model.body_parentid[body]].reshape(3, 3).T @ data.site_xmat[site.id].reshape(3, 3)
    return np.concatenate([rot @ data.sensor(FORCE_SENSOR).data, rot @ data.sensor(TORQUE_SENSOR).data])


def full_torso(spec: mujoco.MjSpec, waist_body: str) -> None:
    """``full``: keep the articulated upper body; add the wrench sensor at O on the waist body."""
    body = spec.body(waist_body)
    joint = body.first_joint()
    _add_wrench_sensor(spec, body, np.array(joint.pos) if joint is not None else np.zeros(3))


# Where an element sits is set explicitly when it moves; how the source was oriented (``alt``: euler, axis-angle,
# ...) would otherwise override the new ``quat``.
_PLACEMENT = frozenset({"pos", "quat", "alt", "fromto"})


_NESTED = object()  # marks a nested spec object (default class, orientation, plugin): not copied


def _spec_value(value: object) -> object:
    """A detached copy of one spec attribute's value, or ``_NESTED`` for a nested spec object."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, (str, bool, int, float)) or hasattr(type(value), "__members__"):  # pybind11 enums
        return value
    if isinstance(value, mujoco.MjDoubleVec):
        return list(value)
    return _NESTED


def element_attributes(element: object, skip: frozenset[str] = _PLACEMENT) -> dict[str, object]:
    """Every settable attribute of a MuJoCo spec element (``MjsGeom``, ``MjsSite``, ``MjsSensor``, ...), read from the
    installed MuJoCo's own bindings, so that a release adding or dropping a field cannot break a copy.

    Values are detached copies.  Nested spec objects are left out: the default class (its values are already
    applied to the element's own attributes) and the orientation alternative (``alt``, placement); an active
    plugin cannot be copied and raises ``ValueError``.
    """
    attributes: dict[str, object] = {}
    for name, prop in inspect.getmembers(type(element), lambda member: isinstance(member, property)):
        if prop.fset is None or name in skip:
            continue
        value = getattr(element, name)
        if name == "plugin" and getattr(value, "active", False):
            raise ValueError(f"{type(element).__name__} {getattr(element, 'name', '')!r}: a plugin element "
                             "cannot be moved")
        copied = _spec_value(value)
        if copied is not _NESTED:
            attributes[name] = copied
    return attributes


def _set_attributes(element: object, attributes: Mapping[str, object]) -> None:
    for key, value in attributes.items():
        setattr(element, key, value)


def _quat(mat: FloatArray) -> FloatArray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(mat).reshape(9))
    return q


def _weld_upper_body(spec: mujoco.MjSpec, waist_body: str, pose: Mapping[str, float] | None,
                     keep_geoms: bool) -> UpperBodyInertia:
    """Weld the waist body to its parent at ``pose`` (frame at O, parent-aligned), delete the rest of the upper
    body and move its sites (and with ``keep_geoms`` its geoms) onto the waist body at their nominal poses.
    Sensors on moved sites are re-created; sensors and actuators of deleted joints go.  Returns the upper body's
    mass properties at ``pose`` (before the change)."""
    ub, model, data = nominal_upper_body(spec, waist_body, pose)
    wid = model.body(waist_body).id
    pid = model.body_parentid[wid]
    rp = data.xmat[pid].reshape(3, 3)
    origin = ub.waist
    subtree = _subtree(model, wid)
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in subtree]
    sites = [s for s in range(model.nsite) if model.site_bodyid[s] in subtree]
    site_names = {model.site(s).name for s in sites}
    joint_names = {model.joint(j).name for j in range(model.njnt) if model.jnt_bodyid[j] in subtree}
    for g in geoms:
        if model.geom_type[g] in (mujoco.mjtGeom.mjGEOM_MESH, mujoco.mjtGeom.mjGEOM_HFIELD, mujoco.mjtGeom.mjGEOM_SDF):
            raise ValueError(f"geom {model.geom(g).name!r}: only primitive geoms can be lumped")
    saved_geoms = []
    if keep_geoms:
        for g in geoms:
            src = spec.geoms[g]  # the spec lists geoms in the compiled order
            attrs = element_attributes(src)
            attrs["size"] = model.geom_size[g].copy()
            pos = rp.T @ (data.geom_xpos[g] - origin)
            quat = _quat(rp.T @ data.geom_xmat[g].reshape(3, 3))
            saved_geoms.append((attrs, pos, quat))
    saved_sites = []
    for s in sites:
        src = spec.sites[s]
        attrs = element_attributes(src)
        attrs["size"] = model.site_size[s].copy()
        saved_sites.append((attrs, rp.T @ (data.site_xpos[s] - origin), _quat(rp.T @ data.site_xmat[s].reshape(3, 3))))
    saved_sensors = [
        element_attributes(sen)
        for sen in spec.sensors
        if (sen.objtype == mujoco.mjtObj.mjOBJ_SITE and sen.objname in site_names)
        or (sen.reftype == mujoco.mjtObj.mjOBJ_SITE and sen.refname in site_names)
    ]
    for sen in list(spec.sensors):
        refs_joint = sen.objtype == mujoco.mjtObj.mjOBJ_JOINT and sen.objname in joint_names
        refs_site = any(sen.name == saved["name"] for saved in saved_sensors)
        if refs_joint or refs_site:
            spec.delete(sen)
    for act in list(spec.actuators):
        if act.target in joint_names:
            spec.delete(act)
    body = spec.body(waist_body)
    for child in list(body.bodies):
        spec.delete(child)
    for elem in list(body.joints) + list(body.geoms) + list(body.sites):
        spec.delete(elem)
    parent_pos = data.xpos[pid]
    body.pos = rp.T @ (origin - parent_pos)
    body.quat = [1.0, 0.0, 0.0, 0.0]
    for attrs, pos, quat in saved_geoms:
        geom = body.add_geom()
        _set_attributes(geom, attrs)
        geom.pos, geom.quat = pos, quat
    for attrs, pos, quat in saved_sites:
        site = body.add_site()
        _set_attributes(site, attrs)
        site.pos, site.quat = pos, quat
    for attrs in saved_sensors:
        _set_attributes(spec.add_sensor(), attrs)
    return ub


def _set_inertial(body: mujoco.MjsBody, mass: float, com: FloatArray, inertia_com: FloatArray) -> None:
    """Body inertial from a mass, CoM and (3, 3) inertia about the CoM (body frame): principal axes by eigh."""
    vals, vecs = np.linalg.eigh(0.5 * (inertia_com + inertia_com.T))
    if np.linalg.det(vecs) < 0.0:
        vecs[:, 0] = -vecs[:, 0]
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.iquat = _quat(vecs)
    body.inertia = vals
    body.fullinertia = [math.nan, 0.0, 0.0, 0.0, 0.0, 0.0]


def rigid_torso(spec: mujoco.MjSpec, waist_body: str, pose: Mapping[str, float] | None = None) -> UpperBodyInertia:
    """``rigid``: lump the upper body into the waist body (one rigid body welded to the pelvis at O).

    The waist joint(s) are removed at ``pose`` (name -> angle of the upper-body joints; the rest at ``qpos0``);
    the lumped body has the subtree's mass, CoM and inertia about O at that pose (:func:`upper_body_inertia`),
    carries all its geoms and sites at their nominal poses, and the wrench sensor at O.  Returns the lumped
    :class:`UpperBodyInertia`.
    """
    ub = _weld_upper_body(spec, waist_body, pose, keep_geoms=True)
    body = spec.body(waist_body)
    _set_inertial(body, ub.mass, ub.com, ub.inertia_about_com())
    _add_wrench_sensor(spec, body, np.zeros(3))
    return ub


@dataclass(frozen=True)
class EmulatorDesign:
    """An RPPP emulator sized to an upper body.

    Attributes:
        params: the mechanism (:class:`biped_envs.torso_wrench.RPPPParams`), masses summing to the upper body's.
        ranges: joint -> symmetric range half-width (rad or m).
        force_limits: joint -> actuator force limit (N or N m).
        gains: joint -> (kp, kv) of its servo.
        upper_body: the replaced upper body's mass properties.
        platform_inertia: ``(3,)`` principal inertia of the platform about its CoM (kg m^2), axes of the pelvis.
        stator_mass: mass of the stator (kg): the non-turning part of the platform link, on the waist body.
        stator_inertia: ``(3,)`` principal inertia of the stator about the same point (kg m^2).
    """

    params: RPPPParams
    ranges: Mapping[str, float]
    force_limits: Mapping[str, float]
    gains: Mapping[str, tuple[float, float]]
    upper_body: UpperBodyInertia
    platform_inertia: FloatArray
    stator_mass: float = 0.0
    stator_inertia: FloatArray = dataclasses.field(default_factory=lambda: np.zeros(3))


def _slider_inertia(mass: float, size: float) -> FloatArray:
    return np.full(3, mass * size * size / 6.0)  # a cube of edge ``size``


def emulator_design(upper_body: UpperBodyInertia, torque_scale: float = 1.0,
                    inertia: str = "upper_body", stator: float | None = None,
                    released_yaw: float | None = None) -> EmulatorDesign:
    """Size the paper's RPPP (Fig. 8, Table 3) to ``upper_body``.

    * Masses 35 : 7 : 5 : 7 (of the manikin's 54 kg) of the upper body's mass ``M`` (summing to it exactly);
      ``a`` = the upper body's CoM height above O; the yaw axis stands over the CoM (``offset`` = its horizontal
      position), so at q = 0 the emulator's CoM is the upper body's.
    * Inertia (``inertia``): ``"upper_body"`` (default): at q = 0 the emulator's inertia about the common CoM is
      the diagonal of the upper body's (its products about the CoM are dropped), so the frozen emulator is the
      rigid torso on a moving pelvis too; the GSE's yaw inertia ``I`` is then the upper body's about the vertical
      through its CoM.  ``"paper"``: the yaw inertia scaled from the paper's with ``M a^2``,
      ``I = 3 kg m^2 M a^2 / (54 kg (0.35 m)^2)`` (:meth:`RPPPParams.scaled`), the platform a flat disc.
    * Stator (``stator``, ``released_yaw``): the platform link (the paper's m1 + m2, its links 1 and 2) is split
      into a stator welded to the waist body and the turning platform, both on the yaw axis at height ``a``, the
      stator carrying the share ``f`` of the platform's mass and inertia.  The split changes nothing at rest
      (mass, CoM and composite inertia about O are the platform's) nor on a fixed base; it sets how much yaw
      inertia the pelvis carries rigidly.  A joint releases inertia: a pelvis yaw acceleration about the vertical
      through O, the joints held by their (finite-stiffness) servos, instantaneously accelerates only the inertia
      the joints do not release, ``I_O,zz - g^T S g`` with ``S = M_ru M_uu^-1 M_ur`` the Schur complement of the
      upper body's joint block (:func:`released_yaw_inertia`).  The emulator at q = 0 releases its turning
      inertia about the yaw axis and the sliders' masses along the rotation's tangent ``(-dy, dx)``::

          R(f) = (1 - f) P_z + S_z + m5 dx^2 + m3 dy^2

      (``P_z``: the platform's yaw inertia, ``S_z``: the sliders' own, the sliders on the axis; the vertical
      slider moves along the axis).  With ``released_yaw`` (the upper body's ``R``) and ``stator=None``, ``f``
      solves ``R(f) = released_yaw`` (clipped to ``[0, 0.95]``): the emulator presents the pelvis the upper
      body's released yaw inertia as well as its composite one.  ``stator`` fixes ``f`` instead (0: no
      stator).  The GSE's yaw inertia ``I`` is the turning part, ``(1 - f) P_z + S_z``.
    * Lengths scale with ``lam = a / 0.35 m``: slider ranges +-0.3 lam m (the span of Fig. 11's slider motions),
      yaw range +-0.5 rad (Fig. 11's rotation stays within -0.1 .. 0.3 rad) times ``I_total / I`` (the same
      angular momentum on a smaller turning inertia turns it proportionally further).
    * Loads: under gravity (Froude) similarity accelerations are unchanged, forces scale with ``mu = M / 54 kg``
      and moments with ``mu lam``; each joint's limit is 2 x the paper's peak dynamic load on it (Fig. 3: fore-aft
      200 N, lateral 100 N, vertical 45 N about the weight, vertical moment 20 N m) scaled so, plus the vertical
      slider's weight ``m4 g``; times ``torque_scale``.
    * Servos: ``kp = m w^2``, ``kv = 2 m w`` (critical damping) with ``w = 2 pi 5 Hz / sqrt(lam)`` (frequencies
      scale with ``1/sqrt(lam)``), ``m`` the slider mass or, for the yaw, the yaw inertia.
    """
    scale = check_positive("torque_scale", torque_scale)
    check_choice("inertia", inertia, EMULATOR_INERTIAS)
    a = float(upper_body.com[2])
    if a <= 0.0:
        raise ValueError(f"the upper body's CoM is {a!r} m above the waist; the emulator needs it above (> 0)")
    params = RPPPParams.scaled(upper_body.mass, a, (float(upper_body.com[0]), float(upper_body.com[1])))
    lam0 = a / _PAPER_A
    own = sum(_slider_inertia(m, _SLIDER_EDGE * lam0) for m in (params.m3, params.m4, params.m5))
    if inertia == "upper_body":
        target = np.diag(upper_body.inertia_about_com()).copy()
        params = dataclasses.replace(params, inertia=float(target[2]))
    else:
        target = np.array([0.5, 0.5, 1.0]) * (params.inertia - own[2]) + own  # a flat disc plus the sliders
    platform = target - own
    if np.any(platform <= 0.0):
        raise ValueError(f"the sliders' own inertia {own.tolist()} exceeds the emulator's {target.tolist()}")
    if stator is not None:
        share = check_real("stator", stator, low=0.0, high=_STATOR_MAX)
    elif released_yaw is not None:
        dx, dy = params.offset
        own_release = own[2] + params.m5 * dx * dx + params.m3 * dy * dy
        share = float(np.clip(1.0 - (check_real("released_yaw", released_yaw, low=0.0) - own_release) / platform[2],
                              0.0, _STATOR_MAX))
    else:
        share = 0.0
    total_yaw = params.inertia
    stator_inertia = share * platform
    platform = platform - stator_inertia
    stator_mass = share * params.m12
    params = dataclasses.replace(params, inertia=float(platform[2] + own[2]))
    lam = a / _PAPER_A
    mu = upper_body.mass / _PAPER_MASS
    ranges = {"torso_yaw": _YAW_RANGE * total_yaw / params.inertia, "torso_fore_aft": _PAPER_SLIDER_RANGE * lam,
              "torso_vertical": _PAPER_SLIDER_RANGE * lam, "torso_lateral": _PAPER_SLIDER_RANGE * lam}
    limits = {j: _LOAD_MARGIN * _PAPER_PEAK[j] * mu * (lam if j == "torso_yaw" else 1.0) for j in EMULATOR_JOINTS}
    limits["torso_vertical"] += params.m4 * params.g
    limits = {j: v * scale for j, v in limits.items()}
    omega = 2.0 * math.pi * _SERVO_HZ / math.sqrt(lam)
    inertias = {"torso_yaw": params.inertia, "torso_fore_aft": params.m3, "torso_vertical": params.m4,
                "torso_lateral": params.m5}
    gains = {j: (m * omega * omega, 2.0 * m * omega) for j, m in inertias.items()}
    return EmulatorDesign(params, ranges, limits, gains, upper_body, platform, stator_mass, stator_inertia)


def trajectory_actuator(joint: str) -> str:
    """Name of the trajectory servo of emulator ``joint``."""
    return f"{joint}_trajectory"


def _add_emulator_actuators(spec: mujoco.MjSpec, design: EmulatorDesign, control: str, actuation: str) -> None:
    from biped_envs.robots.actuation import configure_actuators

    if control == "policy":
        for joint in EMULATOR_JOINTS:
            spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        configure_actuators(spec, EMULATOR_JOINTS, actuation, [design.force_limits[j] for j in EMULATOR_JOINTS],
                            [design.gains[j][0] for j in EMULATOR_JOINTS],
                            [design.gains[j][1] for j in EMULATOR_JOINTS])
        return
    for joint in EMULATOR_JOINTS:
        kp, kv = design.gains[joint]
        half = design.ranges[joint]
        act = spec.add_actuator(name=trajectory_actuator(joint), target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.group = TRAJECTORY_ACTUATOR_GROUP
        # the servo target is the actuator's activation, integrating ctrl (a target rate): a control step's
        # constant ctrl ramps the target, so a moving trajectory is not a staircase at the control rate
        act.dyntype = mujoco.mjtDyn.mjDYN_INTEGRATOR
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.gainprm[0] = kp
        act.biasprm[0], act.biasprm[1], act.biasprm[2] = 0.0, -kp, -kv
        act.actlimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.actrange = [-half, half]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-design.force_limits[joint], design.force_limits[joint]]


def emulator_torso(
    spec: mujoco.MjSpec,
    waist_body: str,
    pose: Mapping[str, float] | None = None,
    control: str = "trajectory",
    actuation: str = "position",
    torque_scale: float = 1.0,
    collision: tuple[int, int] = (2, 1),
    inertia: str = "upper_body",
    stator: float | None = None,
) -> EmulatorDesign:
    """``emulator``: replace the upper body by the RPPP of :func:`emulator_design`.

    The waist body stays, welded to the pelvis at O (it keeps the upper body's sites, e.g. the IMU, at their
    nominal poses, and carries the wrench sensor); it is the stator, the share ``f`` of the platform link's mass
    and inertia at ``(dx, dy, a)`` (:func:`emulator_design`; massless with ``stator=0``); on it
    ``torso_platform`` (the rest of m1+m2 and of the platform's inertia after the sliders' own) turns on
    ``torso_yaw`` about z at ``(dx, dy, a)``, and carries the three
    slider bodies (``torso_fore_aft`` along x, ``torso_vertical`` along z, ``torso_lateral`` along y), all
    centred on the yaw axis at height ``a`` at q = 0.  Joints have no armature, damping or friction (the paper's
    ideal mechanism); each has ``<joint>_pos`` and ``<joint>_vel`` sensors.

    Args:
        control: ``"trajectory"``: each joint gets a position servo ``<joint>_trajectory`` in actuator group
            :data:`TRAJECTORY_ACTUATOR_GROUP`, ``force = kp (act - q) - kv qd``, whose target ``act`` (m / rad,
            within the joint range, 0 at reset) integrates ``ctrl`` (m/s, rad/s: MuJoCo's integrator
            dynamics, so a control step's constant ctrl ramps the target linearly; a piecewise-constant target
            would leave a sawtooth error ``+-qd dt / 2`` at the control rate, ``kp qd dt / 2`` of force: about
            10 N m on TEO's yaw).  A prescribed trajectory fed at run time, not a policy action; the critically
            damped servo lags by about ``kv / kp = 2 / w`` unless the target leads (walk_torso); ``"policy"``:
            actuators named like the joints, configured like the robot's
            (``actuation``: normalized position servos or motors), i.e. actions.  For an exact reproduction of a
            wrench drive the ``"policy"`` motors (``actuation="torque"``) with inverse-dynamics torques.
        actuation: ``"position"`` or ``"torque"`` (used with ``control="policy"``).
        collision: ``(contype, conaffinity)`` of the platform's collision box (default: the assets' upper-body
            collision class, floor contacts only).
        inertia: ``"upper_body"`` or ``"paper"`` (:func:`emulator_design`).
        stator: the stator's share of the platform link (:func:`emulator_design`); default None: matched to the
            upper body's released yaw inertia (:func:`released_yaw_inertia` of the spec before the change).
    """
    check_choice("emulator_control", control, EMULATOR_CONTROLS)
    _, model, data = nominal_upper_body(spec, waist_body, pose)
    released = released_yaw_inertia(model, data, waist_body)
    ub = _weld_upper_body(spec, waist_body, pose, keep_geoms=False)
    design = emulator_design(ub, torque_scale, inertia, stator, released)
    prm = design.params
    base = spec.body(waist_body)
    base.explicitinertial = True
    base.mass, base.inertia = design.stator_mass, list(design.stator_inertia)
    base.fullinertia = [math.nan, 0.0, 0.0, 0.0, 0.0, 0.0]
    base.ipos = [prm.offset[0], prm.offset[1], prm.a] if design.stator_mass > 0.0 else [0.0, 0.0, 0.0]
    base.iquat = [1.0, 0.0, 0.0, 0.0]
    _add_wrench_sensor(spec, base, np.zeros(3))
    lam = prm.a / _PAPER_A
    dx, dy = prm.offset
    base.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, fromto=[dx, dy, 0.0, dx, dy, prm.a], size=[0.03 * lam, 0, 0],
                  contype=0, conaffinity=0, group=2, rgba=[0.5, 0.5, 0.55, 1.0])
    slider_size = _SLIDER_EDGE * lam
    own = {j: _slider_inertia(m, slider_size) for j, m in
           (("torso_fore_aft", prm.m3), ("torso_vertical", prm.m4), ("torso_lateral", prm.m5))}
    platform = base.add_body(name="torso_platform", pos=[dx, dy, prm.a])
    platform.explicitinertial = True
    platform.mass = prm.m12 - design.stator_mass
    platform.ipos, platform.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
    platform.inertia = list(design.platform_inertia)
    platform.add_joint(name="torso_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                       range=[-design.ranges["torso_yaw"], design.ranges["torso_yaw"]])
    radius = 0.3 * lam
    platform.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, 0.01 * lam, 0], contype=0, conaffinity=0,
                      group=2, rgba=[0.85, 0.85, 0.9, 1.0])
    platform.add_geom(name="torso_platform_collision", type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[radius, radius, 0.05 * lam], contype=collision[0], conaffinity=collision[1], group=3)
    colours = {"torso_fore_aft": [0.85, 0.2, 0.2, 1.0], "torso_vertical": [0.2, 0.7, 0.2, 1.0],
               "torso_lateral": [0.2, 0.3, 0.85, 1.0]}
    axes = {"torso_fore_aft": [1, 0, 0], "torso_vertical": [0, 0, 1], "torso_lateral": [0, 1, 0]}
    masses = {"torso_fore_aft": prm.m3, "torso_vertical": prm.m4, "torso_lateral": prm.m5}
    for joint in EMULATOR_JOINTS[1:]:
        slider = platform.add_body(name=f"{joint}_slider")
        slider.explicitinertial = True
        slider.mass = masses[joint]
        slider.ipos, slider.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
        slider.inertia = own[joint]
        half = design.ranges[joint]
        slider.add_joint(name=joint, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axes[joint], range=[-half, half])
        slider.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * slider_size] * 3, contype=0, conaffinity=0,
                        group=2, rgba=colours[joint])
    for joint in EMULATOR_JOINTS:
        spec.add_sensor(name=f"{joint}_pos", type=mujoco.mjtSensor.mjSENS_JOINTPOS, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                        objname=joint)
        spec.add_sensor(name=f"{joint}_vel", type=mujoco.mjtSensor.mjSENS_JOINTVEL, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                        objname=joint)
    _add_emulator_actuators(spec, design, control, actuation)
    return design


def check_torso_options(torso: str, emulator_control: str | None) -> str | None:
    """Validate a torso option pair; return the emulator control (default ``"trajectory"``) or None.

    Raises:
        ValueError: an unknown ``torso`` or ``emulator_control`` (naming the allowed values), or
            ``emulator_control`` given without ``torso="emulator"``.
    """
    check_choice("torso", torso, TORSO_VARIANTS)
    if torso != "emulator":
        if emulator_control is not None:
            raise ValueError(f"emulator_control={emulator_control!r} is only allowed with torso='emulator' "
                             f"(got torso={torso!r})")
        return None
    return check_choice("emulator_control", emulator_control or "trajectory", EMULATOR_CONTROLS)


def apply_torso(
    spec: mujoco.MjSpec,
    torso: str,
    waist_body: str,
    pose: Mapping[str, float] | None = None,
    emulator_control: str | None = None,
    actuation: str = "position",
    torque_scale: float = 1.0,
) -> UpperBodyInertia | EmulatorDesign | None:
    """Turn ``spec`` into the ``torso`` variant (one of :data:`TORSO_VARIANTS`).

    ``emulator_control`` (:data:`EMULATOR_CONTROLS`, default ``"trajectory"``) is only allowed with
    ``torso="emulator"``.  Returns the lumped inertia (rigid), the design (emulator) or None (full).

    Raises:
        ValueError: an unknown ``torso`` or ``emulator_control`` (naming the allowed values), or
            ``emulator_control`` without ``torso="emulator"``.
    """
    control = check_torso_options(torso, emulator_control)
    if torso == "full":
        full_torso(spec, waist_body)
        return None
    if torso == "rigid":
        return rigid_torso(spec, waist_body, pose)
    return emulator_torso(spec, waist_body, pose, control or "trajectory", actuation, torque_scale)


def teo_torso(spec: mujoco.MjSpec, torso: str, emulator_control: str | None = None, actuation: str = "position",
              torque_scale: float = 1.0) -> UpperBodyInertia | EmulatorDesign | None:
    """TEO's torso variant on a spec of ``assets/teo.xml`` with its upper-body joints
    (``upper_body="articulated"``: trunk yaw and pitch, both arms, the neck): the upper body is the subtree of
    :data:`TEO_WAIST_BODY` (trunk links, arms, head), welded at the zero upper-body angles (TEO's nominal stance,
    arms hanging).  See :func:`apply_torso`."""
    return apply_torso(spec, torso, TEO_WAIST_BODY, None, emulator_control, actuation, torque_scale)
