"""Walking on velocity commands (``biped_envs/HOAP3Joystick-v0``, ``biped_envs/TEOJoystick-v0``).

The walking task (:mod:`biped_envs.tasks.walk`: robot, servos, read-outs, falls, pushes) with the footstep plan
replaced by a velocity command per row (:mod:`biped_envs.commands`: random, fixed or scheduled) and the pattern by
an online pattern generator per row (:class:`biped_envs.gait.online.CommandPatternGenerator`): footsteps from the
command over the preview window, re-planned at every touch-down and whenever the command changes, a zero command
ending in a double-support stop.

Kwargs (besides the walking envs' robot, gait and push kwargs; a fixed plan's ``steps``, ``step_length``, ``lateral``,
``turn_deg``, ``velocity`` and the task-driven upper body are not theirs): ``command_range`` (``[[vx_lo, vx_hi],
[vy_lo, vy_hi], [wz_lo, wz_hi]]`` in m/s, m/s, rad/s; every corner must be walkable, checked at construction),
``command_interval`` (``[low, high]`` s each random command is held), ``command`` (one fixed ``[vx, vy, yaw_rate]``
inside the range), ``command_schedule`` (``[t, vx, vy, yaw_rate]`` rows, the first at t = 0) and
``stand_probability`` (the chance of a zero command at each draw).

Observation: the walking envs' blocks (:data:`biped_envs.tasks.walk` module docstring; the pattern blocks from the
row's online pattern), then ``com_reference_vel`` (2: the pattern's horizontal CoM velocity, heading frame) and
``command`` (3: v_x, v_y in m/s, yaw rate in rad/s). Action: the walking envs' (all servo targets).

Reward terms (weights and scales in ``configs/envs/*_joystick.yaml``; each in ``info["reward/<term>"]``; the tracking
kernels as MuJoCo Playground's joystick rewards): ``tracking_lin_vel`` (``exp(-|v_xy - c_xy|^2 / scale)``, the CoM
velocity in the heading frame against the command), ``tracking_ang_vel`` (``exp(-(w_z - c_wz)^2 / scale)``, the
pelvis yaw rate against the command), ``zmp_margin`` (``physics.zmp_kernel`` of the ZMP's signed margin to the
current support polygon), ``zmp_outside`` (``physics.outside_penalty``), ``capture_margin`` (kernel of the capture
point's margin), ``control`` (mean squared action change), ``alive``.

Info: the walking envs' read-outs and fall flags, ``command`` (N, 3), ``com_velocity`` (N, 2, heading frame),
``yaw_rate`` (N,), ``phase``, ``steps_completed`` (touch-downs since reset), ``distance_m`` and the pattern's
``com_reference`` / ``zmp_reference``. ``stride_seconds`` (two step periods) is what ``biped eval`` averages the
velocity over (``velocity_error_rms_mps``, ``yaw_rate_error_rms_radps``).

Per-row state (``EpisodeState.gait``, :class:`JoystickRows`): the command process and the pattern generator, reset
per row and advanced once per control step by :meth:`JoystickTask.outputs`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from .. import rewards
from ..commands import CommandRows, CommandSettings, check_command, check_command_schedule, range_overrides
from ..config import number_table_field, section_field
from ..gait.footsteps import LEFT, RIGHT, plan_from_velocity
from ..gait.online import CommandGait, CommandPatternGenerator
from .state import EpisodeState
from .walk import KWARGS as WALK_KWARGS
from .walk import (WalkRobot, WalkSettings, WalkTask, observation_blocks, stability_terms, to_heading,
                   walking_pattern)

__all__ = ["JoystickSettings", "JoystickTask", "JoystickRows", "JOYSTICK_KWARGS", "joystick_robot"]

REWARD_TERMS = ("tracking_lin_vel", "tracking_ang_vel", "zmp_margin", "zmp_outside", "capture_margin", "control",
                "alive")
REWARD_SCALES = ("tracking_lin_vel", "tracking_ang_vel", "zmp_margin", "capture_margin")

#: the walking kwargs that describe a fixed plan or a task-driven upper body (not the joystick envs')
PLAN_KWARGS = frozenset({"steps", "step_length", "lateral", "turn_deg", "velocity", "upper_body_motion",
                         "emulator_control", "emulator_trajectory", "arm_swing_deg", "trunk_yaw_deg",
                         "trunk_pitch_deg"})
#: the joystick envs' kwargs
JOYSTICK_KWARGS = (WALK_KWARGS - PLAN_KWARGS) | {"command_range", "command_interval", "command", "command_schedule",
                                                 "stand_probability"}


@dataclass(frozen=True)
class JoystickSettings(WalkSettings):
    """The walking settings with the joystick reward terms and a ``command`` section
    (:class:`biped_envs.commands.CommandSettings`)."""

    reward_weights: Mapping[str, float] = number_table_field(REWARD_TERMS)
    reward_scales: Mapping[str, float] = number_table_field(REWARD_SCALES)
    command: CommandSettings = section_field(CommandSettings)


@dataclass
class JoystickRows:
    """Per-row state of the joystick envs: the command process and the online pattern."""

    commands: CommandRows
    pattern: CommandPatternGenerator


def joystick_robot(robot: WalkRobot, env_id: str) -> WalkRobot:
    """The walking robot platform under a joystick id and config (``configs/envs/<robot>_joystick.yaml``)."""
    return dataclasses.replace(robot, env_id=env_id, config=robot.config.replace("_walk.yaml", "_joystick.yaml"))


class JoystickTask(WalkTask):
    """A biped walking on velocity commands (module docstring)."""

    KWARGS = JOYSTICK_KWARGS
    SETTINGS = JoystickSettings

    def __init__(self, robot: WalkRobot, **kwargs: Any):
        from ..validation import check_kwargs
        check_kwargs(robot.env_id, kwargs, self.KWARGS)
        fixed = kwargs.pop("command", None)
        schedule = kwargs.pop("command_schedule", None)
        if fixed is not None and schedule is not None:
            raise ValueError("give either command (fixed) or command_schedule, not both")
        overrides = {}
        if "command_range" in kwargs:
            overrides.update(range_overrides(kwargs.pop("command_range")))
        if "command_interval" in kwargs:
            overrides["command.interval"] = kwargs.pop("command_interval")
        if "stand_probability" in kwargs:
            overrides["command.stand_probability"] = kwargs.pop("stand_probability")
        self._command_overrides = overrides
        super().__init__(robot, **kwargs)
        c = self.settings.command
        self.command_fixed = None if fixed is None else check_command(fixed, c)
        self.command_schedule = None if schedule is None else check_command_schedule(schedule, c)
        if self.drive.ctrl_table is not None:
            raise ValueError(f"{robot.env_id}: a task-driven upper body (gait-synchronized motion, emulator "
                             "trajectory) needs a fixed plan; the joystick envs drive every servo from the action")
        s = self.settings
        self.command_gait = CommandGait(self.gait, s.single_support, s.double_support,
                                        s.step_width - 2.0 * s.zmp_inset)
        #: the window ``biped eval`` averages the velocity over (two steps, one stride)
        self.stride_seconds = 2.0 * self.command_gait.step_period
        self._check_command_range()
        self._start_feet = self.plan.positions[:2][np.argsort(self.plan.side[:2])]   # right, left
        self._init_joystick_space()

    def _settings_overrides(self) -> dict[str, Any]:
        return self._command_overrides

    # ------------------------------------------------------------------ construction checks
    def _check_command_range(self) -> None:
        """Every corner of ``command_range`` must make a walkable plan: a 4-step plan at that command held
        (:func:`~biped_envs.gait.footsteps.plan_from_velocity`) passes the walking task's footstep checks and the
        leg IK and joint-range checks of its whole pattern."""
        c = self.settings.command
        s = self.settings
        ts = self.command_gait.step_period
        start = 0.5 * (self.plan.positions[0] + self.plan.positions[1])
        for vx in sorted(set(c.vx)):
            for vy in sorted(set(c.vy)):
                for wz in sorted(set(c.yaw_rate)):
                    if vx == vy == wz == 0.0:
                        continue
                    what = f"command [{vx:g}, {vy:g}, {wz:g}] of command_range"
                    lead = LEFT if (vy > 0.0 or (vy == 0.0 and wz > 0.0)) else RIGHT
                    plan = plan_from_velocity(vx, 4, self.command_gait.step_width, vy, wz,
                                              single_support=s.single_support, double_support=s.double_support,
                                              initial_hold=max(s.initial_hold, s.preview_time), final_hold=0.5,
                                              first_side=lead, start=(float(start[0]), float(start[1]), 0.0))
                    self.check_plan(plan, what)
                    if abs(wz) * ts > math.radians(30.0):
                        raise ValueError(f"{self.robot.env_id}: {what} turns {math.degrees(abs(wz) * ts):.1f} deg "
                                         "per step, more than 30 deg")

    def check_plan(self, plan: Any, what: str) -> None:
        ts = self.command_gait.step_period
        """Raise ``ValueError`` naming ``what`` unless ``plan`` passes the footstep checks and its pattern the leg IK
        and the joint ranges (the walking task's construction checks)."""
        try:
            self.validate_footsteps(plan, lateral=float(np.max(np.abs(self.settings.command.vy))) * ts)
            pattern = walking_pattern(plan, self.gait)
            pattern["feet_pos"][..., :2] = self.sole_centres(pattern["feet_pos"][..., :2], pattern["feet_yaw"],
                                                             np.array([RIGHT, LEFT]))
            self.check_pattern_joints(pattern)
        except ValueError as err:
            raise ValueError(f"{self.robot.env_id}: {what} cannot be walked: {err}") from None

    def _init_joystick_space(self) -> None:
        """The walking layout plus ``com_reference_vel`` (2) and ``command`` (3)."""
        from gymnasium import spaces
        size = next(reversed(self.obs_layout.values())).stop
        self.obs_layout["com_reference_vel"] = slice(size, size + 2)
        self.obs_layout["command"] = slice(size + 2, size + 5)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size + 5,), dtype=np.float64)

    # ------------------------------------------------------------------ per-row state
    def new_state(self, n: int) -> EpisodeState:
        state = super().new_state(n)
        state.gait = JoystickRows(CommandRows(self.settings.command, n, self.command_fixed, self.command_schedule),
                                  CommandPatternGenerator(self.command_gait, self._start_feet, 0.0, n))
        return state

    def reset_row(self, row: int, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        qpos, qvel = super().reset_row(row, state)
        rows: JoystickRows = state.gait
        rows.commands.reset_row(row, state.rng[row])
        rows.pattern.reset(np.array([row]), rows.commands.value[row:row + 1])
        return qpos, qvel

    def reference(self, state: EpisodeState, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> dict[str, Any]:
        """The rows' current pattern sample (world frame, sole centres) and command; reads the state only."""
        g: JoystickRows = state.gait
        sample = g.pattern.sample()
        out = {k: v[rows] for k, v in sample.items()}
        side = np.array([RIGHT, LEFT])
        out["feet_pos"][..., :2] = self.sole_centres(out["feet_pos"][..., :2], out["feet_yaw"], side)
        nxt = out["next_steps"]
        idx = np.arange(g.pattern.n_rows)[rows]
        nxt[..., :2] = self.sole_centres(nxt[..., :2], nxt[..., 2], g.pattern.next_side[idx, g.pattern.j[idx]])
        out["command"] = g.commands.value[rows].copy()
        return out

    def outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Advance the rows' commands and patterns to times ``t``, then the walking task's outputs."""
        g: JoystickRows = state.gait
        n = state.num_rows
        g.commands.update(np.arange(n), t, state.rng)
        g.pattern.advance(g.commands.value)
        return super().outputs(sensordata, action, state, t)

    def reference_index(self, t: np.ndarray) -> np.ndarray:        # no fixed pattern to index
        raise NotImplementedError("the joystick envs have no fixed pattern")

    # ------------------------------------------------------------------ observation, reward
    def observe(self, sensordata: np.ndarray, ref: dict[str, Any]) -> np.ndarray:
        r = self.readouts(sensordata)
        blocks = observation_blocks(self, sensordata, r, ref["phase"].astype(np.int64), ref["time_in_phase"],
                                    ref["next_steps"], ref["zmp_ref"], ref["com"], ref["feet_pos"], ref["feet_yaw"])
        yaw = self.pelvis_yaw(sensordata)
        blocks += [to_heading(ref["com_vel"], yaw)[:, :2], ref["command"]]
        return np.concatenate(blocks, axis=1)

    def heading_velocity(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CoM velocity (N, 2) in the heading frame and the pelvis yaw rate (N,) (the gyro's z turned to the
        world: IMU and pelvis aligned in yaw)."""
        v = to_heading(sensordata[:, self._com_vel], self.pelvis_yaw(sensordata))[:, :2]
        w, x, y, z = sensordata[:, self._imu_quat].T
        gyro = sensordata[:, self._gyro]
        # world z component of the body rate: the third row of the IMU's rotation matrix times the body rate
        wz = (2 * (x * z - w * y) * gyro[:, 0] + 2 * (y * z + w * x) * gyro[:, 1]
              + (1 - 2 * (x * x + y * y)) * gyro[:, 2])
        return v, wz

    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: dict[str, Any], state: EpisodeState) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        r = self.readouts(sensordata)
        sc = self.scales
        v, wz = self.heading_velocity(sensordata)
        cmd = ref["command"]
        dv = v - cmd[:, :2]
        terms = {
            "tracking_lin_vel": np.exp(-(dv[:, 0] ** 2 + dv[:, 1] ** 2) / sc["tracking_lin_vel"]),
            "tracking_ang_vel": np.exp(-((wz - cmd[:, 2]) ** 2) / sc["tracking_ang_vel"]),
            **stability_terms(self, action, state.prev_action, r),
        }
        reward, parts = rewards.compose(terms, self.weights)
        flags, fallen = self.fall_state(sensordata)
        info = self.readout_info(r)
        info["com_reference"] = ref["com"]
        info["zmp_reference"] = ref["zmp_ref"]
        info["zmp_cart_table"] = ref["zmp"]
        info["phase"] = ref["phase"].astype(np.int64)
        info["steps_completed"] = ref["steps_completed"].copy()
        info["distance_m"] = np.linalg.norm(r["com"][:, :2] - self.start_com[:2], axis=1)
        info["command"] = cmd.copy()
        info["com_velocity"] = v
        info["yaw_rate"] = wz
        info["fallen"] = fallen
        info.update(flags)
        info.update(parts)
        return reward, fallen.copy(), info

    @property
    def start_com(self) -> np.ndarray:
        return self.ref_com[0]

