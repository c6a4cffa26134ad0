"""Tracking and balance tasks of the pendulum platforms (ankle prototype, double pendulum).

One implementation over a leading batch axis serves both the Gymnasium ``Env`` (a batch of
one) and the native vector env. Everything read comes from MuJoCo sensors.

Observation (float64), J = 2 joints: ``[q (J), qdot (J), r (J), r' (J), r'' (J)]`` —
joint angles (rad) and velocities (rad/s) from ``jointpos``/``jointvel`` sensors, then the
reference and its first two derivatives (zero for ``task="balance"``).
Action (float32, [-1, 1]^J): the MuJoCo ``ctrl`` of the normalized actuators
(:mod:`biped_envs.robots.actuation`).
Reward: ``tracking`` (Gaussian kernel of the angle error) + ``zmp_margin`` (bounded kernel of
the signed ZMP margin to the sole) + ``zmp_outside`` (distance outside the sole) + ``capture_margin``
(the same kernel of the capture point's margin to the sole) + ``zmp_shaping`` (potential-based
shaping with the ZMP-margin kernel as potential) + ``control`` (mean squared action) + ``alive``,
weighted by the config (weight 0 disables a term); each term in ``info``.

ZMP stability terms:

* ZMP margin m (m, positive inside the sole): kernel k(m) = 1 - exp(-max(m, 0) / s)
  (:func:`biped_envs.physics.zmp_kernel`), outside penalty max(-m, 0).
* Capture point of the CoM c (``subtreecom`` / ``subtreelinvel`` sensors of the root body):
  xi = c + c_dot / omega, omega = sqrt(g / z_c), z_c = c_z (Pratt et al. 2006; Englsberger et al.
  2011); its margin to the sole in the same kernel (scale ``reward_scales.capture_margin``).
* Shaping (Ng, Harada & Russell 1999, ICML, Theorem 1): F = gamma Phi(s') - Phi(s) with
  Phi = k(ZMP margin), gamma = ``shaping_gamma`` (the agent's discount, so that the optimal policy
  is unchanged), Phi = 0 in terminal states.

Pushes on the sagittal double pendulum act along x only (their lateral component is dropped: the
model has no lateral joint, and on a free foot a lateral push would only tip the foot sideways).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Callable

import mujoco
import numpy as np
from gymnasium import spaces

from .. import kernels, physics, rewards
from ..config import ConfigError, load_settings
from ..pushes import PushGenerator, check_push_schedule
from ..references import NEVER, Schedule, interleave_joints, random_setpoints, thesis_step_setpoints
from ..robots.spec import RobotSpec
from ..validation import check_bool, check_choice, check_kwargs, check_real
from . import pendulum_kernel
from .base import Task, obs_layout_of, sensor_slice, with_timestep
from .settings import TaskSettings
from .state import EpisodeState

TASKS = ("track", "balance")
#: the reward terms in the order :meth:`PendulumTask.evaluate` composes them
REWARD_ORDER = ("tracking", "zmp_margin", "zmp_outside", "capture_margin", "zmp_shaping", "control", "alive")
#: observation blocks (J values each): joint angles, velocities, reference and its two derivatives
OBS_BLOCKS = ("q", "qd", "r", "rd", "rdd")


@dataclass(frozen=True)
class Platform:
    """What differs between the pendulum platforms."""

    name: str
    spec: RobotSpec
    params_cls: type
    build: Callable[[Any], mujoco.MjModel]
    config: str
    to_absolute: np.ndarray          # absolute link angles = q @ to_absolute.T
    references: tuple[str, ...]
    default_reference: str
    sagittal: bool = False           # planar model: pushes act along x only


class PendulumTask(Task):
    """Track references or balance upright on a pendulum platform (see module docstring)."""

    def __init__(self, platform: Platform, **kwargs: Any):
        param_names = {f.name for f in fields(platform.params_cls)}
        own = {"task", "reference", "pushes", "push_schedule", "config", "episode_seconds", "reset_noise_deg"}
        check_kwargs(f"biped_envs/{platform.name}", kwargs, param_names | own)
        self.platform = platform
        self.task = check_choice("task", kwargs.pop("task", "track"), TASKS)
        default_ref = platform.default_reference
        self.reference_kind = check_choice("reference", kwargs.pop("reference", default_ref), platform.references)
        schedule = kwargs.pop("push_schedule", None)
        self.push_schedule = None if schedule is None else check_push_schedule(schedule)
        default_pushes = self.task == "balance" and self.push_schedule is None
        self.pushes_enabled = check_bool("pushes", kwargs.pop("pushes", default_pushes))
        overrides = {}
        for key in ("episode_seconds", "reset_noise_deg"):
            if key in kwargs:
                overrides[key] = check_real(key, kwargs.pop(key), low=0.0, low_open=key == "episode_seconds")
        config = kwargs.pop("config", platform.config)
        if not isinstance(config, str):
            raise TypeError(f"config={config!r} must be a path string")
        self.settings: TaskSettings = load_settings(TaskSettings, config, overrides)
        self.params = platform.params_cls(**kwargs)
        model = with_timestep(platform.build(self.params), self.settings.timestep)
        spec = platform.spec
        self.model = model
        self.spec = spec
        self.frame_skip = self.settings.frame_skip
        self.dt = self.settings.timestep * self.frame_skip
        self.max_steps = int(round(self.settings.episode_seconds / self.dt))
        nj = len(spec.joints)
        self.njoints = nj
        self.obs_layout = obs_layout_of([(name, nj) for name in OBS_BLOCKS])
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(5 * nj,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(model.nu,), dtype=np.float32)
        self._q = [sensor_slice(model, f"{j}_pos") for j in spec.joints]
        self._qd = [sensor_slice(model, f"{j}_vel") for j in spec.joints]
        self._qqd_idx = np.concatenate([np.arange(sl.start, sl.stop) for sl in self._q + self._qd])
        self._joint_qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in spec.joints])
        self.free_foot = getattr(self.params, "base", "fixed") == "foot"
        foot = spec.feet[0]
        self.foot = foot
        self._sole_pos = sensor_slice(model, "sole_pos")
        self._sole_x = sensor_slice(model, "sole_xaxis")
        self._sole_z = sensor_slice(model, "sole_zaxis")
        if self.free_foot:
            self._contact = sensor_slice(model, foot.contact_sensor)
            self._fixed_sole = None
            self._foot_z_adr = int(model.jnt_qposadr[model.joint("foot_free").id]) + 2
            self._foot_rest_z = _settled_height(model, self._foot_z_adr)
            self.standing_qpos = model.qpos0.copy()
            self.standing_qpos[self._foot_z_adr] = self._foot_rest_z
        else:
            self._plate_f = sensor_slice(model, "sole_force")
            self._plate_t = sensor_slice(model, "sole_torque")
            self._fixed_sole = _site_world_position(model, foot.sole_site)
            self.standing_qpos = model.qpos0.copy()
        self._com = sensor_slice(model, "com")
        self._com_vel = sensor_slice(model, "com_vel")
        #: push directions of a push sweep: along x for the sagittal model, else +-x and +-y
        self.sweep_directions = ("+x", "-x") if platform.sagittal else ("+x", "-x", "+y", "-y")
        total_mass = float(model.body_subtreemass[0])
        self.min_fz = self.settings.min_normal_force_fraction * total_mass * self.params.gravity
        self.weights = dict(self.settings.reward_weights)
        push_body = self.settings.push.body
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, push_body) < 0:
            bodies = [model.body(i).name for i in range(1, model.nbody)]
            raise ConfigError(f"{config}: push.body={push_body!r} is not a body of the model; choose one of {bodies}")
        self.push_body = model.body(push_body).id
        self.pusher = PushGenerator(self.settings.push, self.push_body, self.pushes_enabled, self.dt,
                                    self.push_schedule, sagittal=platform.sagittal)
        #: fuse reference, observation and evaluation in the compiled step (:mod:`.pendulum_kernel`), which
        #: computes the terms of ``pendulum_kernel.TERMS``: with the capture-point margin or the potential-based
        #: shaping weighted, the NumPy path runs
        self.use_kernel = kernels.AVAILABLE and all(
            self.weights.get(k, 0.0) == 0.0 for k in set(self.weights) - set(pendulum_kernel.TERMS))
        self._init_kernel_inputs()

    def _init_kernel_inputs(self) -> None:
        """The named inputs of :func:`pendulum_kernel.pendulum_step`: sensordata columns and constants."""
        scales = self.settings.reward_scales
        if self.free_foot:
            c = self._contact.start
            force, torque, point = c + 1, c + 4, c + 7
        else:
            force, torque, point = self._plate_f.start, self._plate_t.start, 0
        self._kernel_cols = pendulum_kernel.columns(
            force=force, torque=torque, point=point, sole_pos=self._sole_pos.start, sole_x=self._sole_x.start,
            sole_z=self._sole_z.start)
        self._kernel_consts = pendulum_kernel.constants(
            free_foot=self.free_foot, fixed_sole=np.zeros(3) if self._fixed_sole is None else self._fixed_sole,
            min_fz=self.min_fz, half_length=0.5 * float(self.foot.length), half_width=0.5 * float(self.foot.width),
            tracking_scale=math.radians(scales["tracking_deg"]), margin_scale=scales["zmp_margin"],
            cos_tip=math.cos(math.radians(self.settings.foot_tip_deg)), no_support=physics.NO_SUPPORT_MARGIN,
            **{f"w_{term}": self.weights[term] for term in pendulum_kernel.TERMS})
        self._kernel_out = pendulum_kernel.outputs_dtype(self.njoints)
        self._no_decay = np.zeros((1, 1))

    # ----------------------------------------------------------------- batch
    def new_reference(self, n: int) -> Schedule:
        """The (empty) reference schedule of ``n`` rows; :meth:`reset_row` fills a row's entries."""
        nj = self.njoints
        k = self._schedule_length()
        transition = "min_jerk" if self.reference_kind in ("thesis_smooth", "min_jerk") else "filtered"
        ref = self.settings.reference
        rate = ref.motor_bandwidth if transition == "filtered" else 1.0 / ref.min_jerk_duration
        return Schedule(np.zeros((n, nj)), np.full((n, k), np.inf), np.zeros((n, k, nj)), transition, rate)

    def _schedule_length(self) -> int:
        ref = self.settings.reference
        if self.task == "balance":
            return 1
        if self.reference_kind == "thesis_steps":
            pts, times = thesis_step_setpoints(math.radians(ref.amplitude_deg), ref.period,
                                               self.settings.episode_seconds, self.njoints, ref.joint_lag)
            return interleave_joints(pts, times)[1].size
        if self.reference_kind == "thesis_smooth":
            return len(ref.smooth_times)
        return ref.random_count

    def _row_setpoints(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        ref = self.settings.reference
        nj = self.njoints
        if self.task == "balance":
            return np.zeros((2, nj)), np.array([np.inf])
        if self.reference_kind == "thesis_steps":
            pts, times = thesis_step_setpoints(math.radians(ref.amplitude_deg), ref.period,
                                               self.settings.episode_seconds, nj, ref.joint_lag)
            return interleave_joints(pts, times)
        if self.reference_kind == "thesis_smooth":
            pts = np.radians(np.stack([ref.smooth_ankle_deg, ref.smooth_hip_deg], axis=1))
            return pts, np.asarray(ref.smooth_times, dtype=float)
        low, high = ref.random_low_deg, ref.random_high_deg
        if self.free_foot and ref.free_foot_low_deg:
            low, high = ref.free_foot_low_deg, ref.free_foot_high_deg
        low, high = np.radians(low), np.radians(high)
        hold = self.settings.episode_seconds / ref.random_count
        pts, times = random_setpoints(rng, low, high, ref.random_count, hold)
        if self.reference_kind == "min_jerk":
            times = times + 0.5 * hold  # hold the first set point, then move smoothly
        return pts, times

    def reset_row(self, row: int, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """Sample row ``row``'s reference schedule, pushes and initial joint state; returns (qpos, qvel)."""
        rng = state.rng[row]
        pts, times = self._row_setpoints(rng)
        sched = state.reference
        sched.r0[row] = pts[0]
        sched.times[row] = times
        sched.deltas[row] = np.diff(pts, axis=0)
        qpos = self.model.qpos0.copy()
        if self.task == "balance":
            tilt_deg = self.settings.balance_tilt_deg
            if self.free_foot and self.settings.free_foot_tilt_deg is not None:
                tilt_deg = self.settings.free_foot_tilt_deg  # statically stable starts only
            tilt = math.radians(tilt_deg)
            q = rng.uniform(-tilt, tilt, size=self.njoints)
            q = np.linalg.solve(self.platform.to_absolute, q)  # tilt the absolute link angles
        else:
            noise = math.radians(self.settings.reset_noise_deg)
            q = pts[0] + rng.uniform(-noise, noise, size=self.njoints)
        qpos[self._joint_qadr] = q
        if self.free_foot:  # start in contact equilibrium, not touching at zero force
            qpos[self._foot_z_adr] = self._foot_rest_z
        qvel = np.zeros(self.model.nv)
        state.prev_action[row] = 0.0
        state.prev_ctrl[row] = 0.0
        self.pusher.reset_row(state.push, row, rng)
        return qpos, qvel

    # -------------------------------------------------------------- readouts
    def joint_state(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        qqd = sensordata[:, self._qqd_idx]
        return qqd[:, :self.njoints], qqd[:, self.njoints:]

    def reference(self, state: EpisodeState, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> tuple[
            np.ndarray, np.ndarray, np.ndarray]:
        """(r, r', r'') of ``rows`` at times t, each (n, J), from their schedules in ``state``."""
        return state.reference.evaluate(t, rows)

    def observe(self, sensordata: np.ndarray, ref: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
        q, qd = self.joint_state(sensordata)
        r, rd, rdd = ref
        return np.concatenate([q, qd, r, rd, rdd], axis=1)

    def zmp(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """ZMP (N, 2), valid (N,), signed margin to the sole (N,) and the normal force (N,)."""
        if self.free_foot:
            c = sensordata[:, self._contact]
            force, torque, point = c[:, 1:4], c[:, 4:7], c[:, 7:10]
            zmp, valid = physics.zmp_from_wrench(point, force, torque, self.min_fz)
            centre = sensordata[:, self._sole_pos]
            xaxis = sensordata[:, self._sole_x]
            heading = np.arctan2(xaxis[:, 1], xaxis[:, 0])
            d = zmp - centre[:, :2]
            c, s = np.cos(heading), np.sin(heading)
            local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
        else:  # force plate at the sole centre of the clamped, world-aligned foot (a constant frame)
            force, torque = sensordata[:, self._plate_f], sensordata[:, self._plate_t]
            point = self._fixed_sole[None]  # (1, 3): broadcasts over the rows
            zmp, valid = physics.zmp_from_wrench(point, force, torque, self.min_fz)
            local = zmp - self._fixed_sole[:2]
        margin = physics.rectangle_margin(local, self.foot.length, self.foot.width)
        margin = np.where(valid, margin, physics.NO_SUPPORT_MARGIN)
        return zmp, valid, margin, force[:, 2].copy()

    def sole_local(self, sensordata: np.ndarray, points: np.ndarray) -> np.ndarray:
        """World points (N, 2) on the floor in the sole frame (N, 2): origin at the sole centre, x along the sole."""
        if not self.free_foot:
            return points - self._fixed_sole[:2]
        centre = sensordata[:, self._sole_pos]
        xaxis = sensordata[:, self._sole_x]
        heading = np.arctan2(xaxis[:, 1], xaxis[:, 0])
        d = points - centre[:, :2]
        c, s = np.cos(heading), np.sin(heading)
        return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)

    def capture_margin(self, sensordata: np.ndarray) -> np.ndarray:
        """Signed margin (N,) of the CoM's capture point xi = c + c_dot / omega to the sole (module docstring)."""
        xi = physics.capture_point(sensordata[:, self._com], sensordata[:, self._com_vel], g=self.params.gravity)
        return physics.rectangle_margin(self.sole_local(sensordata, xi), self.foot.length, self.foot.width)

    def potential(self, sensordata: np.ndarray) -> np.ndarray | None:
        """Phi = ZMP-margin kernel of the shaping term, or None when its weight is 0."""
        if self.weights["zmp_shaping"] == 0.0:
            return None
        return physics.zmp_kernel(self.zmp(sensordata)[2], self.settings.reward_scales["zmp_margin"])

    # ------------------------------------------------------------ evaluation
    def outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """:meth:`Task.outputs`; with :attr:`use_kernel`, one pass of :func:`pendulum_kernel.pendulum_step` over
        the rows (same quantities as :meth:`reference`, :meth:`evaluate`, :meth:`observe`; equal to them bit
        for bit in the observation, the ZMP and the terminations; the reward terms behind ``exp``/``expm1``
        and the free foot's margin (``atan2``) to within an ulp of those functions)."""
        if not self.use_kernel:
            return super().outputs(sensordata, action, state, t)
        sched = state.reference
        if sched.transition == "filtered":
            transition, decay = pendulum_kernel.FILTERED, sched.decay(t)
        else:
            transition, decay = pendulum_kernel.MIN_JERK, self._no_decay
        n, nj = sensordata.shape[0], self.njoints
        obs = np.empty((n, 5 * nj))
        out = np.empty(n, dtype=self._kernel_out)
        pendulum_kernel.pendulum_step(sensordata, action, t, self._qqd_idx, sched.r0, sched.times, sched.deltas,
                                      transition, float(sched.rate), NEVER, decay, self._kernel_cols,
                                      self._kernel_consts, obs, out)
        info = {name: out[name] for name in pendulum_kernel.READOUTS}
        terminated = np.zeros(n, dtype=bool)
        if self.task == "balance":
            fallen = self.fallen(obs[:, :nj])
            terminated |= fallen
            info["fallen"] = fallen
        if self.free_foot:
            tipped = out["foot_tipped"]
            terminated |= tipped
            info["foot_tipped"] = tipped
        for name in REWARD_ORDER:  # the terms the kernel leaves out have weight 0 here (use_kernel)
            info[f"reward/{name}"] = out[f"reward_{name}"] if name in pendulum_kernel.TERMS else np.zeros(n)
        return obs, out["reward"], terminated, info

    def fallen(self, q: np.ndarray) -> np.ndarray:
        """Rows (N,) whose absolute link angles (from the joint angles q (N, J)) pass ``fall_deg``."""
        absolute = q @ self.platform.to_absolute.T
        return np.any(np.abs(absolute) > math.radians(self.settings.fall_deg), axis=1)

    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: tuple[np.ndarray, ...],
                 state: EpisodeState) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Reward (N,), terminated (N,) and the info arrays of a step ending with reference ``ref``."""
        q, qd = self.joint_state(sensordata)
        r = ref[0]
        err = q - r
        zmp, valid, margin, fz = self.zmp(sensordata)
        scales = self.settings.reward_scales
        n = q.shape[0]
        kernel = physics.zmp_kernel(margin, scales["zmp_margin"])
        terminated = np.zeros(n, dtype=bool)
        info = {"zmp": zmp, "zmp_valid": valid, "zmp_margin": margin, "tracking_error": err,
                "foot_tipping": margin < 0.0, "normal_force": fz}
        if self.task == "balance":
            fallen = self.fallen(q)
            terminated |= fallen
            info["fallen"] = fallen
        if self.free_foot:
            tipped = sensordata[:, self._sole_z][:, 2] < math.cos(math.radians(self.settings.foot_tip_deg))
            terminated |= tipped
            info["foot_tipped"] = tipped
        terms = {
            "tracking": rewards.gaussian_kernel(err, math.radians(scales["tracking_deg"])),
            "zmp_margin": kernel,
            "zmp_outside": physics.outside_penalty(margin),
            "capture_margin": np.zeros(n),
            "zmp_shaping": np.zeros(n),
            "control": rewards.control_cost(action),
            "alive": np.ones(n),
        }
        if self.weights["capture_margin"] != 0.0:
            cp_margin = self.capture_margin(sensordata)
            terms["capture_margin"] = physics.zmp_kernel(cp_margin, scales["capture_margin"])
            info["capture_margin"] = cp_margin
        if self.weights["zmp_shaping"] != 0.0:  # F = gamma Phi(s') - Phi(s), Phi(terminal) = 0
            phi = np.where(terminated, 0.0, kernel)
            terms["zmp_shaping"] = self.settings.shaping_gamma * phi - state.potential
            info["potential"] = phi
        reward, parts = rewards.compose(terms, self.weights)
        info.update(parts)
        return reward, terminated, info


def _settled_height(model: mujoco.MjModel, adr: int, steps: int = 300) -> float:
    """Height qpos[adr] of the free foot after settling upright on the floor (its contact penetration)."""
    d = mujoco.MjData(model)
    for _ in range(steps):
        mujoco.mj_step(model, d)
    return float(d.qpos[adr])


def _site_world_position(model: mujoco.MjModel, site: str) -> np.ndarray:
    """World position of a site in the reference configuration (constant for the clamped foot)."""
    d = mujoco.MjData(model)
    mujoco.mj_kinematics(model, d)
    return d.site(site).xpos.copy()
