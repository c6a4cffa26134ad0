"""TEO (UC3M RoboticsLab) lower body: data sheet, RobotSpec and MuJoCo model builder.

Every figure comes from docs/sources.md#teo-repositories (the TEO data sheet; source keys DM = teo-developer-manual,
OR = teo-openrave-models, GZ = teo-gazebo-models, CF = teo-configuration-files, GE = gait-experiments, as listed
there).  The MJCF asset ``assets/teo.xml`` holds the geometry, inertial data, joint ranges, sites and sensors; this
module holds the drive-train tables (gear ratios, torques, armature, damping, servo gains) and derives the model
variants from that one asset with :class:`mujoco.MjSpec`.

Joint naming (docs/sources.md#teo-structure): TEO names a joint after the plane it moves in (Axial = yaw about z,
Sagittal = roll about x, Frontal = pitch about y); every axis is positive about +x, +y or +z on both legs.
Signs in the zero pose:
knee + = flexion, hip pitch + = the leg swings backward, ankle pitch + = toes down, trunk pitch + = lean forward.

Estimates (EST, none of them is published; docs/sources.md#teo-actuators notes (a) and (e)):

* force ranges: 1.5 x the DM design-max joint torques (``TEO_DESIGN_MAX_TORQUE``); the trunk has no published
  design torque, so its range is 1.5 x the EST continuous torque of docs/sources.md#teo-actuators
  (``TEO_TRUNK_EST_TORQUE``);
* armature: J_rotor * N**2 with J_rotor = 1e-5 kg m^2 (EC45 flat order of magnitude) and N the total ratio;
* joint damping: 1.0 N m s/rad on every joint (GZ's 0.001 is a simulator tuning value, not a measurement);
  no Coulomb friction (frictionloss 0);
* position-servo gains ``TEO_SERVO_GAINS`` (kp in N m/rad, kv in N m s/rad): kp large enough that the nominal
  stance sags by under 0.5 deg, kv near critical damping of the armature plus the link inertia (zeta ~ 0.7-1);
* the whole published foot mass (3.1334 kg) sits above the JR3 ankle sensor (GZ places the sensor 0.113 m below the
  ankle axes); the sole plate below it is massless, so the sensor reads the full ground reaction;
* the arms and the head are rigid (hanging, docs/sources.md#teo-upper-body) in the ``"rigid"`` and ``"trunk_joints"``
  variants; ``"articulated"`` actuates them too (6 joints per arm, neck yaw and pitch: TEO's 28 joints), with force
  ranges 1.5 x the EST continuous torques of docs/sources.md#teo-upper-body and EST servo gains;
* the IMU site is GZ's ``waist_imu`` position (0.05 m above the trunk-pitch joint, on the torso) but aligned with
  the torso frame (GZ's 180 deg flip about y is not adopted: the real mounting is unknown).

Actuators follow :mod:`biped_envs.robots.actuation`: the control is normalized to [-1, 1] for both kinds (a servo
target maps affinely onto the joint's soft range; a motor gives ``ctrl x limit``).

Mass and CoM of the compiled model (zero pose): 55.900 kg, CoM (7.2, -2.1, 15.8) mm from the root, i.e. 0.8608 m
above the floor (docs/sources.md#teo-inertia quotes 16.6 mm with OR's 0.202 m forearm; this model uses DM's
l7 = 0.215 m).

Force-sensor convention: a MuJoCo ``force``/``torque`` sensor reads the wrench that the parent (the ankle) exerts on
the sole plate, in the ``*_ft`` site frame (foot-aligned, z up).  In stance that is minus the ground reaction, so the
vertical force is negative; the CoP formulas of docs/sources.md#zmp are invariant to that overall sign.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Mapping

import mujoco
import numpy as np

from biped_envs.robots import LEG_JOINT_KINDS, LEG_JOINTS, SIDES, joint_kind, sided
from biped_envs.robots import torso as torso_variants
from biped_envs.robots.actuation import ACTUATION_MODES, compile_with_home, spec_to_radians
from biped_envs.robots.leg_ik import LegGeometry, mirrored_leg_geometry
from biped_envs.robots.spec import FootSpec, RobotSpec
from biped_envs.robots.stance import floor_standing_qpos
from biped_envs.validation import check_choice, check_positive

__all__ = [
    "TEO_ASSET",
    "TEO_BODY_NAMES",
    "TEO_CAN_IDS",
    "TEO_DESIGN_MAX_TORQUE",
    "TEO_GEAR_RATIO",
    "TEO_JOINT_NAMES",
    "TEO_LEG_JOINTS",
    "TEO_SERVO_GAINS",
    "TEO_SPEC",
    "TEO_TRUNK_EST_TORQUE",
    "TEO_TRUNK_JOINTS",
    "TEO_ARM_JOINTS",
    "TEO_NECK_JOINTS",
    "UPPER_BODY_OPTIONS",
    "ACTUATION_OPTIONS",
    "actuator_force_range",
    "joint_speed_limit",
    "build_teo_model",
    "standing_qpos",
    "teo_leg_geometry",
    "upper_body_joints",
]

TEO_ASSET: Path = Path(__file__).resolve().parent.parent / "assets" / "teo.xml"

TEO_LEG_JOINTS: tuple[str, ...] = LEG_JOINTS
TEO_TRUNK_JOINTS: tuple[str, ...] = ("trunk_yaw", "trunk_pitch")
ARM_JOINT_KINDS: tuple[str, ...] = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_yaw",
                                    "wrist_pitch")
TEO_ARM_JOINTS: tuple[str, ...] = sided(ARM_JOINT_KINDS)
TEO_NECK_JOINTS: tuple[str, ...] = ("neck_yaw", "neck_pitch")
#: the arm and neck joints of ``upper_body="articulated"`` (docs/sources.md#teo-upper-body, CF soft limits in deg,
#: right (left)): joint -> (the body it moves, axis, range R, range L); each joint sits at its body's frame origin.
_ARM_NECK_JOINTS: dict[str, tuple[str, tuple[float, float, float], tuple[float, float], tuple[float, float]]] = {
    "shoulder_pitch": ("shoulder_pitch_link", (0, 1, 0), (-98.1, 106.0), (-96.8, 113.2)),
    "shoulder_roll": ("shoulder_roll_link", (1, 0, 0), (-75.5, 22.4), (-23.9, 76.5)),
    "shoulder_yaw": ("upper_arm", (0, 0, 1), (-80.1, 57.0), (-51.6, 84.1)),
    "elbow": ("forearm", (0, 1, 0), (-99.6, 98.4), (-101.1, 96.8)),
    "wrist_yaw": ("wrist_yaw_link", (0, 0, 1), (-80.4, 99.6), (-101.3, 76.4)),
    "wrist_pitch": ("hand", (0, 1, 0), (-115.1, 44.7), (-113.3, 61.3)),
    "neck_yaw": ("neck_yaw_link", (0, 0, 1), (-60.0, 60.0), (-60.0, 60.0)),
    "neck_pitch": ("head", (0, 1, 0), (-10.0, 10.0), (-10.0, 10.0)),
}

_TEO_KIND_NAMES = {
    "hip_yaw": "Axial{}Hip",
    "hip_roll": "Sagittal{}Hip",
    "hip_pitch": "Frontal{}Hip",
    "knee": "Frontal{}Knee",
    "ankle_pitch": "Frontal{}Ankle",
    "ankle_roll": "Sagittal{}Ankle",
}

#: model joint name -> TEO's joint name (docs/sources.md#teo-leg-joints, #teo-structure).
TEO_JOINT_NAMES: dict[str, str] = {
    **{
        f"{side}_{kind}": _TEO_KIND_NAMES[kind].format(side.capitalize())
        for side in SIDES
        for kind in LEG_JOINT_KINDS
    },
    "trunk_yaw": "AxialTrunk",
    "trunk_pitch": "FrontalTrunk",
    **{
        f"{side}_{kind}": f"{plane}{side.capitalize()}{part}"
        for side in SIDES
        for kind, (plane, part) in zip(ARM_JOINT_KINDS, (("Frontal", "Shoulder"), ("Sagittal", "Shoulder"),
                                                         ("Axial", "Shoulder"), ("Frontal", "Elbow"),
                                                         ("Axial", "Wrist"), ("Frontal", "Wrist")))
    },
    "neck_yaw": "AxialNeck",
    "neck_pitch": "FrontalNeck",
}

#: model joint name -> CAN id of its iPOS driver (docs/sources.md#teo-leg-joints "CAN id R/L").
TEO_CAN_IDS: dict[str, int] = {
    **{f"right_{kind}": can for kind, can in zip(LEG_JOINT_KINDS, (6, 5, 4, 3, 2, 1))},
    **{f"left_{kind}": can for kind, can in zip(LEG_JOINT_KINDS, (7, 8, 9, 10, 11, 12))},
    "trunk_yaw": 13,
    "trunk_pitch": 14,
}

#: model body name -> TEO (DM) link name.
TEO_BODY_NAMES: dict[str, str] = {
    "pelvis": "RootWaist",
    "trunk_yaw_link": "AxialWaist",
    "torso": "FrontalWaist",
    **{
        f"{side}_{body}": f"{side.capitalize()}{dm}"
        for side in SIDES
        for body, dm in (
            ("hip_yaw_link", "AxialHip"),
            ("hip_roll_link", "SagittalHip"),
            ("thigh", "FrontalHip"),
            ("shank", "FrontalKnee"),
            ("ankle_pitch_link", "FrontalAnkle"),
            ("ankle_roll_link", "SagittalAnkle"),
        )
    },
}

# --- drive train (docs/sources.md#teo-actuators) ----------------------------------------------------------------------
#: total transmission ratio N = Harmonic Drive 160:1 x belt ratio (CF).
TEO_GEAR_RATIO: dict[str, float] = {
    "hip_yaw": 160 * 2.5,
    "hip_roll": 160 * 3.27,
    "hip_pitch": 160 * 1.2,
    "knee": 160 * 1.47,
    "ankle_pitch": 160 * 1.69,
    "ankle_roll": 160 * 1.47,
    "trunk_yaw": 160.0,
    "trunk_pitch": 160 * 3.0,
    # arms and neck (docs/sources.md#teo-upper-body: motor / ratio)
    "shoulder_pitch": 160.0,
    "shoulder_roll": 160.0,
    "shoulder_yaw": 100.0,
    "elbow": 160.0,
    "wrist_yaw": 100.0,
    "wrist_pitch": 100.0,
    "neck_yaw": 100.0,
    "neck_pitch": 100.0,
}
#: DM motores-protecciones-piernas.csv design-max joint torque (N m).
TEO_DESIGN_MAX_TORQUE: dict[str, float] = {
    "hip_yaw": 7.24,
    "hip_roll": 84.41,
    "hip_pitch": 25.99,
    "knee": 61.86,
    "ankle_pitch": 59.43,
    "ankle_roll": 49.70,
}
#: EST continuous torque Tnom * N of the trunk joints (docs/sources.md#teo-actuators table), N m.
TEO_TRUNK_EST_TORQUE: dict[str, float] = {"trunk_yaw": 17.0, "trunk_pitch": 45.0}
#: EST continuous torque of the arm and neck joints (docs/sources.md#teo-upper-body: 411815 x 160 about 17 N m,
#: 411815 x 100 11, 400108 x 100 9, 339282 x 100 7; the neck's 339282 x 100 as the wrist pitch), N m.
TEO_ARM_NECK_EST_TORQUE: dict[str, float] = {"shoulder_pitch": 17.0, "shoulder_roll": 17.0, "shoulder_yaw": 11.0,
                                             "elbow": 17.0, "wrist_yaw": 9.0, "wrist_pitch": 7.0,
                                             "neck_yaw": 7.0, "neck_pitch": 7.0}
FORCE_RANGE_FACTOR: float = 1.5  # EST, docs/sources.md#teo-actuators note (a)
ROTOR_INERTIA_EST: float = 1e-5  # kg m^2, EST, docs/sources.md#teo-actuators note (e)
JOINT_DAMPING_EST: float = 1.0  # N m s / rad, EST
#: position-servo gains (kp N m/rad, kv N m s/rad), EST.
TEO_SERVO_GAINS: dict[str, tuple[float, float]] = {
    "hip_yaw": (300.0, 30.0),
    "hip_roll": (1500.0, 120.0),
    "hip_pitch": (1000.0, 60.0),
    "knee": (1500.0, 80.0),
    "ankle_pitch": (1200.0, 60.0),
    "ankle_roll": (1000.0, 50.0),
    "trunk_yaw": (300.0, 20.0),
    "trunk_pitch": (1000.0, 100.0),
    # arms and neck: kp holds the hanging arm's gravity moment at a 20 deg swing (about 6 N m) within 1.2 deg, kv
    # about critical damping of the armature (1e-5 N^2) plus the link inertia about the joint
    "shoulder_pitch": (300.0, 30.0),
    "shoulder_roll": (300.0, 30.0),
    "shoulder_yaw": (100.0, 7.0),
    "elbow": (200.0, 15.0),
    "wrist_yaw": (100.0, 7.0),
    "wrist_pitch": (100.0, 7.0),
    "neck_yaw": (100.0, 7.0),
    "neck_pitch": (100.0, 7.0),
}

#: nominal speed (rpm) of each joint's motor: DM docs/csv/motores-protecciones-piernas.csv (402686: 6330 rpm,
#: 339287: 3360 rpm), motors per joint from the CF node ini files; 411815 (left hip pitch, right ankle pitch,
#: trunk yaw) has no data sheet and is EST equal to 402686 (same EC45 flat 70 W class and torque constant).
TEO_MOTOR_NOMINAL_RPM: dict[str, float] = {
    "hip_yaw": 3360.0,
    "hip_roll": 6330.0,
    "hip_pitch": 6330.0,
    "knee": 6330.0,
    "ankle_pitch": 6330.0,
    "ankle_roll": 6330.0,
    "trunk_yaw": 6330.0,
    "trunk_pitch": 3360.0,
    # arms and neck: 411815 EST as 402686, 400108 EST as 339287, 339282 4760 rpm (DM)
    "shoulder_pitch": 6330.0,
    "shoulder_roll": 6330.0,
    "shoulder_yaw": 6330.0,
    "elbow": 6330.0,
    "wrist_yaw": 3360.0,
    "wrist_pitch": 4760.0,
    "neck_yaw": 4760.0,
    "neck_pitch": 4760.0,
}
#: the joint drivers' software velocity limit: CF share/robots/teo/nodes/common-ipos.ini ``maxVel 50`` (deg/s).
TEO_SOFTWARE_MAX_SPEED: float = math.radians(50.0)
JOINT_SPEED_SOURCES: tuple[str, ...] = ("motor", "software")


def joint_speed_limit(joint: str, source: str = "motor") -> float:
    """Largest speed (rad/s) of TEO joint ``joint``.

    ``"motor"``: the motor's nominal speed through the transmission, omega = 2 pi n_nom / (60 N) (DM
    motores-protecciones-piernas.csv n_nom, CF total ratio N; e.g. knee 6330 rpm / 235.2 = 2.82 rad/s);
    ``"software"``: the drivers' configured limit of 50 deg/s (CF common-ipos.ini ``maxVel``) on every joint.
    """
    check_choice("joint speed source", source, JOINT_SPEED_SOURCES)
    kind = joint_kind(joint)
    if kind not in TEO_GEAR_RATIO:
        raise ValueError(f"unknown TEO joint {joint!r}")
    if source == "software":
        return TEO_SOFTWARE_MAX_SPEED
    return 2.0 * math.pi * TEO_MOTOR_NOMINAL_RPM[kind] / (60.0 * TEO_GEAR_RATIO[kind])


UPPER_BODY_OPTIONS: tuple[str, ...] = ("rigid", "trunk_joints", "articulated", "none")
ACTUATION_OPTIONS: tuple[str, ...] = tuple(ACTUATION_MODES)

# --- published figures (docs/sources.md#teo-structure, #teo-link-lengths, #teo-foot, #teo-inertia) --------------------
_PUBLISHED: dict[str, float] = {
    "mass": 55.9,  # docs/sources.md#teo-inertia: sum of the DM link masses
    "lower_body_mass": 24.06158,  # docs/sources.md#teo-inertia: RootWaist + both legs' links (DM),
                                  # the upper_body="none" model
    "pelvis_height": 0.845,  # docs/sources.md#teo-structure: root above the floor in the zero pose (GZ)
    "com_height": 0.862,  # docs/sources.md#teo-inertia: FK of the relative table (approx.)
    "hip_yaw_to_roll": 0.092,  # l9
    "thigh": 0.330,  # l10
    "shank": 0.300,  # l11
    "ankle_height": 0.123,  # l12
    "hip_spacing": 0.292,  # 2 x l13
    "ankle_spacing": 0.257,  # 2 x (l13 - l16)
    "shank_jog": 0.0175,  # l16
    "sole_length": 0.245,  # GE
    "sole_width": 0.14,  # GE
    "ankle_to_heel": 0.070,  # OR foot mesh bounding box
    "ft_height": 0.010,  # GZ: JR3 0.113 below the ankle axes
    "trunk_height": 0.1932,  # l0: root to the trunk joints
    "imu_above_trunk_pitch": 0.05,  # GZ waist_imu
}

_NOMINAL_KNEE_BEND = math.radians(10.0)  # x: hip pitch -x, knee +2x, ankle pitch -x


def teo_leg_geometry(side: str) -> LegGeometry:
    """TEO's leg (``side`` = ``"right"`` or ``"left"``) from ``TEO_SPEC.published``.

    Figures: TEO developer manual, ``docs/csv/lengths.csv`` (l9-l13, l16) and the foot of the gait-experiments
    defaults and the OpenRAVE foot mesh (docs/sources.md#teo-link-lengths, #teo-foot).

    Hip yaw at (0, -/+hip_spacing/2, 0); roll/pitch centre 0.092 m lower; thigh 0.330; shank 0.300 with the ankle
    0.0175 m closer to the mid-line; the sole frame 0.123 m below the ankle and centred on the sole rectangle.
    """
    pub = _PUBLISHED
    return mirrored_leg_geometry(
        side,
        hip_offset=(0.0, -0.5 * pub["hip_spacing"], 0.0),
        hip_yaw_to_roll=pub["hip_yaw_to_roll"],
        thigh=pub["thigh"],
        shank=pub["shank"],
        shank_jog=pub["shank_jog"],
        ankle_to_sole=(0.5 * pub["sole_length"] - pub["ankle_to_heel"], 0.0, -pub["ankle_height"]),
    )


def _nominal_pose(bend: float) -> dict[str, float]:
    per_kind = {
        "hip_yaw": 0.0,
        "hip_roll": 0.0,
        "hip_pitch": -bend,
        "knee": 2.0 * bend,
        "ankle_pitch": -bend,
        "ankle_roll": 0.0,
    }
    return {f"{side}_{kind}": per_kind[kind] for side in SIDES for kind in LEG_JOINT_KINDS}


def _foot(side: str) -> FootSpec:
    return FootSpec(
        body=f"{side}_foot",
        sole_site=f"{side}_sole",
        length=_PUBLISHED["sole_length"],
        width=_PUBLISHED["sole_width"],
        ankle_to_heel=_PUBLISHED["ankle_to_heel"],
        ankle_height=_PUBLISHED["ankle_height"],
        ft_site=f"{side}_ft",
        ft_height=_PUBLISHED["ft_height"],
        force_sensor=f"{side}_foot_force",
        torque_sensor=f"{side}_foot_torque",
        contact_sensor=f"{side}_foot_contact",
    )


TEO_SPEC: RobotSpec = RobotSpec(
    name="teo",
    joints=TEO_LEG_JOINTS,
    actuators=TEO_LEG_JOINTS,
    feet=(_foot("right"), _foot("left")),
    published=_PUBLISHED,
    nominal_pose=_nominal_pose(_NOMINAL_KNEE_BEND),
    sources="docs/sources.md#teo-repositories (DM, OR, GZ, CF, GE)",
)

# Sensors that only exist with a given upper body.
_TRUNK_SENSOR_SUFFIXES = ("_pos", "_vel")
_IMU_SENSORS = (
    ("imu_acc", mujoco.mjtSensor.mjSENS_ACCELEROMETER),
    ("imu_gyro", mujoco.mjtSensor.mjSENS_GYRO),
    ("imu_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
)


def actuator_force_range(joint: str, torque_scale: float = 1.0) -> float:
    """Symmetric actuator force limit (N m) of ``joint``: 1.5 x design max (trunk, arms, neck: 1.5 x EST
    continuous), EST."""
    kind = joint_kind(joint)
    base = TEO_DESIGN_MAX_TORQUE.get(kind, TEO_TRUNK_EST_TORQUE.get(kind, TEO_ARM_NECK_EST_TORQUE.get(kind)))
    if base is None:
        raise ValueError(f"unknown TEO joint {joint!r}")
    return FORCE_RANGE_FACTOR * base * torque_scale


@functools.lru_cache(maxsize=32)
def build_teo_model(
    upper_body: str = "rigid", actuation: str = "position", torque_scale: float = 1.0, torso: str | None = None,
    emulator_control: str | None = None,
) -> mujoco.MjModel:
    """Compile TEO's model from ``assets/teo.xml``.

    Args:
        upper_body: ``"rigid"`` (trunk links, arms and head welded to the pelvis: the whole 55.9 kg robot),
            ``"trunk_joints"`` (trunk yaw then pitch, actuated; arms and head rigid on the torso),
            ``"articulated"`` (also both 6-joint arms and the neck's yaw and pitch, actuated: TEO's 28 joints,
            :func:`upper_body_joints`) or ``"none"`` (pelvis and legs only; the IMU site moves to the pelvis
            origin).
        actuation: ``"position"`` (PD servos, gains ``TEO_SERVO_GAINS``) or ``"torque"`` (motors).  Either way the
            control is normalized to [-1, 1] (:mod:`biped_envs.robots.actuation`): a servo target maps affinely
            onto the joint's soft range, a motor torque is ``ctrl x limit``.
        torque_scale: factor (> 0) on every actuator torque limit.
        torso: None (the ``upper_body`` model as it is) or a torso variant of :mod:`biped_envs.robots.torso` on
            the ``"articulated"`` model (``upper_body`` must be that): ``"full"`` (trunk, arms and neck
            actuated), ``"rigid"`` (the trunk links, arms and head lumped into one body at the zero upper-body
            angles: same mass, CoM and inertia about the waist) or
            ``"emulator"`` (the RPPP torso emulator sized to that upper body).  Each has the waist wrench
            sensor ``torso_force`` / ``torso_torque`` (:func:`biped_envs.robots.torso.teo_torso`).
        emulator_control: with ``torso="emulator"`` only: ``"trajectory"`` (default) or ``"policy"``
            (:func:`biped_envs.robots.torso.emulator_torso`).

    The torque limits are 1.5 x the DM design-max torques of docs/sources.md#teo-actuators for the legs and 1.5 x the
    EST continuous torques for the trunk, arms and neck (EST; :func:`actuator_force_range`),
    times ``torque_scale``.  The model has a keyframe ``home``: the nominal stance with the soles on the floor
    (for servos, ``ctrl`` holds the nominal targets).  Compiled models are cached per argument tuple: treat the
    returned model as read-only (copy it to modify it).

    Raises:
        ValueError: for an unknown ``upper_body``, ``actuation``, ``torso`` or ``emulator_control`` (naming the
            parameter, the value and the allowed values), ``torso`` with an ``upper_body`` other than
            ``"articulated"``, ``emulator_control`` without ``torso="emulator"``, or a non-positive
            ``torque_scale`` (TypeError if it is not a real number).
    """
    check_choice("upper_body", upper_body, UPPER_BODY_OPTIONS)
    check_choice("actuation", actuation, ACTUATION_OPTIONS)
    scale = check_positive("torque_scale", torque_scale)
    if torso is not None:
        torso_variants.check_torso_options(torso, emulator_control)
        if upper_body != "articulated":
            raise ValueError(f"torso={torso!r} applies to upper_body='articulated' (got upper_body={upper_body!r})")
    elif emulator_control is not None:
        raise ValueError(f"emulator_control={emulator_control!r} is only allowed with torso='emulator' "
                         "(got torso=None)")

    spec = mujoco.MjSpec.from_file(str(TEO_ASSET))
    spec_to_radians(spec)
    _apply_upper_body(spec, upper_body)
    # the drive train first: the torso variant sizes the emulator from the upper body's joints, armature included
    for name in [a.target for a in spec.actuators if joint_kind(a.target) in TEO_GEAR_RATIO]:
        joint = spec.joint(name)
        joint.armature = ROTOR_INERTIA_EST * TEO_GEAR_RATIO[joint_kind(name)] ** 2
        joint.damping = [JOINT_DAMPING_EST, 0.0, 0.0]
    if torso is not None:
        torso_variants.teo_torso(spec, torso, emulator_control, actuation, scale)
    joints = [actuator.target for actuator in spec.actuators if joint_kind(actuator.target) in TEO_GEAR_RATIO]
    kinds = [joint_kind(name) for name in joints]
    return compile_with_home(spec, joints, actuation, [actuator_force_range(name, scale) for name in joints],
                             [TEO_SERVO_GAINS[k][0] for k in kinds], [TEO_SERVO_GAINS[k][1] for k in kinds],
                             standing_qpos)


def upper_body_joints(upper_body: str) -> tuple[str, ...]:
    """The actuated upper-body joints of the ``upper_body`` variant (:func:`build_teo_model`), in model order."""
    check_choice("upper_body", upper_body, UPPER_BODY_OPTIONS)
    return {"trunk_joints": TEO_TRUNK_JOINTS,
            "articulated": TEO_TRUNK_JOINTS + TEO_ARM_JOINTS + TEO_NECK_JOINTS}.get(upper_body, ())


def _add_arm_neck_joints(spec: mujoco.MjSpec) -> None:
    """The arm and neck joints of ``"articulated"`` (:data:`_ARM_NECK_JOINTS`), each with a position actuator and
    ``_pos`` / ``_vel`` sensors like the trunk's (actuator gains and ranges: :func:`build_teo_model`)."""
    for name in TEO_ARM_JOINTS + TEO_NECK_JOINTS:
        kind = joint_kind(name)
        body, axis, right, left = _ARM_NECK_JOINTS[kind]
        prefix = name[: -len(kind)]  # "right_", "left_" or "" (the neck)
        lo, hi = left if prefix == "left_" else right
        spec.body(prefix + body).add_joint(
            name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis), range=[math.radians(lo), math.radians(hi)],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        spec.add_sensor(name=name + "_pos", type=mujoco.mjtSensor.mjSENS_JOINTPOS, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                        objname=name)
        spec.add_sensor(name=name + "_vel", type=mujoco.mjtSensor.mjSENS_JOINTVEL, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                        objname=name)


def _apply_upper_body(spec: mujoco.MjSpec, upper_body: str) -> None:
    if upper_body == "trunk_joints":
        return
    if upper_body == "articulated":
        _add_arm_neck_joints(spec)
        return
    if upper_body == "rigid":
        for joint in TEO_TRUNK_JOINTS:
            spec.delete(spec.actuator(joint))
            for suffix in _TRUNK_SENSOR_SUFFIXES:
                spec.delete(spec.sensor(joint + suffix))
            spec.delete(spec.joint(joint))
        return
    # "none": deleting the trunk subtree also deletes its joints, actuators, IMU site and sensors.
    spec.delete(spec.body("trunk_yaw_link"))
    spec.body("pelvis").add_site(name="imu", pos=[0.0, 0.0, 0.0], group=4, size=[0.01, 0.0, 0.0])
    for name, kind in _IMU_SENSORS:
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")


def standing_qpos(model: mujoco.MjModel, pose: Mapping[str, float] | None = None) -> np.ndarray:
    """qpos of the robot standing with its lowest sole corner on the floor (z = 0).

    The pelvis is placed at x = y = 0 with an identity orientation, the joints in ``pose`` (name -> rad; default
    ``TEO_SPEC.nominal_pose``) are set, the others stay at ``model.qpos0``, and the pelvis height is chosen so that
    the lowest corner of the two sole rectangles touches z = 0 (for a flat-footed pose both soles lie on the floor).

    Raises:
        ValueError: if ``pose`` names a joint the model does not have.
    """
    if pose is None:
        pose = TEO_SPEC.nominal_pose
    return floor_standing_qpos(model, pose, TEO_SPEC.feet)
