"""TEO standing balance under optional random pushes at the pelvis (``biped_envs/TEOBalance-v0``).

One implementation over a leading batch axis serves the Gymnasium ``Env`` and the native vector
env. Everything read comes from MuJoCo sensors (``sensordata``).

Observation (float64), J = 12 leg joints (14 with ``upper_body="trunk_joints"``: + trunk yaw, pitch; 28 with
``"articulated"``: + the arms and the neck, :func:`biped_envs.robots.teo.upper_body_joints`)::

    [q (J), qdot (J), pelvis height (1), gravity direction in the IMU frame (3), IMU gyro (3),
     CoM - mid-feet point (3), CoM velocity (3), per-foot normal force / (m g) (2: right, left)]

named in :attr:`TEOBalanceTask.obs_layout` as ``q``, ``qd``, ``pelvis_height``, ``gravity``, ``gyro``,
``com``, ``com_vel``, ``foot_force`` (read blocks through it, e.g. ``obs[:, task.obs_layout["com"]]``).

Action (float32, [-1, 1]^nu): the MuJoCo ``ctrl`` of the normalized actuators
(:mod:`biped_envs.robots.actuation`); for servos, the normalized position targets. The action
holding the nominal pose is :attr:`TEOBalanceTask.nominal_action`.

Sole poses: ``teo.xml`` has ``framepos`` / ``framexaxis`` sensors ``<side>_sole_pos`` and
``<side>_sole_xaxis`` on the sole sites, which :meth:`TEOBalanceTask.sole_frames` reads; for a model
without them the sole centres and headings are computed by forward kinematics of the model's constant
geometry from the ``pelvis_pos`` / ``pelvis_quat`` and ``jointpos`` sensors (same result to 1e-12).

Reward terms (weights and scales from the config): ``zmp_margin`` (``physics.zmp_kernel`` of the net
ZMP's signed margin to the support polygon), ``zmp_outside`` (``physics.outside_penalty``),
``capture_margin`` (kernel of the capture point's margin), ``posture`` (Gaussian kernel of the joint
deviation (RMS over the joints) from the nominal pose), ``upright`` (Gaussian kernel of the pelvis tilt), ``control`` (mean
squared action change), ``alive``; each term in ``info["reward/<term>"]``.

``info["pelvis_tilt"]``: the angle (rad) between the pelvis z axis and the world vertical. ``info["steps_taken"]``:
the steps taken since the reset (touch-downs of a foot after it left the floor; :mod:`biped_envs.stepping`).

Termination (``info["fallen"]``): a fall is any of

* floor contact of a non-foot body (``info["fall_contact"]``): the model's ``*_floor_contact`` contact
  sensors (pelvis, upper body, thighs, shanks; ``data="found"``), when ``fall_on_contact`` is true;
* the pelvis height below ``fall_height_fraction`` of nominal (``info["fall_height"]``);
* the pelvis tilt beyond ``fall_tilt_deg`` (``info["fall_tilt"]``).

Pushes: ``pushes=True`` draws random pelvis pushes (impulse, direction and interval from the config's
``push`` section; ``push_impulse`` overrides the impulse range). ``push_schedule`` instead delivers
deterministic pushes: a ``[t, impulse_x, impulse_y]`` triple or a list of them (s, N s, world frame),
each a constant force ``impulse / duration`` on the push body for the config's ``push.duration`` from the
first control step at or after ``t``. :meth:`TEOBalanceTask.set_push_schedule` changes the schedule of
given rows of a batch (the push-recovery sweep gives every vector-env row its own push).
"""  # noqa: E501 - the env card docs/envs/teo-balance-v0.md copies these lines verbatim: rewrap both together

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import mujoco
import numpy as np
from gymnasium import spaces

from .. import kernels, physics, rewards
from ..config import load_settings, number_table_field
from ..pushes import check_push_impulse, check_push_schedule
from ..robots.spec import RobotSpec
from ..stepping import StepCounter
from ..robots.servo import ServoMap
from ..robots.teo import (ACTUATION_OPTIONS, TEO_SPEC, UPPER_BODY_OPTIONS, build_teo_model, joint_speed_limit,
                          standing_qpos, upper_body_joints)
from ..validation import check_bool, check_choice, check_kwargs, check_positive, check_real
from . import teo_balance_kernel
from .base import Task, obs_layout_of, sensor_slice, with_timestep
from .settings import BaseTaskSettings
from .state import EpisodeState

DEFAULT_CONFIG = "envs/teo_balance.yaml"
REWARD_TERMS = ("zmp_margin", "zmp_outside", "capture_margin", "posture", "upright", "control", "alive")
REWARD_SCALES = ("zmp_margin", "capture_margin", "posture_deg", "upright_deg")


ACTION_MODES = ("nominal", "range")
SPEED_LIMIT_OPTIONS = ("motor", "software", "off")


@dataclass(frozen=True)
class TEOBalanceSettings(BaseTaskSettings):
    frame_skip: int = 10
    fall_height_fraction: float = 0.7
    fall_tilt_deg: float = 45.0
    fall_on_contact: bool = True
    action_mode: str = "nominal"
    action_scale: float = 0.5
    joint_speed_limit: str = "motor"
    reward_weights: Mapping[str, float] = number_table_field(REWARD_TERMS)
    reward_scales: Mapping[str, float] = number_table_field(REWARD_SCALES)

    def __post_init__(self) -> None:
        super().__post_init__()
        check_real("fall_height_fraction", self.fall_height_fraction, low=0.0, high=1.0)
        check_real("fall_tilt_deg", self.fall_tilt_deg, low=0.0, low_open=True, high=180.0)
        check_bool("fall_on_contact", self.fall_on_contact)
        check_choice("action_mode", self.action_mode, ACTION_MODES)
        check_positive("action_scale", self.action_scale)
        check_choice("joint_speed_limit", self.joint_speed_limit, SPEED_LIMIT_OPTIONS)


def _has_sensor(model: mujoco.MjModel, name: str) -> bool:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name) >= 0


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) -> (N, 3, 3) rotation matrices."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - w * z)
    r[:, 0, 2] = 2 * (x * z + w * y)
    r[:, 1, 0] = 2 * (x * y + w * z)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - w * x)
    r[:, 2, 0] = 2 * (x * z - w * y)
    r[:, 2, 1] = 2 * (y * z + w * x)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def _const_mat(q: np.ndarray) -> np.ndarray:
    m = np.empty(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=np.float64))
    return m.reshape(3, 3)


class _SoleChain:
    """Forward kinematics pelvis -> sole site of one leg from sensor readings (pelvis pose, joint angles).

    Each body on the chain contributes its constant offset (``body_pos``, ``body_quat``) and at most
    one hinge (axis ``jnt_axis`` through ``jnt_pos``, angle ``q - qpos0``), exactly as MuJoCo's
    kinematics compose them.
    """

    def __init__(self, model: mujoco.MjModel, site: str, root_body: int, joint_sensor: dict[str, slice]):
        sid = model.site(site).id
        body = int(model.site_bodyid[sid])
        chain = []
        while body != root_body:
            if body == 0:
                raise ValueError(f"site {site!r} is not below the pelvis")
            chain.append(body)
            body = int(model.body_parentid[body])
        self.links = []
        for b in reversed(chain):
            hinge = None
            if model.body_jntnum[b] > 1:
                raise ValueError(f"body {model.body(b).name!r} has several joints")
            if model.body_jntnum[b] == 1:
                j = int(model.body_jntadr[b])
                if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                    raise ValueError(f"joint {model.joint(j).name!r} is not a hinge")
                name = model.joint(j).name
                if f"{name}_pos" not in joint_sensor:
                    raise ValueError(f"no jointpos sensor {name}_pos for the sole kinematics")
                axis = model.jnt_axis[j].copy()
                k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0.0]])
                hinge = (joint_sensor[f"{name}_pos"], k, k @ k, model.jnt_pos[j].copy(),
                         float(model.qpos0[model.jnt_qposadr[j]]))
            self.links.append((model.body_pos[b].copy(), _const_mat(model.body_quat[b]), hinge))
        self.site_pos = model.site_pos[sid].copy()
        self.site_mat = _const_mat(model.site_quat[sid])

    def __call__(self, sensordata: np.ndarray, pos: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sole site position (N, 3) and rotation (N, 3, 3) from the pelvis pose (pos, rot)."""
        for offset, frame, hinge in self.links:
            pos = pos + rot @ offset
            rot = rot @ frame
            if hinge is not None:
                col, k, k2, anchor, q0 = hinge
                angle = sensordata[:, col][:, 0] - q0
                s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
                jrot = np.eye(3) + s * k + (1.0 - c) * k2
                if anchor.any():
                    pos = pos + rot @ anchor - (rot @ jrot) @ anchor
                rot = rot @ jrot
        return pos + rot @ self.site_pos, rot @ self.site_mat


class TEOBalanceTask(Task):
    """TEO standing in its nominal pose under optional random pushes (see the module docstring)."""

    #: the constructor's keyword arguments (subclasses pass them through)
    KWARGS = frozenset({"upper_body", "actuation", "action_mode", "pushes", "push_impulse", "push_schedule",
                        "episode_seconds", "reset_noise_deg", "config"})

    #: the settings class and default config file (subclasses swap them)
    SETTINGS: type = TEOBalanceSettings
    DEFAULT_CONFIG: str = DEFAULT_CONFIG

    def __init__(self, **kwargs: Any):
        check_kwargs("biped_envs/TEOBalance-v0", kwargs, self.KWARGS)
        self.upper_body = check_choice("upper_body", kwargs.pop("upper_body", "rigid"), UPPER_BODY_OPTIONS)
        self.actuation = check_choice("actuation", kwargs.pop("actuation", "position"), ACTUATION_OPTIONS)
        self.pushes_enabled = check_bool("pushes", kwargs.pop("pushes", False))
        schedule = kwargs.pop("push_schedule", None)
        self.push_schedule = None if schedule is None else check_push_schedule(schedule)
        overrides: dict[str, Any] = {}
        if "push_impulse" in kwargs:
            overrides["push.impulse"] = check_push_impulse(kwargs.pop("push_impulse"))
        if "action_mode" in kwargs:
            overrides["action_mode"] = check_choice("action_mode", kwargs.pop("action_mode"), ACTION_MODES)
        for key in ("episode_seconds", "reset_noise_deg"):
            if key in kwargs:
                overrides[key] = check_real(key, kwargs.pop(key), low=0.0, low_open=key == "episode_seconds")
        config = kwargs.pop("config", self.DEFAULT_CONFIG)
        self.config = config
        self.settings = load_settings(self.SETTINGS, config, overrides)
        s = self.settings

        model = with_timestep(build_teo_model(self.upper_body, self.actuation), s.timestep)
        self.model = model
        joints = TEO_SPEC.joints + upper_body_joints(self.upper_body)
        self.spec: RobotSpec = TEO_SPEC
        self.joints = joints
        self.frame_skip = s.frame_skip
        self.dt = s.timestep * s.frame_skip
        self.max_steps = int(round(s.episode_seconds / self.dt))
        nj = len(joints)
        self.njoints = nj
        self.obs_layout = obs_layout_of([("q", nj), ("qd", nj), ("pelvis_height", 1), ("gravity", 3), ("gyro", 3),
                                         ("com", 3), ("com_vel", 3), ("foot_force", len(TEO_SPEC.feet))])
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2 * nj + 15,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(model.nu,), dtype=np.float32)

        sensors = {model.sensor(i).name: sensor_slice(model, model.sensor(i).name) for i in range(model.nsensor)}
        self._q = np.concatenate([np.arange(sensors[f"{j}_pos"].start, sensors[f"{j}_pos"].stop) for j in joints])
        self._qd = np.concatenate([np.arange(sensors[f"{j}_vel"].start, sensors[f"{j}_vel"].stop) for j in joints])
        self._pelvis_pos = sensors["pelvis_pos"]
        self._pelvis_quat = sensors["pelvis_quat"]
        self._imu_quat = sensors["imu_quat"]
        self._gyro = sensors["imu_gyro"]
        self._com = sensors["com"]
        self._com_vel = sensors["com_vel"]
        cols = lambda name: np.arange(sensors[name].start, sensors[name].stop)  # noqa: E731
        feet = TEO_SPEC.feet
        #: (F, k) sensordata columns, so one fancy index reads every foot at once
        self._contact_idx = np.stack([cols(f.contact_sensor) for f in feet])
        self._ft_force_idx = np.stack([cols(f.force_sensor) for f in feet])
        self._ft_torque_idx = np.stack([cols(f.torque_sensor) for f in feet])
        self._ft_pos_idx = np.stack([cols(f"{f.ft_site}_pos") for f in feet])
        self._ft_quat_idx = np.stack([cols(f"{f.ft_site}_quat") for f in feet])
        # fall detection: floor contact of non-foot bodies (the upper-body sensor is absent for upper_body="none")
        self.fall_contact_sensors = tuple(name for name in sensors if name.endswith("_floor_contact"))
        self._fall_contact_cols = np.array([sensors[name].start for name in self.fall_contact_sensors], dtype=np.int64)
        # sole frames: sensors if the model has them, else kinematics from the pelvis pose + joint angles
        self._sole_sensors = None
        if all(_has_sensor(model, f"{f.sole_site}_pos") and _has_sensor(model, f"{f.sole_site}_xaxis")
               for f in TEO_SPEC.feet):
            self._sole_sensors = [(sensors[f"{f.sole_site}_pos"], sensors[f"{f.sole_site}_xaxis"])
                                  for f in TEO_SPEC.feet]
            #: (F, 3) sensordata columns of the sole positions and x axes (one fancy index per step)
            self._sole_pos_idx = np.stack([cols(f"{f.sole_site}_pos") for f in TEO_SPEC.feet])
            self._sole_x_idx = np.stack([cols(f"{f.sole_site}_xaxis") for f in TEO_SPEC.feet])
        pelvis = model.body("pelvis").id
        psite = model.site("pelvis").id
        if model.site_bodyid[psite] != pelvis or np.any(model.site_pos[psite] != 0.0) or \
                np.any(model.site_quat[psite] != (1.0, 0.0, 0.0, 0.0)):
            raise ValueError("the pelvis site must sit at the pelvis body frame")
        self._chains = [_SoleChain(model, f.sole_site, pelvis, sensors) for f in TEO_SPEC.feet]

        self.init_weight_rewards_pushes(s)

        qpos = standing_qpos(model)
        self.standing_qpos = qpos
        self._joint_qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
        self.nominal_q = qpos[self._joint_qadr].copy()
        self.nominal_height = float(qpos[model.jnt_qposadr[model.joint("root").id] + 2])
        self.action_mode = s.action_mode
        self.action_scale = s.action_scale
        self.servo = ServoMap.of(model)
        #: servo targets of the nominal pose, per actuator (rad)
        self.nominal_targets = qpos[model.jnt_qposadr[model.actuator_trnid[:, 0]]].copy()
        self._nominal_ctrl = self.servo.ctrl(self.nominal_targets) if self.actuation == "position" \
            else np.zeros(model.nu)
        # rate limit on the servo targets: at most limit * dt per control step, in ctrl units
        self._max_dctrl = None
        if self.actuation == "position" and s.joint_speed_limit != "off":
            limits = np.array([joint_speed_limit(j, s.joint_speed_limit) for j in self.servo.joints])
            self.joint_speed_limits = limits
            self._max_dctrl = limits * self.dt / self.servo.half
        self._cos_fall = math.cos(math.radians(s.fall_tilt_deg))
        self._ctrl_gain = self.action_scale / self.servo.half if self.actuation == "position" else None
        #: fuse observation and evaluation in the compiled step (:mod:`.teo_balance_kernel`); needs the
        #: sole-frame sensors and two feet
        self.use_kernel = kernels.AVAILABLE and self._sole_sensors is not None and len(feet) == 2
        if self._sole_sensors is not None and len(feet) == 2:
            self._init_kernel_inputs(sensors)

    def _init_kernel_inputs(self, sensors: dict[str, slice]) -> None:
        """The named inputs of :func:`teo_balance_kernel.teo_step`: sensordata columns and constants."""
        s, sc = self.settings, self.scales
        foot = TEO_SPEC.feet[0]
        self._kernel_cols = teo_balance_kernel.columns(
            contact=self._contact_idx, ft_force=self._ft_force_idx, ft_torque=self._ft_torque_idx,
            ft_pos=self._ft_pos_idx, ft_quat=self._ft_quat_idx, sole_pos=self._sole_pos_idx, sole_x=self._sole_x_idx,
            pelvis_pos=sensors["pelvis_pos"].start, pelvis_quat=sensors["pelvis_quat"].start,
            imu_quat=sensors["imu_quat"].start, gyro=sensors["imu_gyro"].start, com=sensors["com"].start,
            com_vel=sensors["com_vel"].start)
        self._kernel_consts = teo_balance_kernel.constants(
            min_fz=self.min_fz, half_length=0.5 * float(foot.length), half_width=0.5 * float(foot.width),
            gravity=self.gravity, weight=self.weight, zmp_margin_scale=sc["zmp_margin"],
            capture_margin_scale=sc["capture_margin"], posture_scale=math.radians(sc["posture_deg"]),
            upright_scale=math.radians(sc["upright_deg"]), fall_height=s.fall_height_fraction * self.nominal_height,
            cos_fall=self._cos_fall, hull_tol=physics._HULL_TOL, tiny=physics._TINY,
            no_support=physics.NO_SUPPORT_MARGIN, fall_on_contact=s.fall_on_contact,
            **{f"w_{term}": self.weights[term] for term in teo_balance_kernel.TERMS})

    # ------------------------------------------------------------------ actions
    @property
    def nominal_action(self) -> np.ndarray:
        """The action holding the nominal pose: zeros with ``action_mode="nominal"`` (and for motors)."""
        if self.actuation == "position" and self.action_mode == "range":
            return self._nominal_ctrl.copy()
        return np.zeros(self.model.nu)

    @property
    def nominal_ctrl(self) -> np.ndarray:
        return self._nominal_ctrl.copy()

    def action_for_targets(self, targets: np.ndarray) -> np.ndarray:
        """The action (..., nu) whose servo targets are ``targets`` (rad, actuator order), before clipping:
        (q - q_nominal) / action_scale, or (q - mid) / half with ``action_mode="range"``."""
        if self.actuation != "position":
            raise ValueError("action_for_targets needs actuation='position' (servo targets)")
        if self.action_mode == "nominal":
            return (targets - self.nominal_targets) / self.action_scale
        return self.servo.ctrl(targets)

    def controls(self, action: np.ndarray, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo ctrl (N, nu) of a clipped action batch and the per-row rate-limit flag.

        Servos (``actuation="position"``): with ``action_mode="nominal"`` the target is the nominal pose plus
        ``action_scale`` * action (rad), clipped to the joint range; with ``"range"`` the action is the
        normalized target itself (mid-range + half-range * action). Then the target moves at most
        ``limit * dt`` from the previous step's (``state.prev_ctrl``), limit the joint's speed limit
        (``joint_speed_limit`` in the config: ``"motor"``, ``"software"``, or ``"off"``; see
        :func:`biped_envs.robots.teo.joint_speed_limit`); the flag is set where that cut any joint.
        Motors: the action is the normalized torque. With :attr:`use_kernel` the rate-limited servo case runs
        as :func:`teo_balance_kernel.servo_controls` (the same values).
        """
        n = action.shape[0]
        if self.actuation != "position":
            return action, np.zeros(n, dtype=bool)
        if self.use_kernel and self._max_dctrl is not None:
            return teo_balance_kernel.servo_controls(action, self._nominal_ctrl, self._ctrl_gain, state.prev_ctrl,
                                                     self._max_dctrl, self.action_mode == "nominal", True)
        if self.action_mode == "nominal":
            ctrl = np.clip(self._nominal_ctrl + self._ctrl_gain * action, -1.0, 1.0)
        else:
            ctrl = action
        if self._max_dctrl is None:
            return ctrl, np.zeros(n, dtype=bool)
        prev = state.prev_ctrl
        limited = np.clip(ctrl, prev - self._max_dctrl, prev + self._max_dctrl)
        return limited, (limited != ctrl).any(axis=1)

    # ----------------------------------------------------------------- batch
    def set_push_schedule(self, state: EpisodeState, rows: Any, schedule: Any) -> None:
        """Give batch ``rows`` (an index or a sequence of them) of ``state`` the deterministic push ``schedule``
        (``BatchCore.set_push_schedule`` passes its own state).

        ``schedule`` is as for the ``push_schedule`` kwarg (module docstring). It takes effect at the rows'
        next reset; the task must have been built with ``push_schedule`` (``push_schedule=[]`` for none yet).
        """
        self.pusher.set_schedule(state.push, rows, schedule)

    def new_state(self, n: int) -> EpisodeState:
        """:meth:`Task.new_state` with a :class:`~biped_envs.stepping.StepCounter` of the feet (``steps_taken``)."""
        state = super().new_state(n)
        state.feet = StepCounter(n, len(self.spec.feet))
        return state

    def reset_info(self, state: EpisodeState, rows: np.ndarray) -> dict[str, np.ndarray]:
        """``steps_taken`` of the reset rows: none yet."""
        return {"steps_taken": state.feet.steps[rows].copy()}

    def reset_row(self, row: int, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """The nominal stance with uniform joint noise; previous action and ctrl hold the nominal pose."""
        rng = state.rng[row]
        state.feet.reset(row)
        qpos = self.standing_qpos.copy()
        noise = math.radians(self.settings.reset_noise_deg)
        qpos[self._joint_qadr] += rng.uniform(-noise, noise, size=self.njoints)
        state.prev_action[row] = self.nominal_action
        state.prev_ctrl[row] = self._nominal_ctrl
        self.pusher.reset_row(state.push, row, rng)
        return qpos, np.zeros(self.model.nv)

    # -------------------------------------------------------------- readouts
    def sole_frames(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sole centres (N, F, 3) and headings (N, F) of the feet."""
        if self._sole_sensors is not None:
            centres = sensordata[:, self._sole_pos_idx]
            xs = sensordata[:, self._sole_x_idx]
        else:
            pos = sensordata[:, self._pelvis_pos]
            rot = _quat_to_mat(sensordata[:, self._pelvis_quat])
            frames = [chain(sensordata, pos, rot) for chain in self._chains]
            centres = np.stack([p for p, _ in frames], axis=1)
            xs = np.stack([r[:, :, 0] for _, r in frames], axis=1)
        return centres, np.arctan2(xs[..., 1], xs[..., 0])

    def contact_wrenches(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per foot (N, F, ...): found, ground force on the foot, torque about pos, pos (world)."""
        c = sensordata[:, self._contact_idx]
        return c[..., 0] > 0, c[..., 1:4], c[..., 4:7], c[..., 7:10]

    def readouts(self, sensordata: np.ndarray, frames: tuple[np.ndarray, np.ndarray] | None = None) -> dict[
            str, np.ndarray]:
        """ZMP, support polygon, margins, CoM and capture point of each row (``frames``: the rows'
        :meth:`sole_frames`, if already computed)."""
        n = sensordata.shape[0]
        found, force, torque, point = self.contact_wrenches(sensordata)
        nf = found.shape[1]
        cops, valid = physics.zmp_from_wrench(point.reshape(-1, 3), force.reshape(-1, 3), torque.reshape(-1, 3),
                                              self.min_fz)  # all feet of all rows as one batch
        cops, valid = cops.reshape(n, nf, 2), valid.reshape(n, nf)
        fz = force[..., 2]
        zmp, zmp_valid = physics.combine_cops(cops, fz, valid, self.min_fz)
        centres, yaw = self.sole_frames(sensordata) if frames is None else frames
        foot = TEO_SPEC.feet[0]
        corners = physics.sole_corners(centres[..., :2], yaw, foot.length, foot.width)
        loaded = found & (fz >= self.min_fz)
        verts, count = physics.support_polygon(corners, loaded)
        com = sensordata[:, self._com]
        com_vel = sensordata[:, self._com_vel]
        cp = physics.capture_point(com, com_vel, g=self.gravity)
        # the ZMP's and the capture point's margins in one call (rows 0..n-1, then n..2n-1)
        both = physics.signed_distance_to_polygon(np.concatenate([zmp, cp]), np.concatenate([verts, verts]),
                                                  np.concatenate([count, count]))
        margin = np.where(zmp_valid, both[:n], physics.NO_SUPPORT_MARGIN)
        cp_margin = both[n:]
        return {"zmp": zmp, "zmp_valid": zmp_valid, "zmp_margin": margin, "com": com.copy(),
                "capture_point": cp, "capture_point_margin": cp_margin, "support_polygon": verts,
                "support_count": count, "normal_force": fz, "sole_centre": centres}

    def zmp_from_ankle_ft(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Net ZMP (N, 2) and valid (N,) from the two ankle JR3 force/torque sensors (docs/sources.md#zmp).

        A sensor reads the wrench its parent (the ankle-roll link) exerts on the sole plate, in the
        sensor frame. The plate below the sensor carries no mass (teo.xml puts the whole published foot
        mass above the JR3), so the ground wrench on the plate is exactly minus that reading, rotated
        to the world; per-foot CoPs come from :func:`physics.cop_from_ft` and are combined by normal force.
        """
        n, nf = sensordata.shape[0], self._ft_force_idx.shape[0]
        rot = _quat_to_mat(sensordata[:, self._ft_quat_idx].reshape(-1, 4))
        force, torque = physics.ft_sensor_wrench_to_world(
            rot, sensordata[:, self._ft_force_idx].reshape(-1, 3), sensordata[:, self._ft_torque_idx].reshape(-1, 3))
        cops, valid = physics.cop_from_ft(sensordata[:, self._ft_pos_idx].reshape(-1, 3), -force, -torque, self.min_fz)
        cops, valid, fz = cops.reshape(n, nf, 2), valid.reshape(n, nf), -force[:, 2].reshape(n, nf)
        return physics.combine_cops(cops, fz, valid, self.min_fz)

    def zmp(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Net ZMP (N, 2), valid (N,), signed margin to the support polygon (N,), total normal force (N,)."""
        r = self.readouts(sensordata)
        return r["zmp"], r["zmp_valid"], r["zmp_margin"], r["normal_force"].sum(axis=1)

    def _tilt_cos(self, sensordata: np.ndarray) -> np.ndarray:
        q = sensordata[:, self._pelvis_quat]
        return 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2)

    def outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """:meth:`Task.outputs` with the sole frames read once for :meth:`evaluate` and :meth:`observe`; with
        :attr:`use_kernel`, one pass of :func:`teo_balance_kernel.teo_step` over the rows (the same
        quantities; the observation, ZMPs, polygon and flags bit for bit, the reward terms behind
        ``exp``/``expm1``/``acos`` and the margins behind the soles' ``atan2`` headings to within an ulp of
        those functions)."""
        ref = self.reference(state, t)
        if self.use_kernel:
            obs, reward, terminated, info = self._kernel_outputs(sensordata, action, state)
        else:
            frames = self.sole_frames(sensordata)
            reward, terminated, info = self.evaluate(sensordata, action, ref, state, frames)
            obs = self.observe(sensordata, ref, frames)
        self.count_steps(obs, state, info)
        return obs, reward, terminated, info

    def count_steps(self, obs: np.ndarray, state: EpisodeState, info: dict[str, np.ndarray]) -> None:
        """Advance the rows' step counters with this step's foot forces (the observation's ``foot_force``
        block: the same on the NumPy and the compiled path) and report ``info["steps_taken"]``."""
        info["steps_taken"] = state.feet.update(obs[:, self.obs_layout["foot_force"]])

    def _kernel_outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(obs, reward, terminated, info) of :meth:`outputs` from :func:`teo_balance_kernel.teo_step`."""
        n = sensordata.shape[0]
        obs = np.empty((n, 2 * self.njoints + 15))
        out = np.empty(n, dtype=teo_balance_kernel.OUTPUTS)
        teo_balance_kernel.teo_step(sensordata, action, state.prev_action, self._q, self._qd, self._fall_contact_cols,
                                    self.nominal_q, self._kernel_cols, self._kernel_consts, obs, out)
        info = {name: out[name] for name in teo_balance_kernel.READOUTS}
        for name in teo_balance_kernel.TERMS:
            info[f"reward/{name}"] = out[f"reward_{name}"]
        return obs, out["reward"], out["fallen"].copy(), info

    def observe(self, sensordata: np.ndarray, ref: Any = None,
                frames: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """The observation (module docstring); ``frames``: the rows' :meth:`sole_frames`, if already computed."""
        q = sensordata[:, self._q]
        qd = sensordata[:, self._qd]
        height = sensordata[:, self._pelvis_pos][:, 2:3]
        w, x, y, z = sensordata[:, self._imu_quat].T
        gravity = -np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)
        gyro = sensordata[:, self._gyro]
        centres = (self.sole_frames(sensordata) if frames is None else frames)[0]
        com = sensordata[:, self._com] - centres.mean(axis=1)
        com_vel = sensordata[:, self._com_vel]
        _, force, _, _ = self.contact_wrenches(sensordata)
        fz = force[..., 2] / self.weight
        return np.concatenate([q, qd, height, gravity, gyro, com, com_vel, fz], axis=1)

    def fall_flags(self, sensordata: np.ndarray) -> dict[str, np.ndarray]:
        """Per-row fall causes: ``fall_contact`` (non-foot floor contact), ``fall_height``, ``fall_tilt``."""
        n = sensordata.shape[0]
        if self.settings.fall_on_contact and self._fall_contact_cols.size:
            contact = (sensordata[:, self._fall_contact_cols] > 0).any(axis=1)
        else:
            contact = np.zeros(n, dtype=bool)
        height = sensordata[:, self._pelvis_pos][:, 2]
        return {"fall_contact": contact,
                "fall_height": height < self.settings.fall_height_fraction * self.nominal_height,
                "fall_tilt": self._tilt_cos(sensordata) < self._cos_fall}

    # ------------------------------------------------------------ evaluation
    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: Any, state: EpisodeState,
                 frames: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Reward, fall and info (module docstring); ``frames``: the rows' :meth:`sole_frames`, if computed."""
        n = sensordata.shape[0]
        r = self.readouts(sensordata, frames)
        q = sensordata[:, self._q]
        cos_tilt = self._tilt_cos(sensordata)
        tilt = np.arccos(np.clip(cos_tilt, -1.0, 1.0))
        sc = self.scales
        terms = {
            "zmp_margin": physics.zmp_kernel(r["zmp_margin"], sc["zmp_margin"]),
            "zmp_outside": physics.outside_penalty(r["zmp_margin"]),
            "capture_margin": physics.zmp_kernel(r["capture_point_margin"], sc["capture_margin"]),
            # Gaussian kernel of the RMS joint deviation (row reductions in a batch-invariant order)
            "posture": rewards.gaussian_kernel(
                np.sqrt(rewards.row_mean(np.square(q - self.nominal_q))), math.radians(sc["posture_deg"])),
            "upright": rewards.gaussian_kernel(tilt, math.radians(sc["upright_deg"])),
            "control": rewards.control_cost(action - state.prev_action),
            "alive": np.ones(n),
        }
        reward, parts = rewards.compose(terms, self.weights)
        flags = self.fall_flags(sensordata)
        fallen = flags["fall_contact"] | flags["fall_height"] | flags["fall_tilt"]
        info = {k: r[k] for k in ("zmp", "zmp_valid", "zmp_margin", "com", "capture_point",
                                  "capture_point_margin", "support_polygon", "support_count", "normal_force")}
        info["zmp_ft"], info["zmp_ft_valid"] = self.zmp_from_ankle_ft(sensordata)
        info["pelvis_tilt"] = tilt
        info["fallen"] = fallen
        info.update(flags)
        info.update(parts)
        return reward, fallen.copy(), info
