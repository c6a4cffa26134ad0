"""Knee-bend (squat) tracking for TEO (policy ``squat``, env ``biped_envs/TEOSquat-v0``).

Per control step, on a batch of observations (layout: :mod:`biped_envs.tasks.teo_squat`):

1. Reference: the CoM height h, its rate and acceleration are the observation block ``reference``.
2. Whole-body feed-forward pose: the task's :class:`~biped_envs.tasks.teo_squat.SquatKinematics`
   tabulates, over the bend's height range, the upright pelvis position that puts the model's CoM at
   height h exactly over the CoM target point with both soles at their standing poses (Newton on the
   MuJoCo CoM, analytic leg IK inside). The table is interpolated at h (frame T: origin on the floor
   under the target point).
3. Slow CoM correction: the measured CoM error e = (CoM - mid-feet) - (target offset, h) from the
   observation is integrated, ``I += e dt``, and the pelvis moves by ``-com_ki * I`` (per axis,
   at most ``com_max``): it removes the static offsets the kinematic model does not know
   (servo sag under load, sole penetration, the reset noise's settled foot placement).
4. Analytic leg IK (:func:`biped_envs.robots.leg_ik.leg_ik_batch`) of both legs for the corrected
   pelvis with the soles at their standing poses -> joint targets q*.
5. Servo feed-forward: a position servo tau = kp (q_t - q) - kv qdot lags a moving target by
   (kv/kp) qdot*; the target sent is q_t = q* + velocity_feedforward (kv/kp) (dq*/dh) h_dot + I_q,
   with I_q = joint_ki * integral (q* - q) dt (at most ``joint_max_deg``) taking out the servos'
   steady-state sag under the gravity load. Keep joint_ki small: in stance the ankle servos carry
   the whole robot as an inverted pendulum, a lightly damped mode (~7 rad/s, zeta ~0.2 from the
   servo gains) that a fast integrator destabilizes (joint_ki = 5 1/s makes it diverge).
6. Optional ankle feedback (``ankle_kp`` > 0, off by default): the horizontal capture-point error
   xi - xi_ref (xi = c + cdot / omega) moves both ankle pitches by ``ankle_kp * error_x`` (rad/m,
   pitch + = toes down pushes the CoP forward), the ankle rolls by ``-ankle_kp * error_y``.
7. Actions: the env's action for the servo targets q_t (``task.action_for_targets``: (q_t - q_nominal) /
   action_scale with the default ``action_mode="nominal"``); other actuated joints, e.g. the trunk with
   ``upper_body="trunk_joints"``, hold the nominal pose.

Recurrent state (N, 12 + 3): the joint and CoM integrators, zeroed where ``episode_start``.
Gains: ``configs/controllers/squat.yaml``; policy kwargs override them (unknown keys are rejected).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from biped_envs.robots import SIDES
from biped_envs.robots.leg_ik import leg_ik_batch
from biped_envs.robots.stance import gravity
from biped_envs.validation import check_real

from ..policy import BatchPolicy
from .common import policy_settings

SECTION = "TEOSquat-v0"
VECTOR_GAINS = ("com_ki", "com_max")


@dataclass(frozen=True)
class SquatGains:
    """The squat law's gains (module docstring; ``configs/controllers/squat.yaml`` documents each);
    ``com_ki`` and ``com_max`` are a number or three (x, y, z)."""

    table_points: float
    com_ki: Any
    com_max: Any
    joint_ki: float
    joint_max_deg: float
    velocity_feedforward: float
    ankle_kp: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in VECTOR_GAINS:
                vals = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value] * 3
                if len(vals) != 3:
                    raise ValueError(f"squat {f.name}={value!r} must be a number or 3 numbers (x, y, z)")
                value = np.array([check_real(f"squat {f.name}", v, low=0.0) for v in vals])
            else:
                value = check_real(f"squat {f.name}", value, low=0.0)
            object.__setattr__(self, f.name, value)


class SquatPolicy(BatchPolicy):
    """CoM-height tracking through the leg IK (see the module docstring), on batches (N, obs_dim)."""

    def __init__(self, env: Any, **kwargs: Any):
        from biped_envs.tasks.teo_squat import TEOSquatTask, squat_kinematics

        task = env.unwrapped.task
        if not isinstance(task, TEOSquatTask):
            raise ValueError(f"policy 'squat' supports biped_envs/TEOSquat-v0; got task {type(task).__name__}")
        if task.actuation != "position":
            raise ValueError(f"policy 'squat' needs env kwarg actuation='position' (got {task.actuation!r})")
        self.gains = g = asdict(policy_settings(SquatGains, "squat.yaml", kwargs, "squat", section=SECTION))
        self.task = task
        self.dt = float(task.dt)
        self.nj = int(task.njoints)
        kin = squat_kinematics(task.upper_body, task.squat.com_over)
        self.kin = kin
        self.offset = np.asarray(task.com_target_offset, float)
        self.h0 = float(task.com_height0)

        # table of the feed-forward pose over the bend (and a little beyond both ends)
        lo = self.h0 - task.max_depth - 0.002
        hi = self.h0 + 0.004
        self.grid = np.linspace(lo, hi, int(g["table_points"]))
        pelvis, legs = [], []
        guess = None
        for h in self.grid[::-1]:  # from the standing height down, warm-started
            p, q = kin.solve(float(h), guess)
            guess = p
            pelvis.append(p)
            legs.append(q)
        self.pelvis_table = np.array(pelvis[::-1])
        self.leg_table = np.array(legs[::-1])
        self.dq_dh = np.gradient(self.leg_table, self.grid, axis=0)
        self.feet = kin.feet
        self.geoms = kin.geoms

        # actuators: joint ranges (servo mapping), servo gains from the compiled model
        model = task.model
        jids = model.actuator_trnid[:, 0]
        act_joints = [model.joint(int(j)).name for j in jids]
        kp = -model.actuator_biasprm[:, 1]
        kv = -model.actuator_biasprm[:, 2]
        leg_names = list(kin.joint_names)  # right hip yaw ... left ankle roll
        # actuator a <- IK leg column (or -1: hold nominal)
        self.leg_col = np.array([leg_names.index(n) if n in leg_names else -1 for n in act_joints])
        joints = list(task.joints)
        self.obs_col = np.array([joints.index(n) for n in act_joints])
        self.nominal = np.asarray(task.nominal_q, float)[self.obs_col]
        # per IK leg column: actuator index and servo lag kv / kp
        self.act_of_leg = np.array([act_joints.index(n) for n in leg_names])
        self.lag = (kv / kp)[self.act_of_leg]
        self.obs_of_leg = np.array([joints.index(n) for n in leg_names])
        # anti-windup: clamp the integrals so that each correction stays within its maximum
        self.joint_windup = math.radians(g["joint_max_deg"]) / max(g["joint_ki"], 1e-12)
        self.com_windup = g["com_max"] / np.maximum(g["com_ki"], 1e-12)
        self.i_pitch = np.array([leg_names.index(f"{s}_ankle_pitch") for s in SIDES])
        self.i_roll = np.array([leg_names.index(f"{s}_ankle_roll") for s in SIDES])
        self.xi_ref = np.zeros(2)  # the CoM target is the capture point's target at rest
        self.eye = np.eye(3)

    # ------------------------------------------------------------------ readouts
    def split(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """The observation's named blocks (the task's ``obs_layout``), each (N, size)."""
        return {name: obs[:, sl] for name, sl in self.task.obs_layout.items()}

    def interp(self, table: np.ndarray, h: np.ndarray) -> np.ndarray:
        """Table (H, K) linearly interpolated at heights h (N,) -> (N, K) (clamped at the ends)."""
        return np.stack([np.interp(h, self.grid, table[:, k]) for k in range(table.shape[1])], axis=1)

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        g = self.gains
        n = obs.shape[0]
        nleg = self.leg_table.shape[1]
        if state is None or np.shape(state) != (n, nleg + 3):
            state = np.zeros((n, nleg + 3))
        state = np.where(episode_start[:, None], 0.0, state)
        iq, ic = state[:, :nleg], state[:, nleg:]
        o = self.split(obs)
        h, hd = o["reference"][:, 0], o["reference"][:, 1]

        # slow CoM correction from the measured error
        target = np.concatenate([np.broadcast_to(self.offset, (n, 2)), h[:, None]], axis=1)
        err = o["com"] - target
        ic = np.clip(ic + err * self.dt, -self.com_windup, self.com_windup)
        pelvis = self.interp(self.pelvis_table, h) - g["com_ki"] * ic

        # analytic IK of both legs, soles at their standing poses
        rot = np.broadcast_to(self.eye, (n, 3, 3))
        q_star = np.concatenate([
            leg_ik_batch(geom, (pelvis, rot), (np.broadcast_to(fp, (n, 3)), np.broadcast_to(fr, (n, 3, 3))))
            for geom, (fp, fr) in zip(self.geoms, self.feet)], axis=1)

        # servo feed-forward and sag integrator
        q_meas = o["q"][:, self.obs_of_leg]
        iq = np.clip(iq + (q_star - q_meas) * self.dt, -self.joint_windup, self.joint_windup)
        qd_star = self.interp(self.dq_dh, h) * hd[:, None]
        q_cmd = q_star + g["velocity_feedforward"] * self.lag * qd_star + g["joint_ki"] * iq

        if g["ankle_kp"] > 0:
            omega = math.sqrt(gravity(self.task.model) / max(self.h0, 1e-3))
            xi = o["com"][:, :2] + o["com_vel"][:, :2] / omega
            e_xi = xi - (self.offset + self.xi_ref)
            q_cmd[:, self.i_pitch] += g["ankle_kp"] * e_xi[:, :1]
            q_cmd[:, self.i_roll] -= g["ankle_kp"] * e_xi[:, 1:2]

        targets = np.broadcast_to(self.nominal, (n, self.nominal.size)).copy()
        legs = self.leg_col >= 0
        targets[:, legs] = q_cmd[:, self.leg_col[legs]]
        action = self.task.action_for_targets(targets)
        return action, np.concatenate([iq, ic], axis=1)
