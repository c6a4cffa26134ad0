"""HOAP-3 (Fujitsu miniature humanoid): data sheet, RobotSpec, MuJoCo model builder, FSR ZMP and stances.

Figures come from the Fujitsu *HOAP-3 instruction manual* (2006): section 1 (outline: about 0.60 m, about 8 kg),
section 6.1 (28 joints; Table 6.1-2 link lengths), section 6.2 with the attached mass sheet (link masses, CoMs,
inertias), Table 6.4-1 (allowable joint ranges), Table 6.5-1 (allowable joint torques, average / peak), section 6.6
(posture sensor; FSR foot sensors) and App. S.2 (velocity command saturation); the foot outline from the SL
HOAP-3 model's foot constants (``SL_user.h``: 0.040 / 0.068 m heel / toe, 0.0415 / 0.0315 m outer / inner edge of
the ankle) and the FSR geometry from the ``hoap3_read_sensors`` driver (``sensors.h``, ``sensors.cpp``).  The MJCF
asset ``assets/hoap3.xml`` holds the geometry, mass sheet, ranges, sites and sensors; this module holds the drive
train (torque limits, armature, damping, servo gains) and derives the model with :class:`mujoco.MjSpec`.

Joints (28, the manual's numbering within each chain; :data:`HOAP3_JOINTS`): right leg RLEG_JOINT[1..6] (hip yaw,
hip roll, hip pitch, knee, ankle pitch, ankle roll), left leg LLEG_JOINT[1..6], right arm RARM_JOINT[1..6]
(shoulder pitch, shoulder roll, shoulder yaw, elbow, fingers, hand torsion), left arm, waist BODY_JOINT[1]
(pitch), head HEAD_JOINT[1..3] (pan, tilt, roll).  The hands and the head are RC servos, the rest DC motors.
Signs at the zero pose (legs straight, ARMS HANGING): knee + = flexion, hip pitch + = the leg swings backward,
ankle pitch + = toes down, waist pitch + = the chest leans forward, right hip roll - = abduction, right
shoulder roll - = the arm swings outward, elbow - = flexion.  The manual's shoulder-pitch zero points the arm
forward; here it hangs, so ``q_model = q_manual - 90 deg``.

Estimates (EST, none published):

* torque limits: the manual's PEAK allowable torques (Table 6.5-1), times ``torque_scale``;
* armature 0.005 kg m^2 on the DC-motor joints and 0.001 kg m^2 on the RC servos; joint damping 0.1 / 0.02
  N m s/rad; no Coulomb friction (the manual gives no gear ratios, rotor inertias or friction);
* position-servo gains :data:`HOAP3_SERVO_GAINS`: the nominal stance sags by under 0.5 deg, kv near or above
  critical damping of the armature plus the link inertia;
* the split of the 0.216 kg forearm link between forearm, hand and fingers (see the asset) and the 1 mm FSR pad
  protrusion below the sole box;
* the posture-sensor position (the mc_rtc HOAP-3 module's accelerometer frame).

Mass and CoM of the compiled model (zero pose): 8.8024 kg (sheet sum; the manual says "about 8 kg"), CoM 0.3020 m
above the soles and 17 mm behind the sole centres.  With straight legs the CoM cannot reach the 0.32 m CoG height
of the thesis walking experiment: see :func:`max_com_height`.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Callable, Mapping

import mujoco
import numpy as np

from biped_envs.physics import combine_cops
from biped_envs.robots import LEG_JOINT_KINDS, LEG_JOINTS, SIDES, joint_kind, sided
from biped_envs.robots import torso as torso_variants
from biped_envs.robots.actuation import ACTUATION_MODES, compile_with_home, spec_to_radians
from biped_envs.robots.leg_ik import LegGeometry, leg_ik, mirrored_leg_geometry
from biped_envs.robots.spec import FootSpec, RobotSpec
from biped_envs.robots.stance import floor_standing_qpos
from biped_envs.validation import check_choice, check_positive, check_real

__all__ = [
    "ACTUATION_OPTIONS",
    "EMULATOR_CONTROL_OPTIONS",
    "HOAP3_ARM_JOINTS",
    "HOAP3_ASSET",
    "HOAP3_AVERAGE_TORQUE",
    "HOAP3_FSR_SENSORS",
    "HOAP3_HEAD_JOINTS",
    "HOAP3_JOINTS",
    "HOAP3_JOINT_NAMES",
    "HOAP3_LEG_JOINTS",
    "HOAP3_PEAK_TORQUE",
    "HOAP3_SERVO_GAINS",
    "HOAP3_SPEC",
    "HOAP3_TRUNK_JOINTS",
    "HOAP3_WAIST_BODY",
    "NOMINAL_COM_HEIGHT",
    "TORSO_OPTIONS",
    "actuator_force_range",
    "build_hoap3_model",
    "fsr_positions",
    "fsr_zmp",
    "hoap3_leg_geometry",
    "leg_pose",
    "max_com_height",
    "stance_for_com_height",
    "standing_qpos",
]

HOAP3_ASSET: Path = Path(__file__).resolve().parent.parent / "assets" / "hoap3.xml"

ARM_JOINT_KINDS: tuple[str, ...] = (
    "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "fingers", "wrist_yaw",
)
HOAP3_LEG_JOINTS: tuple[str, ...] = LEG_JOINTS
HOAP3_ARM_JOINTS: tuple[str, ...] = sided(ARM_JOINT_KINDS)
HOAP3_TRUNK_JOINTS: tuple[str, ...] = ("waist_pitch",)
HOAP3_HEAD_JOINTS: tuple[str, ...] = ("head_pan", "head_tilt", "head_roll")
#: all 28 joints: legs, arms, waist, head (each chain in the manual's numbering).
HOAP3_JOINTS: tuple[str, ...] = HOAP3_LEG_JOINTS + HOAP3_ARM_JOINTS + HOAP3_TRUNK_JOINTS + HOAP3_HEAD_JOINTS

#: model joint name -> the manual's joint name (section 6.1).
HOAP3_JOINT_NAMES: dict[str, str] = {
    **{f"{s}_{k}": f"{s[0].upper()}LEG_JOINT[{i}]" for s in SIDES for i, k in enumerate(LEG_JOINT_KINDS, 1)},
    **{f"{s}_{k}": f"{s[0].upper()}ARM_JOINT[{i}]" for s in SIDES for i, k in enumerate(ARM_JOINT_KINDS, 1)},
    "waist_pitch": "BODY_JOINT[1]",
    **{k: f"HEAD_JOINT[{i}]" for i, k in enumerate(HOAP3_HEAD_JOINTS, 1)},
}

# --- drive train (manual Table 6.5-1; EST where stated) ---------------------------------------------------------
#: allowable joint torque, (average, peak) N m, per joint kind (Table 6.5-1).
_TORQUES: dict[str, tuple[float, float]] = {
    "hip_yaw": (1.5, 3.0),
    "hip_roll": (2.0, 4.5),
    "hip_pitch": (1.5, 3.0),
    "knee": (2.0, 4.5),
    "ankle_pitch": (2.0, 4.5),
    "ankle_roll": (1.5, 3.0),
    "shoulder_pitch": (1.5, 3.0),
    "shoulder_roll": (1.5, 3.0),
    "shoulder_yaw": (1.5, 3.0),
    "elbow": (1.5, 3.0),
    "fingers": (0.28, 0.36),
    "wrist_yaw": (0.28, 0.36),
    "waist_pitch": (2.0, 4.5),
    "head_pan": (0.87, 1.12),
    "head_tilt": (0.87, 1.12),
    "head_roll": (0.87, 1.12),
}
HOAP3_AVERAGE_TORQUE: dict[str, float] = {k: v[0] for k, v in _TORQUES.items()}
HOAP3_PEAK_TORQUE: dict[str, float] = {k: v[1] for k, v in _TORQUES.items()}
RC_SERVO_KINDS: frozenset[str] = frozenset({"fingers", "wrist_yaw", "head_pan", "head_tilt", "head_roll"})
ARMATURE_EST: dict[bool, float] = {False: 0.005, True: 0.001}  # kg m^2: DC motor joint, RC servo (EST)
DAMPING_EST: dict[bool, float] = {False: 0.1, True: 0.02}  # N m s/rad (EST)
#: position-servo gains (kp N m/rad, kv N m s/rad), EST.
HOAP3_SERVO_GAINS: dict[str, tuple[float, float]] = {
    "hip_yaw": (50.0, 1.0),
    "hip_roll": (150.0, 3.0),
    "hip_pitch": (150.0, 3.0),
    "knee": (150.0, 3.0),
    "ankle_pitch": (150.0, 3.0),
    "ankle_roll": (150.0, 3.0),
    "shoulder_pitch": (30.0, 0.5),
    "shoulder_roll": (30.0, 0.5),
    "shoulder_yaw": (20.0, 0.3),
    "elbow": (20.0, 0.3),
    "fingers": (2.0, 0.05),
    "wrist_yaw": (2.0, 0.05),
    "waist_pitch": (400.0, 4.0),
    "head_pan": (10.0, 0.2),
    "head_tilt": (10.0, 0.2),
    "head_roll": (10.0, 0.2),
}

ACTUATION_OPTIONS: tuple[str, ...] = tuple(ACTUATION_MODES)

# --- published figures ---------------------------------------------------------------------------------------
_PUBLISHED: dict[str, float] = {
    "mass": 8.80,  # mass sheet sum (legs 2 x 1.4647, arms 2 x 0.8565, pelvis 0.417, head 0.483, body 3.26)
    "height": 0.603,  # sole to waist 0.305 + 0.125 + 0.103 (neck) + 0.070 (head top above the tilt axis)
    "pelvis_height": 0.305,  # waist-pitch joint above the soles at the zero pose
    "com_height": 0.302,  # whole-body CoM above the soles at the zero pose (mass-sheet FK, arms down)
    "thigh": 0.105,  # LEG_LINK2
    "shank": 0.105,  # LEG_LINK3
    "ankle_height": 0.040,  # LEG_LINK4: ankle axes to the sole
    "hip_spacing": 0.078,  # 2 x LEG_LINK1
    "waist_to_hip": 0.055,  # WAIST_LINK1: waist joint down to the hip axes
    "hip_x": -0.035,  # -WAIST_LINK2: hip axes behind the waist joint
    "waist_to_shoulder": 0.125,  # BODY_LINK1
    "shoulder_spacing": 0.222,  # 2 x ARM_LINK1
    "upper_arm": 0.111,  # ARM_LINK2
    "neck": 0.103,  # HEAD_LINK1
    "sole_length": 0.108,  # SL foot: heel 0.040 + toe 0.068
    "sole_width": 0.073,  # SL foot: outer 0.0415 + inner 0.0315
    "ankle_to_heel": 0.040,
    "ankle_to_outer_edge": 0.0415,
    "sole_thickness": 0.010,  # SL FOOTTHICK
    "fsr_front": 0.0555,  # FSR rows ahead of / behind the ankle (driver sensors.h)
    "fsr_back": 0.0275,
    "fsr_outer": 0.0285,  # FSR columns outward / inward of the ankle
    "fsr_inner": 0.0185,
    "joint_speed": 4.76,  # rad/s: 57 pulse/ms saturation (App. S.2) / 0.209 pulse/ms per deg/s (Table 6.3-2), EST
    "walk_com_height": 0.32,  # the thesis walking experiment's CoG height (not reachable, see max_com_height)
}

#: nominal (walking) stance: the whole-body CoM 0.29 m above the soles, centred over them; knees at 41.3 deg,
#: which leaves bend for 8 cm steps (the straight-leg CoM is 0.302 m; see :func:`max_com_height`).
NOMINAL_COM_HEIGHT: float = 0.29
#: waist-joint height above the floor and forward shift (from its zero-pose position over the feet) of that
#: stance, solved by :func:`stance_for_com_height` on the compiled model (a test checks them).
_NOMINAL_PELVIS_HEIGHT: float = 0.290865764
_NOMINAL_PELVIS_X: float = 0.015931215
_FSR_PLACES: tuple[tuple[str, str], ...] = (("front", "outer"), ("front", "inner"),
                                            ("back", "outer"), ("back", "inner"))
#: side -> the four FSR sensor (and site) names of that sole.
HOAP3_FSR_SENSORS: dict[str, tuple[str, ...]] = {
    side: tuple(f"{side}_fsr_{row}_{col}" for row, col in _FSR_PLACES) for side in SIDES
}


def fsr_positions(side: str) -> np.ndarray:
    """``(4, 3)`` FSR points of ``side``'s sole in the ankle frame (order of :data:`HOAP3_FSR_SENSORS`).

    x = +fsr_front / -fsr_back, y = fsr_outer outward / fsr_inner inward of the ankle, z = -ankle_height (the sole
    plane) -- the driver's ``sensors.h`` geometry (manual section 6.6.3: four FSRs at the corners of each sole).
    """
    check_choice("side", side, SIDES)
    out = 1.0 if side == "left" else -1.0  # outward = -y on the right foot
    pub = _PUBLISHED
    xs = {"front": pub["fsr_front"], "back": -pub["fsr_back"]}
    ys = {"outer": out * pub["fsr_outer"], "inner": -out * pub["fsr_inner"]}
    return np.array([[xs[r], ys[c], -pub["ankle_height"]] for r, c in _FSR_PLACES])


def _foot(side: str) -> FootSpec:
    return FootSpec(
        body=f"{side}_foot",
        sole_site=f"{side}_sole",
        length=_PUBLISHED["sole_length"],
        width=_PUBLISHED["sole_width"],
        ankle_to_heel=_PUBLISHED["ankle_to_heel"],
        ankle_height=_PUBLISHED["ankle_height"],
        contact_sensor=f"{side}_foot_contact",
    )


def hoap3_leg_geometry(side: str) -> LegGeometry:
    """HOAP-3's leg (``side`` = ``"right"`` or ``"left"``) in the WAIST frame (the waist-pitch joint).

    Figures (``HOAP3_SPEC.published``; HOAP-3 instruction manual Table 6.1-2): hip yaw, roll and pitch axes intersect
    at (-WAIST_LINK2, -/+LEG_LINK1, -WAIST_LINK1) = (-0.035, -/+0.039, -0.055); thigh LEG_LINK2 = 0.105, shank
    LEG_LINK3 = 0.105, no jog; the sole frame sits LEG_LINK4 = 0.040 below the ankle, at the centre of the
    0.108 x 0.073 m sole outline (0.014 m ahead of the ankle, 0.005 m outward; the SL HOAP-3 foot constants).
    """
    pub = _PUBLISHED
    return mirrored_leg_geometry(
        side,
        hip_offset=(pub["hip_x"], -0.5 * pub["hip_spacing"], -pub["waist_to_hip"]),
        hip_yaw_to_roll=0.0,
        thigh=pub["thigh"],
        shank=pub["shank"],
        ankle_to_sole=(
            0.5 * pub["sole_length"] - pub["ankle_to_heel"],
            -(pub["ankle_to_outer_edge"] - 0.5 * pub["sole_width"]),
            -pub["ankle_height"],
        ),
    )


def leg_pose(pelvis_height: float, pelvis_x: float = 0.0) -> dict[str, float]:
    """Leg joint angles (name -> rad) of a symmetric flat-footed stance, by the analytic leg IK.

    The soles lie flat on the floor where they are at the zero pose (sole centres 0.044 m either side of the
    mid-plane); the pelvis (WAIST frame) is upright, ``pelvis_height`` above the floor and ``pelvis_x`` ahead of
    its zero-pose position.  Raises ValueError (from the IK) if the stance is out of the legs' reach.
    """
    h = check_real("pelvis_height", pelvis_height, low=0.0, low_open=True)
    dx = check_real("pelvis_x", pelvis_x)
    pose: dict[str, float] = {}
    for side in SIDES:
        geom = hoap3_leg_geometry(side)
        sole = np.array(geom.hip_offset) + np.array(geom.ankle_to_sole) + [0.0, 0.0, -(geom.thigh + geom.shank)]
        sole[2] = 0.0  # the zero-pose sole position, in the floor frame with the pelvis at x = y = 0
        q = leg_ik(geom, (np.array([dx, 0.0, h]), np.eye(3)), (sole, np.eye(3)))
        pose.update({f"{side}_{kind}": float(a) for kind, a in zip(LEG_JOINT_KINDS, q)})
    return pose


HOAP3_SPEC: RobotSpec = RobotSpec(
    name="hoap3",
    joints=HOAP3_JOINTS,
    actuators=HOAP3_JOINTS,
    feet=(_foot("right"), _foot("left")),
    published=_PUBLISHED,
    nominal_pose={
        **leg_pose(_NOMINAL_PELVIS_HEIGHT, _NOMINAL_PELVIS_X),
        **{j: 0.0 for j in HOAP3_ARM_JOINTS + HOAP3_TRUNK_JOINTS + HOAP3_HEAD_JOINTS},
    },
    sources=(
        "Fujitsu HOAP-3 instruction manual (2006): sec. 1, sec. 6.1 Table 6.1-2, sec. 6.2 mass sheet, "
        "Table 6.4-1, Table 6.5-1, sec. 6.6; SL HOAP-3 model SL_user.h (foot); hoap3_read_sensors sensors.h (FSRs)"
    ),
)


def actuator_force_range(joint: str, torque_scale: float = 1.0) -> float:
    """Symmetric actuator force limit (N m) of ``joint``: the manual's peak allowable torque x ``torque_scale``."""
    kind = joint_kind(joint)
    if kind not in HOAP3_PEAK_TORQUE:
        raise ValueError(f"joint={joint!r} is not a HOAP-3 joint; choose one of {', '.join(HOAP3_JOINTS)}")
    return HOAP3_PEAK_TORQUE[kind] * torque_scale


# --- torso variants ------------------------------------------------------------------------------------------

#: the body whose subtree is the upper body (chest with arms and head, on the waist-pitch joint).
HOAP3_WAIST_BODY: str = "chest"
_UPPER_BODY_POSE: dict[str, float] = {
    j: HOAP3_SPEC.nominal_pose[j] for j in HOAP3_ARM_JOINTS + HOAP3_TRUNK_JOINTS + HOAP3_HEAD_JOINTS
}


def _full_torso(spec: mujoco.MjSpec, emulator_control: str | None, actuation: str, scale: float) -> None:
    """``"full"``: the articulated upper body of the asset (waist, arms, head), held by its servos."""
    torso_variants.full_torso(spec, HOAP3_WAIST_BODY)


def _rigid_torso(spec: mujoco.MjSpec, emulator_control: str | None, actuation: str, scale: float) -> None:
    """``"rigid"``: the upper body lumped into the chest, welded at the nominal upper-body pose."""
    torso_variants.rigid_torso(spec, HOAP3_WAIST_BODY, _UPPER_BODY_POSE)


def _emulator_torso(spec: mujoco.MjSpec, emulator_control: str | None, actuation: str, scale: float) -> None:
    """``"emulator"``: the RPPP torso emulator sized to the upper body at its nominal pose."""
    torso_variants.emulator_torso(spec, HOAP3_WAIST_BODY, _UPPER_BODY_POSE, emulator_control or "trajectory",
                                  actuation, scale)


#: torso option -> the function that edits the asset's spec into that variant (:mod:`biped_envs.robots.torso`).
_TORSO_VARIANTS: dict[str, Callable[[mujoco.MjSpec, str | None, str, float], None]] = {
    "full": _full_torso,
    "rigid": _rigid_torso,
    "emulator": _emulator_torso,
}
TORSO_OPTIONS: tuple[str, ...] = tuple(_TORSO_VARIANTS)
EMULATOR_CONTROL_OPTIONS: tuple[str, ...] = torso_variants.EMULATOR_CONTROLS


@functools.lru_cache(maxsize=16)
def build_hoap3_model(
    torso: str = "full",
    actuation: str = "position",
    torque_scale: float = 1.0,
    emulator_control: str | None = None,
) -> mujoco.MjModel:
    """Compile HOAP-3's model from ``assets/hoap3.xml``.

    Args:
        torso: ``"full"``: the articulated upper body (waist pitch, two 6-joint arms, 3-joint head) held by its
            position servos at the nominal pose; ``"rigid"``: the upper body lumped into one rigid chest welded
            to the pelvis (same mass, CoM and inertia about the waist); ``"emulator"``: the 4-DOF RPPP torso
            emulator in its place (:func:`biped_envs.robots.torso.emulator_torso`).  Every variant has the
            6-axis wrench sensor ``torso_force`` / ``torso_torque`` at the waist (:mod:`biped_envs.robots.torso`).
        actuation: ``"position"`` (PD servos, gains :data:`HOAP3_SERVO_GAINS`) or ``"torque"`` (motors); the
            control is normalized to [-1, 1] either way (:mod:`biped_envs.robots.actuation`).
        torque_scale: factor (> 0) on every torque limit (the manual's peak torques, Table 6.5-1).
        emulator_control: only with ``torso="emulator"``: ``"trajectory"`` (default; the emulator joints follow
            a trajectory fed at run time through servos ``<joint>_trajectory`` in actuator group 3, ctrl in m /
            rad) or ``"policy"`` (the emulator joints are actuators like the others: actions).

    The model has a keyframe ``home``: the nominal stance (:data:`HOAP3_SPEC` ``.nominal_pose``, CoM
    :data:`NOMINAL_COM_HEIGHT` above the soles) with the soles flat on the floor and, for servos, ``ctrl`` holding
    the nominal targets.  Models are cached per argument tuple: treat them as read-only.

    Raises:
        ValueError: for an unknown ``torso``, ``actuation`` or ``emulator_control`` (naming the value and the
            allowed ones), ``emulator_control`` without ``torso="emulator"``, or a non-positive ``torque_scale``
            (TypeError if it is not a real number).
    """
    control = torso_variants.check_torso_options(torso, emulator_control)
    check_choice("actuation", actuation, ACTUATION_OPTIONS)
    scale = check_positive("torque_scale", torque_scale)

    spec = mujoco.MjSpec.from_file(str(HOAP3_ASSET))
    spec_to_radians(spec)
    # the drive train first: the torso variant sizes the emulator from the upper body's joints, armature included
    for name in [actuator.target for actuator in spec.actuators if actuator.target in HOAP3_JOINTS]:
        rc = joint_kind(name) in RC_SERVO_KINDS
        joint = spec.joint(name)
        joint.armature = ARMATURE_EST[rc]
        joint.damping = [DAMPING_EST[rc], 0.0, 0.0]
    _TORSO_VARIANTS[torso](spec, control, actuation, scale)
    joints = [actuator.target for actuator in spec.actuators if actuator.target in HOAP3_JOINTS]
    kinds = [joint_kind(name) for name in joints]
    return compile_with_home(spec, joints, actuation, [actuator_force_range(name, scale) for name in joints],
                             [HOAP3_SERVO_GAINS[k][0] for k in kinds], [HOAP3_SERVO_GAINS[k][1] for k in kinds],
                             standing_qpos)


# --- stances -------------------------------------------------------------------------------------------------


def standing_qpos(
    model: mujoco.MjModel, pose: Mapping[str, float] | None = None, com_height: float | None = None
) -> np.ndarray:
    """qpos of the robot standing with its lowest sole corner on the floor (z = 0).

    The pelvis sits at x = y = 0, upright; the joints in ``pose`` (name -> rad; default
    ``HOAP3_SPEC.nominal_pose``) are set, the others stay at ``model.qpos0``; the pelvis height puts the lowest
    corner of the two sole outlines on z = 0 (for a flat-footed pose, the FSR pads of both soles touch the floor).
    With ``com_height`` (m) the legs take the flat-footed stance of :func:`stance_for_com_height` (the CoM at that
    height, above the sole centres, for the upper body in ``pose``; ``pose`` may then only set upper-body joints).

    Raises:
        ValueError: if ``pose`` names a joint the model does not have, or a leg joint together with
            ``com_height``; if ``com_height`` is out of the legs' reach.
    """
    if com_height is not None:
        upper = dict(pose or {})
        legs = sorted(set(upper) & set(HOAP3_LEG_JOINTS))
        if legs:
            raise ValueError(f"pose sets the leg joints {legs} together with com_height={com_height!r}; "
                             "com_height decides the legs")
        pose = {**upper, **leg_pose(*stance_for_com_height(model, com_height, upper))}
    if pose is None:  # the nominal pose of the joints this torso variant has
        pose = {j: a for j, a in HOAP3_SPEC.nominal_pose.items()
                if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) >= 0}
    return floor_standing_qpos(model, pose, HOAP3_SPEC.feet)


def _com_of_stance(model: mujoco.MjModel, data: mujoco.MjData, pose: Mapping[str, float]) -> np.ndarray:
    """Whole-body CoM (floor frame) of the flat-footed stance ``pose`` (joints not in it at qpos0)."""
    data.qpos[:] = standing_qpos(model, pose)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return data.subtree_com[model.body("pelvis").id].copy()


def _sole_mid_x(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    return float(np.mean([data.site(f.sole_site).xpos[0] for f in HOAP3_SPEC.feet]))


def stance_for_com_height(
    model: mujoco.MjModel,
    com_height: float,
    upper_pose: Mapping[str, float] | None = None,
    tol: float = 1e-9,
    max_iter: int = 100,
) -> tuple[float, float]:
    """``(pelvis_height, pelvis_x)`` of the :func:`leg_pose` stance whose CoM is ``com_height`` above the floor and
    straight above the midpoint of the sole centres, with the upper-body joints at ``upper_pose`` (name -> rad;
    the others at ``model.qpos0``).

    Fixed-point iteration: move the pelvis by the CoM error (the pelvis carries most of the mass, so the CoM
    follows it with a gain near 1 and the error shrinks geometrically).

    Raises:
        ValueError: if the legs cannot reach the stance (e.g. a CoM above the straight-leg height).
    """
    z_target = check_positive("com_height", com_height)
    data = mujoco.MjData(model)
    h = _PUBLISHED["pelvis_height"] + z_target - _PUBLISHED["com_height"]
    dx = 0.0
    for _ in range(max_iter):
        try:
            com = _com_of_stance(model, data, {**(upper_pose or {}), **leg_pose(h, dx)})
        except ValueError as err:
            raise ValueError(f"com_height={com_height!r} m is out of the legs' reach: {err}") from err
        ex, ez = _sole_mid_x(model, data) - com[0], z_target - com[2]
        if abs(ex) < tol and abs(ez) < tol:
            return h, dx
        h, dx = h + ez, dx + ex
    raise ValueError(f"com_height={com_height!r}: stance did not converge in {max_iter} iterations")


def max_com_height(model: mujoco.MjModel, min_knee: float, tol: float = 1e-9, max_iter: int = 100) -> float:
    """Highest CoM height (m above the soles) of a centred flat-footed stance with both knees >= ``min_knee`` (rad).

    In the symmetric stance of :func:`leg_pose` the hip-to-ankle distance is ``D = sqrt(L1^2 + L2^2 + 2 L1 L2 cos
    q_knee)`` (law of cosines), so raising the pelvis straightens the knee: the bound is the stance with the knee
    at ``min_knee``.  The hip sits ``dh = hip_x + dx - x_ankle`` ahead of the ankle, hence the waist height
    ``h = ankle_height + sqrt(D^2 - dh^2) + waist_to_hip``; the forward offset ``dx`` is iterated (as in
    :func:`stance_for_com_height`) until the CoM is above the sole centres.
    """
    knee = check_real("min_knee", min_knee, low=0.0, high=math.radians(120.0))
    pub = _PUBLISHED
    l1, l2 = pub["thigh"], pub["shank"]
    reach = math.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * math.cos(knee))
    data = mujoco.MjData(model)
    x_ankle = pub["hip_x"]  # the soles stay where they are at the zero pose: ankle straight below the hip
    dx = 0.0
    for _ in range(max_iter):
        dh = pub["hip_x"] + dx - x_ankle
        h = pub["ankle_height"] + math.sqrt(reach * reach - dh * dh) + pub["waist_to_hip"]
        com = _com_of_stance(model, data, leg_pose(h, dx))
        ex = _sole_mid_x(model, data) - com[0]
        if abs(ex) < tol:
            return float(com[2])
        dx += ex
    raise ValueError(f"min_knee={min_knee!r}: stance did not converge in {max_iter} iterations")


# --- FSR read-outs -------------------------------------------------------------------------------------------


def fsr_zmp(model: mujoco.MjModel, data: mujoco.MjData, min_normal_force: float = 1.0) -> tuple[np.ndarray, bool]:
    """ZMP on the floor from the eight FSR readings, as the HOAP-3 driver computes it.

    ``p = sum_i f_i p_i / sum_i f_i`` over the four FSRs of each sole (manual section 6.6.3; driver
    ``sensors.cpp``), with ``f_i`` the normal force of FSR ``i`` (its ``touch`` sensor) and ``p_i`` the FSR point
    on the floor (its site).  Over both soles this is the force-weighted mean of the per-foot CoPs
    (:func:`biped_envs.physics.combine_cops`).

    Returns:
        ``(zmp (2,), valid)``; invalid (total force below ``min_normal_force``) gives the plain mean of the points.
    """
    names = [n for side in SIDES for n in HOAP3_FSR_SENSORS[side]]
    forces = np.array([data.sensor(n).data[0] for n in names])
    points = np.array([data.site(n).xpos[:2] for n in names])
    zmp, valid = combine_cops(points[None], forces[None], (forces > 0.0)[None], min_normal_force)
    return zmp[0], bool(valid[0])
