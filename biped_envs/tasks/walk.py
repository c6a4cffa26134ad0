"""Walking along a footstep plan (``biped_envs/HOAP3Walk-v0``, ``biped_envs/TEOWalk-v0``).

One task over a robot platform (:class:`WalkRobot`: HOAP-3 or TEO). At construction the footstep plan
(:func:`biped_envs.gait.footsteps.plan_footsteps`, or :func:`plan_from_velocity` for ``velocity``) and the
walking pattern generator's reference (Kajita et al. 2003, ICRA, §4: ZMP reference -> cart-table preview
control of the CoM at constant height ``com_height`` -> swing feet -> support phases; :mod:`biped_envs.gait`)
are computed once; they are deterministic per kwargs and indexed per control step (``k = round(t / dt)``).
The control period is the pattern's sample time ``T``.

Observation (float64; :attr:`WalkTask.obs_layout` maps each block name to its slice). "Heading frame":
origin at the measured pelvis, axes of the world turned by the measured pelvis yaw. J = 12 leg joints::

    q (J), qd (J), pelvis_height (1), gravity (3: direction in the IMU frame), gyro (3),
    com (3: CoM minus the stance foot's sole centre (mid-soles in double support), heading frame),
    com_vel (3, heading frame), foot_force (2: normal force / m g, right, left),
    phase (4: one-hot double support, single left, single right, final stance), time_in_phase (1, s),
    next_footsteps (6: the next two planned footsteps, x, y, yaw each, heading frame),
    zmp (2: measured ZMP, heading frame), zmp_reference (2), com_reference (3),
    feet_reference (8: right x, y, z, left x, y, z, right yaw, left yaw), all heading frame;
    with ``emulator_control="policy"`` also emulator_q (4), emulator_qd (4) (yaw, fore-aft, vertical, lateral).

Action (float32, [-1, 1]^n): the normalized position-servo targets of the actuators the action drives
(:mod:`biped_envs.robots.actuation`; :attr:`WalkTask.action_names`, blocks :attr:`WalkTask.action_layout`
``robot`` and, with ``emulator_control="policy"``, ``emulator``); :attr:`WalkTask.nominal_action` holds the
start pose.  The torso kwargs (``torso``, ``upper_body_motion``, ``emulator_control``, ...;
:mod:`biped_envs.tasks.walk_torso`) decide the upper body and which of its servos the task drives itself
(a gait-synchronized upper-body motion, the emulator's trajectory): those leave the action.

Reward terms (weights and scales in the config; each in ``info["reward/<term>"]``): ``progress`` (the CoM's
advance along the plan in this step, m: CoM velocity projected on the plan direction times dt),
``zmp_margin`` (``physics.zmp_kernel`` of the ZMP's signed margin to the CURRENT support polygon, the convex
hull of the soles in contact), ``zmp_outside`` (``physics.outside_penalty``), ``capture_margin`` (kernel of
the capture point's margin, Pratt et al. 2006), ``control`` (mean squared action change), ``alive``.

Termination (``info["fallen"]``): floor contact of a non-foot body (the model's ``*_floor_contact``
sensors), the pelvis below ``fall_height_fraction`` of its start height, or its tilt beyond
``fall_tilt_deg``. A foot leaving the floor is not a fall.

Info: ``zmp``, ``zmp_valid``, ``zmp_margin``, ``support_polygon``, ``support_count``, ``capture_point``,
``capture_point_margin``, ``com``, ``com_reference``, ``zmp_reference``, ``zmp_cart_table`` (the cart-table
ZMP of the CoM pattern), ``phase``, ``step_index``, ``steps_completed`` (swing steps whose touch-down time
has passed), ``distance_m`` (horizontal distance of the CoM from its start), fall flags, and for HOAP-3
``zmp_fsr`` / ``zmp_fsr_valid`` (the force-weighted mean of the eight FSR points, HOAP-3 instruction manual
§6.6.3).

Per-row state: the core's :class:`~biped_envs.tasks.state.EpisodeState` (the previous action, for the ``control``
term; pushes); the task's ``reference`` is the rows' pattern sample index, and ``evaluate`` only reads the state.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import mujoco
import numpy as np
from gymnasium import spaces

from .. import physics, rewards
from ..config import load_settings, number_table_field, section_field
from ..gait.footsteps import (LEFT, RIGHT, FootstepPlan, max_step_length, plan_footsteps, plan_from_velocity,
                              validate_plan)
from ..gait.pattern_generator import GaitParameters, WalkingPatternGenerator
from ..gait.phases import PHASE_NAMES, SINGLE_LEFT, SINGLE_RIGHT
from ..gait.preview import preview_samples
from ..pushes import PushSettings, check_push_impulse, check_push_schedule
from ..robots import LEG_JOINTS, SIDES
from ..robots.leg_ik import LegGeometry, leg_ik_batch
from ..robots.servo import holding_ctrl
from ..robots.spec import RobotSpec
from ..robots.torso import EMULATOR_JOINTS, TORSO_VARIANTS, TRAJECTORY_ACTUATOR_GROUP
from ..validation import check_bool, check_choice, check_int, check_kwargs, check_positive, check_real
from .base import Task, obs_layout_of, sensor_slice
from .state import EpisodeState
from .walk_torso import TORSO_KWARGS, TorsoDrive, torso_drive, torso_options

REWARD_TERMS = ("progress", "zmp_margin", "zmp_outside", "capture_margin", "control", "alive")
REWARD_SCALES = ("zmp_margin", "capture_margin")
TORSO_OPTIONS = TORSO_VARIANTS
#: ``servo_interpolation``: the position-servo targets over a control step (:class:`WalkSettings`)
SERVO_INTERPOLATIONS = ("hold", "linear")
#: the env kwargs that override a setting of :class:`WalkSettings`: kwarg -> its (dotted) settings key
SETTING_KWARGS: Mapping[str, str] = {name: name for name in (
    "steps", "step_length", "step_width", "step_height", "lateral", "turn_deg", "com_height", "preview_time",
    "velocity", "episode_seconds", "reset_noise_deg", "servo_interpolation", "torque_scale")} | {
    "push_impulse": "push.impulse"}
KWARGS = frozenset(SETTING_KWARGS) | {"pushes", "push_schedule", "config"} | TORSO_KWARGS


# ------------------------------------------------------------------------------------------ platform
@dataclass(frozen=True)
class WalkRobot:
    """What the walking task needs of a robot.

    ``build(torso, torque_scale, emulator_control)`` compiles the position-servo model; ``legs(side)`` is the
    analytic leg geometry; ``standing_qpos(model)`` the nominal standing pose (soles flat on z = 0);
    ``upper_body_swing``: swing kind -> ((joint, sign), ...) of the ``upper_body_motion="gait"`` motion
    (:mod:`biped_envs.tasks.walk_torso`) and ``swing_defaults`` its default amplitudes (deg).
    """

    env_id: str
    spec: RobotSpec
    build: Callable[[str, float, str | None], mujoco.MjModel]
    legs: Callable[[str], LegGeometry]
    standing_qpos: Callable[[mujoco.MjModel], np.ndarray]
    config: str
    fsr: bool = False
    upper_body_swing: Mapping[str, tuple[tuple[str, float], ...]] = dataclasses.field(default_factory=dict)
    swing_defaults: Mapping[str, float] = dataclasses.field(default_factory=dict)


def _hoap3_build(torso: str, torque_scale: float, emulator_control: str | None = None) -> mujoco.MjModel:
    from ..robots.hoap3 import build_hoap3_model
    return build_hoap3_model(torso, "position", torque_scale, emulator_control)


def _teo_build(torso: str, torque_scale: float, emulator_control: str | None = None) -> mujoco.MjModel:
    from ..robots.teo import build_teo_model
    # TEO's "full" torso: the trunk, arm and neck joints held by their servos (TEO's 28 joints)
    return build_teo_model("articulated", "position", torque_scale, torso=torso, emulator_control=emulator_control)


def _hoap3_legs(side: str) -> LegGeometry:
    from ..robots.hoap3 import hoap3_leg_geometry
    return hoap3_leg_geometry(side)


def _teo_legs(side: str) -> LegGeometry:
    from ..robots.teo import teo_leg_geometry
    return teo_leg_geometry(side)


def _hoap3_standing(model: mujoco.MjModel) -> np.ndarray:
    from ..robots.hoap3 import standing_qpos
    return standing_qpos(model)


def _teo_standing(model: mujoco.MjModel) -> np.ndarray:
    from ..robots.teo import standing_qpos
    return standing_qpos(model)


def hoap3_robot() -> WalkRobot:
    from ..robots.hoap3 import HOAP3_SPEC
    # shoulder pitch + swings the arm backward (as hip pitch the leg): the right arm comes forward with the left leg
    swing = {"arm_swing": (("right_shoulder_pitch", -1.0), ("left_shoulder_pitch", 1.0)),
             "trunk_pitch": (("waist_pitch", 1.0),)}
    return WalkRobot("biped_envs/HOAP3Walk-v0", HOAP3_SPEC, _hoap3_build, _hoap3_legs, _hoap3_standing,
                     "envs/hoap3_walk.yaml", fsr=True, upper_body_swing=swing,
                     swing_defaults={"arm_swing": 20.0, "trunk_pitch": 3.0})


def teo_robot() -> WalkRobot:
    from ..robots.teo import TEO_SPEC
    # shoulder pitch + swings the arm backward (as hip pitch the leg), as on HOAP-3; the trunk turns with the
    # forward shoulder
    swing = {"arm_swing": (("right_shoulder_pitch", -1.0), ("left_shoulder_pitch", 1.0)),
             "trunk_yaw": (("trunk_yaw", 1.0),), "trunk_pitch": (("trunk_pitch", 1.0),)}
    return WalkRobot("biped_envs/TEOWalk-v0", TEO_SPEC, _teo_build, _teo_legs, _teo_standing,
                     "envs/teo_walk.yaml", upper_body_swing=swing,
                     swing_defaults={"arm_swing": 0.0, "trunk_yaw": 8.0, "trunk_pitch": 2.0})


# ------------------------------------------------------------------------------------------ settings
@dataclass(frozen=True)
class WalkSettings:
    """The walking task's config (``configs/envs/hoap3_walk.yaml``, ``teo_walk.yaml``).

    ``servo_interpolation`` (also an env kwarg): how the position servos' targets pass from one control step's
    command to the next over the ``frame_skip`` physics steps.  ``"hold"`` (default): a zero-order hold, the
    new target from the first physics step on (a staircase at the control period).  ``"linear"``: the target
    ramps from the previous command to the new one, reaching it at the last physics step
    (:func:`biped_envs.sim.ramped_controls`), as a servo controller that interpolates the host's joint
    commands at its own, faster cycle.  The HOAP-3 instruction manual states the joint servo's commands per
    millisecond (pulse/ms: Table 6.3-2, App. S.2 command "H"), i.e. a 1 ms servo cycle under the 10 ms control
    step; that the servo ramps between the host's commands rather than stepping is an assumption (EST), not a
    statement of the manual.  It ramps every position servo, the
    prescribed upper-body ones included; the emulator's trajectory servos are ramped by construction
    (:mod:`biped_envs.tasks.walk_torso`) and keep their ctrl, a rate.

    ``velocity`` (m/s, default None): the plan from a commanded forward speed
    (:func:`~biped_envs.gait.footsteps.plan_from_velocity`) instead of ``step_length``. ``episode_seconds``
    (default None): the episode's length, replacing the plan's duration plus ``episode_extra``.

    Every env kwarg of :data:`SETTING_KWARGS` is an override of these settings, so the checks here are the only
    ones its value gets (the reach of the legs, which needs the model, is the task's).
    """

    timestep: float = 0.002
    frame_skip: int = 5
    reset_noise_deg: float = 0.0
    min_normal_force_fraction: float = 0.05
    steps: int = 12
    step_length: float = 0.08
    step_width: float = 0.088
    step_height: float = 0.015
    lateral: float = 0.0
    turn_deg: float = 0.0
    zmp_point_x: float = 0.0
    zmp_inset: float = 0.0
    com_height: float = 0.27
    preview_time: float = 0.75
    single_support: float = 0.8
    double_support: float = 0.4
    initial_hold: float = 1.0
    final_hold: float = 1.0
    episode_extra: float = 0.0
    min_knee_deg: float = 5.0
    max_knee_deg: float = 180.0
    joint_limit_tolerance_deg: float = 0.0
    servo_kp_scale: float = 1.0
    servo_kv_scale: float = 1.0
    torque_scale: float = 1.0
    fall_height_fraction: float = 0.7
    fall_tilt_deg: float = 30.0
    fall_on_contact: bool = True
    servo_interpolation: str = "hold"
    velocity: float | None = None
    episode_seconds: float | None = None
    reward_weights: Mapping[str, float] = number_table_field(REWARD_TERMS)
    reward_scales: Mapping[str, float] = number_table_field(REWARD_SCALES)
    push: PushSettings = section_field(PushSettings)

    def __post_init__(self) -> None:
        check_positive("timestep", self.timestep)
        check_int("frame_skip", self.frame_skip, low=1)
        check_real("reset_noise_deg", self.reset_noise_deg, low=0.0)
        check_real("min_normal_force_fraction", self.min_normal_force_fraction, low=0.0)
        if check_int("steps", self.steps) < 1:
            raise ValueError(f"steps={self.steps!r} must be >= 1: the footstep plan is empty")
        check_real("step_length", self.step_length)
        check_positive("step_width", self.step_width)
        check_real("step_height", self.step_height, low=0.0)
        check_real("lateral", self.lateral)
        check_real("turn_deg", self.turn_deg, low=-90.0, high=90.0)
        check_real("zmp_point_x", self.zmp_point_x)
        check_real("zmp_inset", self.zmp_inset, low=0.0)
        if 2.0 * self.zmp_inset >= self.step_width:
            raise ValueError(f"zmp_inset={self.zmp_inset!r} must be < step_width / 2 = {0.5 * self.step_width!r}")
        check_positive("com_height", self.com_height)
        check_positive("preview_time", self.preview_time)
        dt = self.timestep * self.frame_skip
        if self.preview_time < dt * (1.0 - 1e-9):
            raise ValueError(f"preview_time={self.preview_time!r} s is shorter than the control period "
                             f"dt={dt!r} s; it must be at least one period")
        for name in ("single_support", "double_support", "servo_kp_scale", "servo_kv_scale", "torque_scale"):
            check_positive(name, getattr(self, name))
        for name in ("initial_hold", "final_hold", "episode_extra", "min_knee_deg", "joint_limit_tolerance_deg"):
            check_real(name, getattr(self, name), low=0.0)
        check_real("max_knee_deg", self.max_knee_deg, low=self.min_knee_deg, low_open=True)
        check_real("fall_height_fraction", self.fall_height_fraction, low=0.0, high=1.0)
        check_real("fall_tilt_deg", self.fall_tilt_deg, low=0.0, low_open=True, high=180.0)
        check_bool("fall_on_contact", self.fall_on_contact)
        check_choice("servo_interpolation", self.servo_interpolation, SERVO_INTERPOLATIONS)
        if self.velocity is not None:
            check_real("velocity", self.velocity)
        if self.episode_seconds is not None:
            check_positive("episode_seconds", self.episode_seconds)
        for k, v in self.reward_scales.items():
            check_positive(f"reward_scales.{k}", v)


# ------------------------------------------------------------------------------------------ pure math
def yaw_matrices(yaw: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations about z by ``yaw`` (...)."""
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.zeros(np.shape(yaw) + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 1, 0], r[..., 1, 1], r[..., 2, 2] = c, -s, s, c, 1.0
    return r


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    return np.arctan2(np.sin(a), np.cos(a))


def to_heading(vec: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """World vectors (N, ..., k) with k = 2 or 3 expressed in the frame turned by ``yaw`` (N,): Rz(-yaw) v."""
    c = np.cos(yaw).reshape((-1,) + (1,) * (vec.ndim - 2))
    s = np.sin(yaw).reshape((-1,) + (1,) * (vec.ndim - 2))
    out = vec.copy()
    out[..., 0] = c * vec[..., 0] + s * vec[..., 1]
    out[..., 1] = -s * vec[..., 0] + c * vec[..., 1]
    return out


def legs_ik(geoms: tuple[LegGeometry, LegGeometry], pelvis_pos: np.ndarray, pelvis_yaw: np.ndarray,
            feet_pos: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
    """Leg joint angles (B, 12) (right leg, then left; :data:`biped_envs.robots.LEG_JOINT_KINDS` order) by the
    analytic leg IK (:mod:`biped_envs.robots.leg_ik`) for an upright pelvis (B, 3) with yaw (B,) and flat soles
    (B, 2, 3) with yaws (B, 2)."""
    rot = yaw_matrices(pelvis_yaw)
    return np.concatenate([leg_ik_batch(g, (pelvis_pos, rot), (feet_pos[:, f], yaw_matrices(feet_yaw[:, f])))
                           for f, g in enumerate(geoms)], axis=1)


def fsr_zmp_batch(forces: np.ndarray, points: np.ndarray, min_force: float) -> tuple[np.ndarray, np.ndarray]:
    """FSR ZMP ``p = sum_i f_i p_i / sum_i f_i`` (HOAP-3 instruction manual §6.6.3) of (N, K) forces at (N, K, 2)
    points; valid where the summed force reaches ``min_force`` (else the plain mean of the points).

    Summed pad by pad in a fixed order, so every row gets the same bits whatever the batch size."""
    f = np.maximum(forces, 0.0)
    total = np.zeros(f.shape[0])
    moment = np.zeros((f.shape[0], 2))
    for i in range(f.shape[1]):
        total = total + f[:, i]
        moment = moment + f[:, i, None] * points[:, i]
    ok = (total >= min_force) & (total > 0.0)
    zmp = np.where(ok[:, None], moment / np.where(ok, total, 1.0)[:, None], points.mean(axis=1))
    return zmp, ok


def walk_settings(default_config: str, kwargs: dict[str, Any], cls: type = WalkSettings) -> WalkSettings:
    """The task's settings: the ``config`` kwarg's file (else ``default_config``) with every kwarg of
    :data:`SETTING_KWARGS` in ``kwargs`` (popped) as an override, validated once by :class:`WalkSettings`
    (a :class:`~biped_envs.config.ConfigError` naming the file, the parameter, its value and what is allowed).
    ``push_impulse`` may be one number (a fixed impulse) or a [low, high] pair; ``velocity`` replaces
    ``step_length``, so the two exclude each other."""
    if "velocity" in kwargs and "step_length" in kwargs:
        raise ValueError("give either velocity (commanded forward speed, m/s) or step_length, not both")
    config = kwargs.pop("config", default_config)
    overrides = {SETTING_KWARGS[name]: kwargs.pop(name) for name in list(kwargs) if name in SETTING_KWARGS}
    if "push.impulse" in overrides:
        overrides["push.impulse"] = check_push_impulse(overrides["push.impulse"])
    return load_settings(cls, config, overrides)


_PATTERNS: dict[tuple, dict[str, np.ndarray]] = {}
_PATTERN_CACHE_SIZE = 32


def walking_pattern(plan: FootstepPlan, params: GaitParameters) -> dict[str, np.ndarray]:
    """The pattern generator's whole trajectory of ``plan`` (:meth:`WalkingPatternGenerator.trajectory`), memoized
    on the plan's arrays and the parameters (a fresh copy each call): envs of one config share the ~2 s computation."""
    key = (params, plan.positions.tobytes(), plan.yaw.tobytes(), plan.side.tobytes(), plan.lift_off.tobytes(),
           plan.touch_down.tobytes(), plan.double_support, plan.single_support, plan.initial_hold, plan.final_hold)
    if key not in _PATTERNS:
        if len(_PATTERNS) >= _PATTERN_CACHE_SIZE:
            _PATTERNS.pop(next(iter(_PATTERNS)))
        _PATTERNS[key] = WalkingPatternGenerator(plan, params, 1).trajectory()
    return {k: v.copy() for k, v in _PATTERNS[key].items()}


# ------------------------------------------------------------------------------------------ the task
class WalkTask(Task):
    """A biped walking along a footstep plan (see the module docstring)."""

    KWARGS = KWARGS
    #: the settings class of the task's config (a subclass may extend it)
    SETTINGS: type = WalkSettings

    def __init__(self, robot: WalkRobot, **kwargs: Any):
        check_kwargs(robot.env_id, kwargs, self.KWARGS)
        self.robot = robot
        self.torso_options = torso_options(robot.env_id, kwargs, robot.upper_body_swing, robot.swing_defaults)
        self.torso = self.torso_options.torso
        self.pushes_enabled = check_bool("pushes", kwargs.pop("pushes", False))
        schedule = kwargs.pop("push_schedule", None)
        self.push_schedule = None if schedule is None else check_push_schedule(schedule)
        extra = self._settings_overrides()
        self.settings = s = walk_settings(robot.config, {**kwargs, **extra}, self.SETTINGS) if not extra else \
            load_settings(self.SETTINGS, kwargs.pop("config", robot.config),
                          {**{SETTING_KWARGS[k]: kwargs.pop(k) for k in list(kwargs) if k in SETTING_KWARGS},
                           **extra})
        self.model = self._build_model(s)
        self.spec = robot.spec
        self.frame_skip = s.frame_skip
        self.dt = s.timestep * s.frame_skip
        self.joints = LEG_JOINTS
        self.njoints = len(self.joints)
        self.geoms = (robot.legs("right"), robot.legs("left"))
        self.foot = robot.spec.feet[0]
        self._init_pattern(s)
        self._init_start_stance()
        self._init_sensors()
        self.init_weight_rewards_pushes(s)
        self._cos_fall = math.cos(math.radians(s.fall_tilt_deg))
        self._build_reference_tables()
        self._init_spaces()
        self._readout_memo: tuple[np.ndarray, dict[str, np.ndarray]] | None = None

    def _settings_overrides(self) -> dict[str, Any]:
        """Dotted settings overrides of a subclass's own kwargs (none here)."""
        return {}

    def _build_model(self, s: WalkSettings) -> mujoco.MjModel:
        """The robot's position-servo model at the config's time step, its servo gains scaled for walking
        (actuation.py: gain kp*half, bias [kp*mid, -kp, -kv]); the emulator's trajectory servos keep their own
        (sized to the emulator, robots/torso.py)."""
        model = copy.deepcopy(self.robot.build(self.torso, s.torque_scale, self.torso_options.emulator_control))
        model.opt.timestep = s.timestep
        scaled = model.actuator_group != TRAJECTORY_ACTUATOR_GROUP
        model.actuator_gainprm[scaled, 0] *= s.servo_kp_scale
        model.actuator_biasprm[scaled, 0] *= s.servo_kp_scale
        model.actuator_biasprm[scaled, 1] *= s.servo_kp_scale
        model.actuator_biasprm[scaled, 2] *= s.servo_kv_scale
        return model

    def _init_pattern(self, s: WalkSettings) -> None:
        """The standing pose, the footstep plan from mid-soles (plus ``zmp_point_x``), the pattern generator's
        reference with the feet at their sole centres, and the episode length."""
        model = self.model
        q_stand = self.robot.standing_qpos(model)
        data = mujoco.MjData(model)
        data.qpos[:] = q_stand
        mujoco.mj_kinematics(model, data)
        self._data = data
        self._q_stand = q_stand
        soles = np.array([data.site(f.sole_site).xpos.copy() for f in self.robot.spec.feet])
        start = 0.5 * (soles[0, :2] + soles[1, :2]) + np.array([s.zmp_point_x, 0.0])
        self._check_com_height(s.com_height)
        self.plan = self._make_plan(s, start)
        self.gait = GaitParameters(T=self.dt, z_c=s.com_height, preview_time=s.preview_time,
                                   step_height=s.step_height, sole_length=self.foot.length,
                                   sole_width=self.foot.width)
        self.n_preview = preview_samples(s.preview_time, self.dt)
        pattern = walking_pattern(self.plan, self.gait)
        # the plan's footsteps are the ZMP rest points; the sole centres lie behind / outward of them
        pattern["feet_pos"][..., :2] = self.sole_centres(pattern["feet_pos"][..., :2], pattern["feet_yaw"],
                                                         np.array([RIGHT, LEFT]))
        self.pattern = pattern
        self.n_ticks = int(pattern["t"].size)
        seconds = s.episode_seconds if s.episode_seconds is not None else self.plan.duration + s.episode_extra
        self.max_steps = int(round(seconds / self.dt))

    def _init_start_stance(self) -> None:
        """The start stance (CoM at the reference's first sample, soles at the first footsteps, pelvis upright),
        the pattern's IK check, and the torso drive: which actuators the action drives, the nominal action
        and ctrl, the ramped servos (``servo_interpolation="linear"``)."""
        model, pattern = self.model, self.pattern
        self._root = int(model.jnt_qposadr[model.joint("root").id])
        self._leg_qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in self.joints])
        self.com_offset = self._stance_offset(pattern["com"][0], pattern["feet_pos"][0], pattern["feet_yaw"][0])
        self._check_pattern_ik()
        pelvis0 = pattern["com"][0] - self.com_offset
        q_legs0 = legs_ik(self.geoms, pelvis0[None], pattern["feet_yaw"][:1].mean(axis=1),
                          pattern["feet_pos"][:1], pattern["feet_yaw"][:1])[0]
        qpos = self._q_stand.copy()
        qpos[self._root:self._root + 3] = pelvis0
        qpos[self._root + 3:self._root + 7] = (1.0, 0.0, 0.0, 0.0)
        qpos[self._leg_qadr] = q_legs0
        self.start_qpos = qpos
        self.start_pelvis_height = float(pelvis0[2])
        full_ctrl = holding_ctrl(model, qpos, "position")
        self.drive: TorsoDrive = torso_drive(model, self.torso_options, full_ctrl, qpos, pattern, self.dt,
                                             self.robot.upper_body_swing)
        self._nominal_action = full_ctrl[self.drive.action_actuators]
        self._nominal_ctrl = full_ctrl if self.drive.ctrl_table is None else self.drive.ctrl_table[0].copy()
        if self.settings.servo_interpolation == "linear":   # the position servos (the trajectory servos: a rate)
            self.ramped_actuators = model.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE
        #: the action's actuator names, in action order
        self.action_names = tuple(model.actuator(int(i)).name for i in self.drive.action_actuators)

    def _init_sensors(self) -> None:
        """The sensordata columns the observation, the read-outs and the fall flags read."""
        model = self.model
        sensors = {model.sensor(i).name: sensor_slice(model, model.sensor(i).name) for i in range(model.nsensor)}
        cols = lambda name: np.arange(sensors[name].start, sensors[name].stop)  # noqa: E731
        self._q = np.concatenate([cols(f"{j}_pos") for j in self.joints])
        self._qd = np.concatenate([cols(f"{j}_vel") for j in self.joints])
        self._pelvis_pos = cols("pelvis_pos")
        self._pelvis_quat = cols("pelvis_quat")
        self._imu_quat = cols("imu_quat")
        self._gyro = cols("imu_gyro")
        self._com = cols("com")
        self._com_vel = cols("com_vel")
        feet = self.robot.spec.feet
        self._contact_idx = np.stack([cols(f.contact_sensor) for f in feet])
        self._sole_pos_idx = np.stack([cols(f"{f.sole_site}_pos") for f in feet])
        self._sole_x_idx = np.stack([cols(f"{f.sole_site}_xaxis") for f in feet])
        self.fall_contact_sensors = tuple(n for n in sensors if n.endswith("_floor_contact"))
        self._fall_cols = np.array([sensors[n].start for n in self.fall_contact_sensors], dtype=np.int64)
        if self.robot.fsr:
            self._init_fsr(sensors)
        policy_emulator = self.torso_options.emulator_control == "policy"
        self._emulator_q = np.concatenate([cols(f"{j}_pos") for j in EMULATOR_JOINTS]) if policy_emulator else None
        self._emulator_qd = np.concatenate([cols(f"{j}_vel") for j in EMULATOR_JOINTS]) if policy_emulator else None

    def _init_fsr(self, sensors: Mapping[str, slice]) -> None:
        """HOAP-3's FSR columns and the FSR points in their sole frames (same body as the sole site, both sites
        unrotated)."""
        from ..robots.hoap3 import HOAP3_FSR_SENSORS
        model = self.model
        self._fsr_cols = np.array([sensors[n].start for side in SIDES for n in HOAP3_FSR_SENSORS[side]])
        pts = []
        for f, side in zip(self.robot.spec.feet, SIDES):
            sole = model.site(f.sole_site)
            for n in HOAP3_FSR_SENSORS[side]:
                site = model.site(n)
                if site.bodyid[0] != sole.bodyid[0]:
                    raise ValueError(f"FSR site {n!r} is not on the sole body of {f.sole_site!r}")
                pts.append(site.pos[:2] - sole.pos[:2])
        self._fsr_local = np.array(pts).reshape(2, 4, 2)

    def _init_spaces(self) -> None:
        """The observation layout (module docstring) and space, the action space and its layout."""
        nj = self.njoints
        sizes = [("q", nj), ("qd", nj), ("pelvis_height", 1), ("gravity", 3), ("gyro", 3), ("com", 3),
                 ("com_vel", 3), ("foot_force", 2), ("phase", len(PHASE_NAMES)), ("time_in_phase", 1),
                 ("next_footsteps", 6), ("zmp", 2), ("zmp_reference", 2), ("com_reference", 3),
                 ("feet_reference", 8)]
        if self._emulator_q is not None:
            sizes += [("emulator_q", len(EMULATOR_JOINTS)), ("emulator_qd", len(EMULATOR_JOINTS))]
        self.obs_layout: dict[str, slice] = obs_layout_of(sizes)
        size = next(reversed(self.obs_layout.values())).stop
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        n_action = self.drive.action_actuators.size
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_action,), dtype=np.float32)
        #: action block -> slice: ``robot`` (the robot's servos, model order) and, with
        #: ``emulator_control="policy"``, ``emulator`` (:data:`biped_envs.robots.torso.EMULATOR_JOINTS` order)
        n_emulator = len(EMULATOR_JOINTS) if self._emulator_q is not None else 0
        self.action_layout: dict[str, slice] = {"robot": slice(0, n_action - n_emulator)}
        if n_emulator:
            self.action_layout["emulator"] = slice(n_action - n_emulator, n_action)

    # ------------------------------------------------------------------ construction helpers
    def sole_centres(self, points: np.ndarray, yaw: np.ndarray, side: np.ndarray) -> np.ndarray:
        """Sole centres (..., 2) of feet whose ZMP rest points are ``points`` (..., 2): the rest point is
        ``zmp_point_x`` ahead of the sole centre along the foot and ``zmp_inset`` towards the mid-line
        (``side`` +1 left, -1 right)."""
        s = self.settings
        dy = -side * s.zmp_inset
        c, n = np.cos(yaw), np.sin(yaw)
        out = points.copy()
        out[..., 0] -= c * s.zmp_point_x - n * dy
        out[..., 1] -= n * s.zmp_point_x + c * dy
        return out

    def _make_plan(self, s: WalkSettings, start: np.ndarray) -> FootstepPlan:
        hold = max(s.initial_hold, s.preview_time)
        # the foot on the side of the motion leads (a right foot stepping left first would cross the left one)
        lead = LEFT if (s.lateral > 0.0 or (s.lateral == 0.0 and s.turn_deg > 0.0)) else RIGHT
        timing = dict(single_support=s.single_support, double_support=s.double_support, initial_hold=hold,
                      final_hold=s.final_hold, start=(float(start[0]), float(start[1]), 0.0), first_side=lead)
        if s.velocity is not None:
            yaw_rate = math.radians(s.turn_deg) / (s.single_support + s.double_support)
            plan = plan_from_velocity(s.velocity, s.steps, s.step_width - 2.0 * s.zmp_inset, 0.0, yaw_rate, **timing)
        else:
            plan = plan_footsteps(s.steps, s.step_length, s.step_width - 2.0 * s.zmp_inset, s.turn_deg, s.lateral,
                                  **timing)
        try:
            return self.validate_footsteps(plan)
        except ValueError as err:
            length = f"velocity={s.velocity:g} m/s" if s.velocity is not None else f"step_length={s.step_length} m"
            raise ValueError(f"{self.robot.env_id}: bad footstep plan (steps={s.steps}, {length}, step_width="
                             f"{s.step_width} m, lateral={s.lateral} m, turn_deg={s.turn_deg}): {err}") from err

    def validate_footsteps(self, plan: FootstepPlan, lateral: float | None = None) -> FootstepPlan:
        """``plan`` unchanged, or ``ValueError``: its sole rectangles must not overlap and each footstep must lie
        within the legs' reach of the one before (:func:`~biped_envs.gait.footsteps.validate_plan` on the sole
        centres). Reach: the sagittal bound of the straight legs (max_step_length) across the stance width plus
        the plan's sideways advance per step ``lateral`` (default the ``lateral`` setting); the exact check is the
        leg IK along the whole pattern (:meth:`check_pattern_joints`)."""
        s = self.settings
        g = self.geoms[0]
        hip_height = self._hip_height(s.com_height)
        side = s.lateral if lateral is None else lateral
        reach = math.hypot(max_step_length(g.thigh + g.shank, hip_height), s.step_width + abs(side))
        soles = dataclasses.replace(plan, positions=self.sole_centres(plan.positions, plan.yaw, plan.side))
        validate_plan(soles, self.foot.length, self.foot.width, reach)
        return plan

    def _hip_height(self, com_height: float) -> float:
        """Hip centre above the ankle centres for a CoM at ``com_height`` (from the standing pose's offsets)."""
        d = self._data if hasattr(self, "_data") else None
        model = self.model
        if d is None:
            d = mujoco.MjData(model)
        d.qpos[:] = self.robot.standing_qpos(model)
        mujoco.mj_kinematics(model, d)
        mujoco.mj_comPos(model, d)
        root = int(model.jnt_qposadr[model.joint("root").id])
        pelvis_z = float(d.qpos[root + 2])
        com_z = float(d.subtree_com[0][2])
        g = self.geoms[0]
        hip_z = pelvis_z + g.hip_centre[2] - (com_z - com_height)
        return max(hip_z - self.foot.ankle_height, 1e-3)

    def _check_com_height(self, z: float) -> None:
        g = self.geoms[0]
        straight = self._hip_height(z)
        if straight >= g.thigh + g.shank:
            raise ValueError(f"com_height={z!r} m is above the robot's reach: the hips would be {straight:.4f} m "
                             f"above the ankles, the legs are {g.thigh + g.shank:.4f} m long")

    def whole_body_com(self, pelvis: np.ndarray, pelvis_yaw: float, q_legs: np.ndarray) -> np.ndarray:
        """Model CoM (3,) with the pelvis upright at ``pelvis`` (yaw ``pelvis_yaw``), legs at ``q_legs``
        (12,), the rest of the body in the standing pose."""
        d = self._data
        d.qpos[:] = self._q_stand
        d.qpos[self._root:self._root + 3] = pelvis
        d.qpos[self._root + 3:self._root + 7] = (math.cos(0.5 * pelvis_yaw), 0.0, 0.0, math.sin(0.5 * pelvis_yaw))
        d.qpos[self._leg_qadr] = q_legs
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d.subtree_com[0].copy()

    def _stance_offset(self, com: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """CoM minus pelvis (3,) of the stance with the model CoM at ``com`` over the soles ``feet``
        (fixed-point iteration on the pelvis position; the pelvis carries most of the mass)."""
        yaw = float(feet_yaw.mean())
        stand = self._q_stand[self._root:self._root + 3]
        pelvis = com + stand - self.whole_body_com(stand, 0.0, self._q_stand[self._leg_qadr])
        for _ in range(100):
            try:
                q = legs_ik(self.geoms, pelvis[None], np.array([yaw]), feet[None], feet_yaw[None])[0]
            except ValueError as err:
                raise ValueError(f"com_height={self.settings.com_height!r} m is out of the legs' reach: {err}") \
                    from err
            err = com - self.whole_body_com(pelvis, yaw, q)
            pelvis = pelvis + err
            if np.max(np.abs(err)) < 1e-10:
                break
        return com - pelvis

    def pelvis_reference(self, com: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """Pelvis positions (B, 3) for CoM references (B, 3) with pelvis yaw (B,): the CoM minus the stance's
        CoM-pelvis offset (turned with the yaw)."""
        c, sn = np.cos(yaw), np.sin(yaw)
        ox, oy, oz = self.com_offset
        return np.stack([com[:, 0] - (c * ox - sn * oy), com[:, 1] - (sn * ox + c * oy), com[:, 2] - oz], axis=1)

    def _check_pattern_ik(self) -> None:
        self.pattern_joints, excess = self.check_pattern_joints(self.pattern)
        self.pattern_joint_excess_deg = excess

    def check_pattern_joints(self, p: Mapping[str, np.ndarray]) -> tuple[np.ndarray, float]:
        """The leg IK angles (n, 12) of pattern ``p`` (sole centres) and how far (deg, >= 0) the farthest passes its
        range, or ``ValueError``: every foot within reach, both knees bent at least ``min_knee_deg``, every joint
        within its range up to ``joint_limit_tolerance_deg``."""
        yaw = p["feet_yaw"].mean(axis=1)
        try:
            q = legs_ik(self.geoms, self.pelvis_reference(p["com"], yaw), yaw, p["feet_pos"], p["feet_yaw"])
        except ValueError as err:
            raise ValueError(f"{self.robot.env_id}: the walk is beyond the legs' reach (step_length="
                             f"{self.settings.step_length}, lateral={self.settings.lateral}, com_height="
                             f"{self.settings.com_height}): {err}") from err
        knee = np.degrees(q[:, [3, 9]].min())
        if knee < self.settings.min_knee_deg:
            raise ValueError(f"{self.robot.env_id}: the walk straightens a knee to {knee:.1f} deg, below "
                             f"min_knee_deg={self.settings.min_knee_deg} (com_height={self.settings.com_height} m "
                             f"too high or steps too long for the leg IK)")
        bent = np.degrees(q[:, [3, 9]].max())
        if bent > self.settings.max_knee_deg:
            raise ValueError(f"{self.robot.env_id}: the walk bends a knee to {bent:.1f} deg, above "
                             f"max_knee_deg={self.settings.max_knee_deg} (com_height={self.settings.com_height} m "
                             "too low: a crouch the knee servos cannot carry)")
        lo = np.array([self.model.jnt_range[self.model.joint(j).id, 0] for j in self.joints])
        hi = np.array([self.model.jnt_range[self.model.joint(j).id, 1] for j in self.joints])
        excess = np.maximum(lo - q, q - hi)
        if excess.max() > math.radians(self.settings.joint_limit_tolerance_deg):
            tick, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
            raise ValueError(f"{self.robot.env_id}: the walk needs {self.joints[j]} at "
                             f"{math.degrees(q[tick, j]):.1f} deg at t={tick * self.dt:.2f} s, outside its range "
                             f"[{math.degrees(lo[j]):.1f}, {math.degrees(hi[j]):.1f}] deg by more than "
                             "joint_limit_tolerance_deg="
                             f"{self.settings.joint_limit_tolerance_deg} (com_height="
                             f"{self.settings.com_height} m, step_length={self.settings.step_length} m)")
        return q, max(0.0, math.degrees(float(excess.max())))

    def _build_reference_tables(self) -> None:
        """Per-tick tables of the pattern used by observe/evaluate."""
        p, plan = self.pattern, self.plan
        t = p["t"]
        self.ref_com = p["com"]
        self.ref_zmp = p["zmp_ref"]
        self.ref_zmp_cart = p["zmp"]
        self.ref_feet = p["feet_pos"]
        self.ref_feet_yaw = p["feet_yaw"]
        self.ref_phase = p["phase"].astype(np.int64)
        self.ref_step = p["step"]
        from ..gait.phases import support_phase
        _, _, self.ref_time_in_phase = support_phase(plan, t)
        # the next two footsteps still to land (the last one repeated at the end)
        k_total = plan.positions.shape[0]
        nxt = np.searchsorted(plan.touch_down[2:], t + 1e-9, side="right") + 2
        idx = np.stack([np.minimum(nxt, k_total - 1), np.minimum(nxt + 1, k_total - 1)], axis=1)
        soles = self.sole_centres(plan.positions, plan.yaw, plan.side)
        self.ref_next = np.concatenate([soles[idx], plan.yaw[idx][..., None]], axis=-1)  # (n, 2, 3) sole centres
        self.ref_steps_done = np.searchsorted(plan.touch_down[2:], t + 1e-9, side="right")
        d = plan.positions[-1] - 0.5 * (plan.positions[0] + plan.positions[1])
        norm = float(np.linalg.norm(d))
        self.plan_direction = d / norm if norm > 1e-9 else np.array([math.cos(plan.yaw[-1]), math.sin(plan.yaw[-1])])

    @property
    def nominal_action(self) -> np.ndarray:
        """The normalized ctrl whose servo targets hold the start stance (the pattern's first sample)."""
        return self._nominal_action

    @property
    def nominal_ctrl(self) -> np.ndarray:
        """The MuJoCo ctrl of the first step under the nominal action (task-driven actuators included)."""
        return self._nominal_ctrl

    def controls(self, action: np.ndarray, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """The ctrl: the action itself, or, with task-driven actuators (``upper_body_motion="gait"``, the
        emulator's trajectory servos), their row of the ctrl table at each row's step with the action's
        actuators filled in."""
        table = self.drive.ctrl_table
        if table is None:
            return action, np.zeros(action.shape[0], dtype=bool)
        ctrl = table[np.minimum(state.step, self.n_ticks - 1)]
        ctrl[:, self.drive.action_actuators] = action
        return ctrl, np.zeros(action.shape[0], dtype=bool)

    # ------------------------------------------------------------------ batch
    def reset_row(self, row: int, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """The start stance with uniform leg-joint noise (``reset_noise_deg``); previous action and ctrl hold it."""
        rng = state.rng[row]
        qpos = self.start_qpos.copy()
        noise = math.radians(self.settings.reset_noise_deg)
        if noise > 0:
            qpos[self._leg_qadr] += rng.uniform(-noise, noise, size=self.njoints)
        state.prev_action[row] = self._nominal_action
        state.prev_ctrl[row] = self._nominal_ctrl
        self.pusher.reset_row(state.push, row, rng)
        return qpos, np.zeros(self.model.nv)

    def reference(self, state: EpisodeState, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """The rows' pattern sample index (N,) at times t: the pattern (CoM, ZMP, feet, phase) is precomputed
        at construction and indexed per step."""
        return self.reference_index(t)

    def reference_index(self, t: np.ndarray) -> np.ndarray:
        """Pattern sample of each row's time t (N,) (clamped to the last)."""
        return np.minimum(np.rint(np.asarray(t) / self.dt).astype(np.int64), self.n_ticks - 1)

    # ------------------------------------------------------------------ readouts
    def sole_frames(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sole centres (N, 2, 3) and headings (N, 2) from the sole frame sensors."""
        xs = sensordata[:, self._sole_x_idx]
        return sensordata[:, self._sole_pos_idx], np.arctan2(xs[..., 1], xs[..., 0])

    def pelvis_yaw(self, sensordata: np.ndarray) -> np.ndarray:
        w, x, y, z = sensordata[:, self._pelvis_quat].T
        return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def readouts(self, sensordata: np.ndarray) -> dict[str, np.ndarray]:
        """ZMP (contact wrenches), the current support polygon, margins, CoM and capture point per row.

        ``evaluate`` and ``observe`` of one step read the same sensordata: the last result is kept with a copy
        of its input and returned again for bit-identical input (a pure memo, no episode state)."""
        memo = self._readout_memo
        if memo is not None and memo[0].shape == sensordata.shape and np.array_equal(memo[0], sensordata):
            return memo[1]
        out = self._readouts(sensordata)
        self._readout_memo = (sensordata.copy(), out)
        return out

    def _readouts(self, sensordata: np.ndarray) -> dict[str, np.ndarray]:
        n = sensordata.shape[0]
        c = sensordata[:, self._contact_idx]
        found, force, torque, point = c[..., 0] > 0, c[..., 1:4], c[..., 4:7], c[..., 7:10]
        cops, valid = physics.zmp_from_wrench(point.reshape(-1, 3), force.reshape(-1, 3), torque.reshape(-1, 3),
                                              self.min_fz)
        cops, valid = cops.reshape(n, 2, 2), valid.reshape(n, 2)
        fz = force[..., 2]
        zmp, zmp_valid = physics.combine_cops(cops, fz, valid, self.min_fz)
        centres, yaw = self.sole_frames(sensordata)
        corners = physics.sole_corners(centres[..., :2], yaw, self.foot.length, self.foot.width)
        loaded = found & (fz >= self.min_fz)
        verts, count = physics.support_polygon(corners, loaded)
        com = sensordata[:, self._com]
        cp = physics.capture_point(com, sensordata[:, self._com_vel], g=self.gravity)
        both = physics.signed_distance_to_polygon(np.concatenate([zmp, cp]), np.concatenate([verts, verts]),
                                                  np.concatenate([count, count]))
        out = {"zmp": zmp, "zmp_valid": zmp_valid,
               "zmp_margin": np.where(zmp_valid, both[:n], physics.NO_SUPPORT_MARGIN),
               "com": com.copy(), "capture_point": cp, "capture_point_margin": both[n:],
               "support_polygon": verts, "support_count": count, "normal_force": fz, "sole_centre": centres,
               "sole_yaw": yaw}
        if self.robot.fsr:
            # elementwise rotation (no einsum/BLAS: the same bits for every batch size)
            c, sn = np.cos(yaw)[:, :, None], np.sin(yaw)[:, :, None]                # (N, 2, 1)
            lx, ly = self._fsr_local[None, ..., 0], self._fsr_local[None, ..., 1]   # (1, 2, 4)
            pts = np.stack([centres[:, :, None, 0] + c * lx - sn * ly,
                            centres[:, :, None, 1] + sn * lx + c * ly], axis=-1)     # (N, 2, 4, 2)
            out["zmp_fsr"], out["zmp_fsr_valid"] = fsr_zmp_batch(
                sensordata[:, self._fsr_cols], pts.reshape(n, 8, 2), self.min_fz)
        return out

    def zmp(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        r = self.readouts(sensordata)
        return r["zmp"], r["zmp_valid"], r["zmp_margin"], r["normal_force"].sum(axis=1)

    # ------------------------------------------------------------------ observation
    def observe(self, sensordata: np.ndarray, ref: np.ndarray) -> np.ndarray:
        k = ref
        r = self.readouts(sensordata)
        return walk_observation(self, sensordata, k, r)

    # ------------------------------------------------------------------ pushes, falls
    def fall_flags(self, sensordata: np.ndarray) -> dict[str, np.ndarray]:
        n = sensordata.shape[0]
        if self.settings.fall_on_contact and self._fall_cols.size:
            contact = (sensordata[:, self._fall_cols] > 0).any(axis=1)
        else:
            contact = np.zeros(n, dtype=bool)
        q = sensordata[:, self._pelvis_quat]
        cos_tilt = 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2)
        height = sensordata[:, self._pelvis_pos][:, 2]
        return {"fall_contact": contact,
                "fall_height": height < self.settings.fall_height_fraction * self.start_pelvis_height,
                "fall_tilt": cos_tilt < self._cos_fall}

    def fall_state(self, sensordata: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """``(fall flags, fallen)``: :meth:`fall_flags` and their union."""
        flags = self.fall_flags(sensordata)
        return flags, flags["fall_contact"] | flags["fall_height"] | flags["fall_tilt"]

    def readout_info(self, r: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The read-outs ``r`` every walking step reports in its info (HOAP-3's FSR ZMP included)."""
        info = {key: r[key] for key in ("zmp", "zmp_valid", "zmp_margin", "com", "capture_point",
                                        "capture_point_margin", "support_polygon", "support_count",
                                        "normal_force")}
        if self.robot.fsr:
            info["zmp_fsr"], info["zmp_fsr_valid"] = r["zmp_fsr"], r["zmp_fsr_valid"]
        return info

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: np.ndarray, state: EpisodeState) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        k = ref
        r = self.readouts(sensordata)
        reward, parts = walk_reward(self, sensordata, action, state.prev_action, r)
        flags, fallen = self.fall_state(sensordata)
        info = self.readout_info(r)
        info["com_reference"] = self.ref_com[k]
        info["zmp_reference"] = self.ref_zmp[k]
        info["zmp_cart_table"] = self.ref_zmp_cart[k]
        info["phase"] = self.ref_phase[k]
        info["step_index"] = self.ref_step[k]
        info["steps_completed"] = self.ref_steps_done[k]
        info["distance_m"] = np.linalg.norm(r["com"][:, :2] - self.ref_com[0, :2], axis=1)
        info["fallen"] = fallen
        info.update(flags)
        info.update(parts)
        return reward, fallen.copy(), info


def walk_observation(task: WalkTask, sensordata: np.ndarray, k: np.ndarray, r: dict[str, np.ndarray]) -> np.ndarray:
    """The observation (module docstring) of rows with sensordata (N, ns) at pattern samples k (N,)."""
    return np.concatenate(observation_blocks(task, sensordata, r, task.ref_phase[k], task.ref_time_in_phase[k],
                                             task.ref_next[k], task.ref_zmp[k], task.ref_com[k], task.ref_feet[k],
                                             task.ref_feet_yaw[k]), axis=1)


def observation_blocks(task: WalkTask, sensordata: np.ndarray, r: dict[str, np.ndarray], phase: np.ndarray,
                       time_in_phase: np.ndarray, next_steps: np.ndarray, zmp_ref: np.ndarray, com_ref: np.ndarray,
                       feet: np.ndarray, feet_yaw: np.ndarray) -> list[np.ndarray]:
    """The walking observation's blocks (module docstring) from the read-outs ``r`` and each row's pattern sample
    (world frame: ``phase`` (N,), ``time_in_phase`` (N,), ``next_steps`` (N, 2, 3: sole centre x, y, yaw),
    ``zmp_ref`` (N, 2), ``com_ref`` (N, 3), ``feet`` (N, 2, 3: sole centres), ``feet_yaw`` (N, 2))."""
    n = sensordata.shape[0]
    pelvis = sensordata[:, task._pelvis_pos]
    yaw = task.pelvis_yaw(sensordata)
    w, x, y, z = sensordata[:, task._imu_quat].T
    gravity = -np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)
    centres = r["sole_centre"]
    stance = np.where((phase == SINGLE_LEFT)[:, None], centres[:, 1],
                      np.where((phase == SINGLE_RIGHT)[:, None], centres[:, 0], centres.mean(axis=1)))
    com = to_heading(r["com"] - stance, yaw)
    com_vel = to_heading(sensordata[:, task._com_vel], yaw)
    fz = r["normal_force"] / task.weight
    onehot = np.zeros((n, len(PHASE_NAMES)))
    onehot[np.arange(n), phase] = 1.0
    nxt = next_steps.copy()                                                       # (N, 2, 3)
    nxt[..., :2] = to_heading(nxt[..., :2] - pelvis[:, None, :2], yaw)
    nxt[..., 2] = wrap_angle(nxt[..., 2] - yaw[:, None])
    zmp = to_heading(r["zmp"] - pelvis[:, :2], yaw)
    zmp_ref = to_heading(zmp_ref - pelvis[:, :2], yaw)
    com_ref = to_heading(com_ref - pelvis, yaw)
    feet = to_heading(feet - pelvis[:, None, :], yaw).reshape(n, 6)
    feet_yaw = wrap_angle(feet_yaw - yaw[:, None])
    blocks = [sensordata[:, task._q], sensordata[:, task._qd], pelvis[:, 2:3], gravity,
              sensordata[:, task._gyro], com, com_vel, fz, onehot,
              time_in_phase[:, None], nxt.reshape(n, 6), zmp, zmp_ref, com_ref, feet, feet_yaw]
    if task._emulator_q is not None:
        blocks += [sensordata[:, task._emulator_q], sensordata[:, task._emulator_qd]]
    return blocks


def walk_reward(task: WalkTask, sensordata: np.ndarray, action: np.ndarray, prev_action: np.ndarray,
                r: dict[str, np.ndarray]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(reward (N,), info reward/<term>) of the module docstring's terms."""
    advance = (sensordata[:, task._com_vel][:, :2] @ task.plan_direction) * task.dt
    return rewards.compose({"progress": advance, **stability_terms(task, action, prev_action, r)}, task.weights)


def stability_terms(task: WalkTask, action: np.ndarray, prev_action: np.ndarray,
                    r: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The ZMP-stability, effort and alive terms every walking task rewards (module docstring), in this order:
    ``zmp_margin``, ``zmp_outside``, ``capture_margin``, ``control``, ``alive``."""
    sc = task.scales
    return {
        "zmp_margin": physics.zmp_kernel(r["zmp_margin"], sc["zmp_margin"]),
        "zmp_outside": physics.outside_penalty(r["zmp_margin"]),
        "capture_margin": physics.zmp_kernel(r["capture_point_margin"], sc["capture_margin"]),
        "control": rewards.control_cost(action - prev_action),
        "alive": np.ones(action.shape[0]),
    }
