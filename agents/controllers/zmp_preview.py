"""ZMP-preview walking baseline (policy ``zmp-preview``, envs ``biped_envs/HOAP3Walk-v0`` / ``TEOWalk-v0``).

Per control step, on a batch of observations (layout: :attr:`biped_envs.tasks.walk.WalkTask.obs_layout`;
all references in the heading frame of the measured pelvis):

1. References: the pattern generator's CoM (cart-table preview control, Kajita et al. 2003, ICRA) and both
   soles' poses, from the observation blocks ``com_reference`` and ``feet_reference``.
2. Pelvis pose: upright, yaw = the mean of the two soles' yaws; position = CoM reference minus the CoM-pelvis
   offset of the start stance (:meth:`WalkTask.pelvis_reference`); with ``com_iterations`` > 0 the offset is
   corrected by fixed-point iterations on the model's whole-body CoM with the legs at their IK angles
   (``p <- p + (c_ref - c_model(p))`` horizontally: the swing leg's mass moves the CoM towards it).
3. Joint targets: the analytic leg IK of both legs (:func:`biped_envs.tasks.walk.legs_ik`, one
   implementation for every robot) -> the normalized position-servo action; the other actuators hold the start
   pose.
4. Optional second stage (``second_stage=True``; Kajita 2003 §3.4 applied to the measured ZMP): the measured
   ZMP error ``dp = p_ref - p_measured`` goes into a per-row FIFO of ``N + 1`` samples (N = preview samples);
   a second cart-table preview controller (:class:`biped_envs.gait.preview.PreviewController`, the same
   gains) tracks that window as its reference, so its CoM output corrects the CoM reference one preview time
   after the error was measured (the FIFO delay). Its state lives here, per row, and is reset where
   ``episode_start`` is set, so vector-env rows stay independent. ``second_stage_gain`` scales the correction
   (0.3 for HOAP-3: the measured error is a step old when it acts, and at 0.5 or 1.0 the correction of the
   lateral sway comes out of phase and tips the robot; at 0.3 it lowers the ZMP error of the 12-step walk and
   carries the sideways steps that the first stage alone falls on, but 9-10 cm steps fall with it).

Gains: ``configs/controllers/zmp_preview.yaml``; policy kwargs override them (unknown keys rejected).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from biped_envs.config import load_yaml
from biped_envs.gait.preview import PreviewController
from biped_envs.validation import check_bool, check_int, check_kwargs, check_real

from ..policy import BatchPolicy

CONFIG = "controllers/zmp_preview.yaml"


def zmp_preview_gains(env_id: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Settings for ``env_id`` from ``configs/controllers/zmp_preview.yaml`` with ``overrides`` on top."""
    data = load_yaml(CONFIG)
    key = env_id.split("/")[-1]
    if key not in data:
        raise ValueError(f"{CONFIG} has no section {key}; present: {', '.join(sorted(data))}")
    gains = dict(data[key])
    overrides = dict(overrides or {})
    check_kwargs("policy 'zmp-preview'", overrides, set(gains))
    gains.update(overrides)
    return {"com_iterations": check_int("com_iterations", gains["com_iterations"], low=0),
            "second_stage": check_bool("second_stage", gains["second_stage"]),
            "second_stage_gain": check_real("second_stage_gain", gains["second_stage_gain"], low=0.0),
            "deflection_compensation": check_real("deflection_compensation",
                                                  gains.get("deflection_compensation", 0.0), low=0.0),
            "velocity_feedforward": check_real("velocity_feedforward", gains.get("velocity_feedforward", 0.0),
                                               low=0.0)}


class ZMPPreviewPolicy(BatchPolicy):
    """Pattern references -> pelvis pose -> analytic leg IK -> servo targets (module docstring)."""

    def __init__(self, env: Any, **kwargs: Any):
        from biped_envs.tasks.walk import WalkTask

        task = env.unwrapped.task
        if not isinstance(task, WalkTask):
            raise ValueError(f"policy 'zmp-preview' supports the walking envs; got task {type(task).__name__}")
        self.task = task
        self.gains = zmp_preview_gains(task.robot.env_id, kwargs)
        model = task.model
        jids = model.actuator_trnid[:, 0]
        lo, hi = model.jnt_range[jids].T
        self.mid, self.half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        act_joints = [model.joint(int(j)).name for j in jids]
        self.leg_act = np.array([act_joints.index(j) for j in task.joints])
        self.hold = np.asarray(task.nominal_action, float)
        lay = task.obs_layout
        self.s_com_ref, self.s_feet = lay["com_reference"], lay["feet_reference"]
        self.s_zmp, self.s_zmp_ref = lay["zmp"], lay["zmp_reference"]
        self.n_preview = task.n_preview
        self._gains = task.gait.gains()
        self._stage2: PreviewController | None = None
        self._init_deflection(model, jids)
        self._fifo: np.ndarray | None = None
        self.max_drop = 0.02

    # ------------------------------------------------------------------ second stage (per-row state)
    def _second_stage(self, obs: np.ndarray, episode_start: np.ndarray) -> np.ndarray:
        n = obs.shape[0]
        m = self.n_preview + 1
        if self._stage2 is None or self._stage2.batch_shape != (2, n):
            self._stage2 = PreviewController(self._gains, (2, n))
            self._fifo = np.zeros((2, n, m))
            episode_start = np.ones(n, dtype=bool)
        rows = np.flatnonzero(episode_start)
        if rows.size:
            self._stage2.reset((slice(None), rows), 0.0)
            self._fifo[:, rows] = 0.0
        dp = (obs[:, self.s_zmp_ref] - obs[:, self.s_zmp]).T                     # (2, n)
        self._fifo[..., :-1] = self._fifo[..., 1:]
        self._fifo[..., -1] = dp
        com, _, _, _ = self._stage2.step(self._fifo)
        return self.gains["second_stage_gain"] * com.T                           # (n, 2)

    # ------------------------------------------------------------------ servo deflection compensation
    def _init_deflection(self, model: Any, jids: np.ndarray) -> None:
        import mujoco
        task = self.task
        self._fmodel = m = copy.deepcopy(model)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self._fdata = mujoco.MjData(m)
        leg_jids = [m.joint(j).id for j in task.joints]
        self._leg_dof = np.array([m.jnt_dofadr[j] for j in leg_jids])
        self._leg_kp = -model.actuator_biasprm[self.leg_act, 1]
        self._leg_lag = -model.actuator_biasprm[self.leg_act, 2] / self._leg_kp     # kv / kp (s)
        self._prev_q: np.ndarray | None = None
        self._foot_body = [m.body(f.body).id for f in task.spec.feet]
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        lay = task.obs_layout
        self.s_phase = lay["phase"]
        self._g_over_z = task.gravity / task.settings.com_height

    def support_shares(self, obs: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """(n, 2) share of the ground reaction on the right and left sole: all on the stance sole in single
        support; in double support by the position of the ZMP reference on the segment between the two
        soles' ZMP rest points (Kajita et al. 2014, Introduction to Humanoid Robotics, sec. 4.6: the ZMP
        of each foot and the ratio of the vertical forces)."""
        from biped_envs.gait.phases import SINGLE_LEFT, SINGLE_RIGHT
        task = self.task
        s = task.settings
        phase = np.argmax(obs[:, self.s_phase], axis=1)
        c, sn = np.cos(feet_yaw), np.sin(feet_yaw)
        side = np.array([-1.0, 1.0])
        dy = -side * s.zmp_inset
        rest = feet[..., :2] + np.stack([c * s.zmp_point_x - sn * dy, sn * s.zmp_point_x + c * dy], axis=-1)
        d = rest[:, 1] - rest[:, 0]
        p = obs[:, self.s_zmp_ref]
        a_left = np.clip(np.einsum("ij,ij->i", p - rest[:, 0], d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-12),
                         0.0, 1.0)
        a_left = np.where(phase == SINGLE_LEFT, 1.0, np.where(phase == SINGLE_RIGHT, 0.0, a_left))
        return np.stack([1.0 - a_left, a_left], axis=1)

    def leg_torques(self, obs: np.ndarray, pelvis: np.ndarray, yaw: np.ndarray, q: np.ndarray,
                    feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """Leg joint torques (n, 12) that hold the pattern's pose under gravity and the cart-table CoM
        acceleration: inverse dynamics of the whole body (``mujoco.mj_inverse``, no contacts, base
        acceleration ``c_ddot = g / z_c (c_ref - p_ref)``, the cart-table model inverted), minus the ground
        reaction that balances the floating base, applied at the ZMP reference on the soles in proportion to
        :meth:`support_shares`: ``tau = tau_inv - sum_i a_i J_i^T W`` with ``J_base^T W = tau_inv,base``."""
        import mujoco
        m, d, task = self._fmodel, self._fdata, self.task
        n = obs.shape[0]
        share = self.support_shares(obs, feet, feet_yaw)
        zmp_ref = obs[:, self.s_zmp_ref]
        com_ref = obs[:, self.s_com_ref]
        acc = self._g_over_z * (com_ref[:, :2] - zmp_ref)
        out = np.empty((n, 12))
        root = task._root
        for i in range(n):
            d.qpos[:] = task._q_stand
            d.qpos[root:root + 3] = pelvis[i]
            d.qpos[root + 3:root + 7] = (np.cos(0.5 * yaw[i]), 0.0, 0.0, np.sin(0.5 * yaw[i]))
            d.qpos[task._leg_qadr] = q[i]
            d.qvel[:] = 0.0
            d.qacc[:] = 0.0
            d.qacc[0:2] = acc[i]
            mujoco.mj_inverse(m, d)
            tau = d.qfrc_inverse
            point = np.array([zmp_ref[i, 0], zmp_ref[i, 1], feet[i, :, 2].min()])
            jt = []
            for b in self._foot_body:
                mujoco.mj_jac(m, d, self._jacp, self._jacr, point, b)
                jt.append(np.vstack([self._jacp, self._jacr]))
            wrench = np.linalg.solve(jt[0][:, :6].T, tau[:6])
            t_leg = tau[self._leg_dof].copy()
            for f in range(2):
                t_leg -= share[i, f] * (jt[f][:, self._leg_dof].T @ wrench)
            out[i] = t_leg
        return out

    # ------------------------------------------------------------------ act
    def joint_targets(self, obs: np.ndarray, correction: np.ndarray | None = None) -> np.ndarray:
        """Leg joint targets (n, 12) from the observation's references (heading frame)."""
        task = self.task
        n = obs.shape[0]
        com_ref = obs[:, self.s_com_ref].copy()
        if correction is not None:
            com_ref[:, :2] += correction
        f = obs[:, self.s_feet]
        feet = f[:, :6].reshape(n, 2, 3)
        feet_yaw = f[:, 6:8]
        yaw = feet_yaw.mean(axis=1)
        pelvis = task.pelvis_reference(com_ref, yaw)
        q = self._ik(pelvis, yaw, feet, feet_yaw)
        for _ in range(self.gains["com_iterations"]):
            for i in range(n):
                c = task.whole_body_com(pelvis[i], float(yaw[i]), q[i])
                pelvis[i, :2] += com_ref[i, :2] - c[:2]
            q = self._ik(pelvis, yaw, feet, feet_yaw)
        k = self.gains["deflection_compensation"]
        if k > 0.0:
            q = q + k * self.leg_torques(obs, pelvis, yaw, q, feet, feet_yaw) / self._leg_kp
        return q

    def _ik(self, pelvis: np.ndarray, yaw: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """Leg IK; a row whose feet are out of reach (a knee at full stretch) gets its pelvis lowered in 1 mm
        steps (at most ``max_drop`` m) until both feet are reachable (``pelvis`` is updated in place)."""
        from biped_envs.tasks.walk import legs_ik

        geoms = self.task.geoms
        try:
            return legs_ik(geoms, pelvis, yaw, feet, feet_yaw)
        except ValueError:
            pass
        out = np.empty((pelvis.shape[0], 12))
        for i in range(pelvis.shape[0]):
            for _ in range(int(round(self.max_drop / 1e-3)) + 1):
                try:
                    out[i] = legs_ik(geoms, pelvis[i:i + 1], yaw[i:i + 1], feet[i:i + 1], feet_yaw[i:i + 1])[0]
                    break
                except ValueError:
                    pelvis[i, 2] -= 1e-3
            else:
                raise ValueError(f"zmp-preview: feet out of reach even with the pelvis {self.max_drop} m lower")
        return out

    def _velocity_lead(self, q: np.ndarray, episode_start: np.ndarray) -> np.ndarray:
        """Servo-lag lead ``(kv / kp) q_dot_ref`` (n, 12): the servo ``tau = kp (q_t - q) - kv q_dot`` tracks a
        moving target ``q_t = q_ref + (kv / kp) q_dot_ref`` without the ``kv / kp`` lag; ``q_dot_ref`` is the
        backward difference of this row's pattern joints (per-row state, reset where ``episode_start``)."""
        if self._prev_q is None or self._prev_q.shape != q.shape:
            self._prev_q = q.copy()
        rows = np.flatnonzero(episode_start)
        self._prev_q[rows] = q[rows]
        lead = (q - self._prev_q) * (self._leg_lag / self.task.dt)
        self._prev_q[...] = q
        return lead

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        correction = self._second_stage(obs, episode_start) if self.gains["second_stage"] else None
        q = self.joint_targets(obs, correction)
        if self.gains["velocity_feedforward"] > 0.0:
            q = q + self.gains["velocity_feedforward"] * self._velocity_lead(q, episode_start)
        action = np.broadcast_to(self.hold, (obs.shape[0], self.hold.size)).copy()
        action[:, self.leg_act] = (q - self.mid[self.leg_act]) / self.half[self.leg_act]
        return action, state
