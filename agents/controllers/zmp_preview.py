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

5. Servo feed-forward for heavy robots (TEO, 55.9 kg; off for HOAP-3, 8.8 kg, which walks without it):

   * deflection compensation (``deflection_compensation``, a factor on it): a position servo
     ``tau = kp (q_t - q) - kv q_dot`` only produces torque by lagging its target, so under TEO's weight the
     stance hip and ankle rolls give way by several degrees, the pelvis rolls and the sway overshoots. The
     targets become ``q_t = q + tau_ff / kp`` with ``tau_ff`` the pattern's joint torques from whole-body
     inverse dynamics (:meth:`ZMPPreviewPolicy.leg_torques`: the legs' rates from the pattern, the base
     accelerating with the cart-table CoM, the ground reaction at the ZMP reference shared between the soles).
     (the servo law solved for the target that gives ``tau_ff`` at ``q``: a joint-deflection compensation). It
     includes the swing leg's weight on the stance hip roll and the yaw moment of the swing on the stance hip
     yaw.
   * velocity lead (``velocity_feedforward``): ``+ (kv / kp) d q_t / dt``, the servo's first-order lag undone.
   * DCM feedback (``dcm_gain``, ``dcm_max_shift``; :meth:`ZMPPreviewPolicy.dcm_shift`,
     :meth:`~ZMPPreviewPolicy.ankle_offsets`): the measured capture
     point's error relative to the stance sole shifts the ZMP through the ankle targets (Englsberger et al.
     2011), which damps the lateral sway that an open-loop pattern on compliant servos lets grow.

   The pattern index of a row (for the pattern's CoM velocity) and the rate histories are per-row state,
   reset where ``episode_start`` is set.

Gains: ``configs/controllers/zmp_preview.yaml``; policy kwargs override them (unknown keys rejected).
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np

from biped_envs.config import load_yaml
from biped_envs.gait.preview import PreviewController
from biped_envs.gait.step_adjustment import StepAdjuster, StepAdjustment, StepLimits
from biped_envs.validation import check_bool, check_int, check_kwargs, check_real

from ..policy import BatchPolicy
from .common import check_correction

CONFIG = "controllers/zmp_preview.yaml"


def without_push_recovery(env_id: str) -> dict[str, Any]:
    """The kwargs that turn ``env_id``'s push recovery off (step adjustment, swing tilt compensation and, for
    HOAP-3, the DCM feedback): the walk of the source documents' controller, bit for bit as before step
    adjustment existed (the ``without_push_recovery`` section of ``configs/controllers/zmp_preview.yaml``)."""
    table = load_yaml(CONFIG)["without_push_recovery"]
    key = env_id.split("/")[-1]
    if key not in table:
        raise ValueError(f"{CONFIG}: without_push_recovery has no entry {key}; present: {', '.join(sorted(table))}")
    return dict(table[key])


def zmp_preview_gains(env_id: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Settings for ``env_id`` from ``configs/controllers/zmp_preview.yaml`` with ``overrides`` on top."""
    data = load_yaml(CONFIG)
    key = env_id.split("/")[-1]
    if key not in data or key == "without_push_recovery":
        sections = sorted(k for k in data if k != "without_push_recovery")
        raise ValueError(f"{CONFIG} has no section {key}; present: {', '.join(sections)}")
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
                                               low=0.0),
            "dcm_gain": check_real("dcm_gain", gains.get("dcm_gain", 0.0), low=0.0),
            "dcm_max_shift": check_real("dcm_max_shift", gains.get("dcm_max_shift", 0.0), low=0.0),
            "step_adjustment": check_bool("step_adjustment", gains.get("step_adjustment", False)),
            "swing_tilt_compensation": check_real("swing_tilt_compensation",
                                                  gains.get("swing_tilt_compensation", 0.0), low=0.0, high=1.0),
            **{name: check_real(name, gains[name]) for name in STEP_KWARGS if name in gains}}


#: step-adjustment kwargs (:mod:`biped_envs.gait.step_adjustment`): law gains, then the landing limits
STEP_KWARGS = ("step_gain", "step_max_growth", "step_deadband", "step_freeze", "step_max_forward",
               "step_max_backward", "step_min_width", "step_max_width")


def step_adjustment_settings(gains: dict[str, Any]) -> tuple[StepLimits, StepAdjustment]:
    """The landing limits and the law of the ``step_*`` settings (each validated, naming the kwarg)."""
    missing = [name for name in STEP_KWARGS if name not in gains]
    if missing:
        raise ValueError(f"policy 'zmp-preview': step_adjustment=true needs {', '.join(missing)} "
                         f"(in {CONFIG} or as policy kwargs)")
    limits = StepLimits(gains["step_max_forward"], gains["step_max_backward"], gains["step_min_width"],
                        gains["step_max_width"])
    law = StepAdjustment(gains["step_gain"], gains["step_max_growth"], gains["step_deadband"], gains["step_freeze"])
    return limits, law


def _turn(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Vectors (n, ..., 2) turned by ``angle`` (n,) about z (elementwise: the same bits for every batch size)."""
    c = np.cos(angle).reshape((-1,) + (1,) * (v.ndim - 2))
    s = np.sin(angle).reshape((-1,) + (1,) * (v.ndim - 2))
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


class ZMPPreviewPolicy(BatchPolicy):
    """Pattern references -> pelvis pose -> analytic leg IK -> servo targets (module docstring)."""

    @classmethod
    def resolved_kwargs(cls, env_id: str, kwargs: dict[str, Any]) -> dict[str, Any]:
        """Every setting of ``env_id``'s section with ``kwargs`` on top (what a run directory records)."""
        return zmp_preview_gains(env_id, kwargs)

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
        self._init_feedforward(model)
        self._fifo: np.ndarray | None = None
        self.max_drop = 0.02
        #: the pattern comes from the observation only (the joystick envs: an online pattern per row)
        self.online = "com_reference_vel" in task.obs_layout
        if self.online and self.gains["step_adjustment"]:
            raise ValueError(f"policy 'zmp-preview': step_adjustment=true needs a fixed footstep plan; "
                             f"{task.robot.env_id} plans its footsteps online (pass step_adjustment=false)")
        self._step_settings = step_adjustment_settings(self.gains) if self.gains["step_adjustment"] else None
        self.adjuster: StepAdjuster | None = None
        self.s_gravity, self.s_phase_time = lay["gravity"], lay["time_in_phase"]
        # the IMU sits in the chest (HOAP-3) or the torso (TEO): its tilt is the pelvis's only while the upper body
        # is held still, so a task-driven upper body (gait-synchronized trunk motion, the emulator) turns it off
        tilt = self.gains["swing_tilt_compensation"] > 0.0 and task.drive.ctrl_table is None
        self._swing_weight = self._swing_weights() if tilt and not self.online else None
        self._tilt = tilt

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
    def _init_feedforward(self, model: Any) -> None:
        """Model data of the servo feed-forward and the DCM feedback (section 5 of the module docstring)."""
        task = self.task
        # inverse dynamics of the pattern: no contacts, no joint limits (constraints off)
        self._fmodel = m = copy.deepcopy(model)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self._fdata = mujoco.MjData(m)
        self._leg_dof = np.array([m.jnt_dofadr[m.joint(j).id] for j in task.joints])
        self._foot_body = [m.body(f.body).id for f in task.spec.feet]
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        # servo law tau = kp (q_t - q) - kv q_dot: gains from the actuators' bias (biped_envs.robots.actuation)
        self._leg_kp = -model.actuator_biasprm[self.leg_act, 1]
        self._leg_lag = -model.actuator_biasprm[self.leg_act, 2] / self._leg_kp     # kv / kp (s)
        kinds = [j.split("_", 1)[1] for j in task.joints]
        self._ankle_pitch = np.array([i for i, k in enumerate(kinds) if k == "ankle_pitch"])
        self._ankle_roll = np.array([i for i, k in enumerate(kinds) if k == "ankle_roll"])
        self._g_over_z = task.gravity / task.settings.com_height
        self._omega = float(np.sqrt(self._g_over_z))
        lay = task.obs_layout
        self.s_phase, self.s_com, self.s_com_vel = lay["phase"], lay["com"], lay["com_vel"]
        # per-row state: target and joint histories, pattern sample index
        self._prev_target: np.ndarray | None = None
        self._hist: np.ndarray | None = None
        self._tick: np.ndarray | None = None

    def support_shares(self, obs: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """(n, 2) share of the ground reaction on the right and left sole: all on the stance sole in single
        support; in double support by the position of the ZMP reference on the segment between the two
        soles' ZMP rest points (the ZMP of two feet is the force-weighted mean of the feet's ZMPs, so a ZMP at
        fraction ``a`` of the way from the right to the left rest point puts ``a`` of the load on the left)."""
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
        rel = p - rest[:, 0]
        # elementwise dot products: the same bits for every batch size
        a_left = np.clip((rel[:, 0] * d[:, 0] + rel[:, 1] * d[:, 1])
                         / np.maximum(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1], 1e-12), 0.0, 1.0)
        a_left = np.where(phase == SINGLE_LEFT, 1.0, np.where(phase == SINGLE_RIGHT, 0.0, a_left))
        return np.stack([1.0 - a_left, a_left], axis=1)

    def leg_torques(self, obs: np.ndarray, pelvis: np.ndarray, yaw: np.ndarray, q: np.ndarray, qd: np.ndarray,
                    qdd: np.ndarray, feet: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """Leg joint torques (n, 12) that move the pattern's pose: whole-body inverse dynamics
        (``mujoco.mj_inverse``, contacts and limits off) with the legs at ``q`` moving at ``qd``, ``qdd`` (the
        pattern's joint rates) and the floating base accelerating with the cart-table CoM,
        ``c_ddot = g / z_c (c_ref - p_ref)`` (the cart-table ZMP ``p = c - z_c c_ddot / g`` of Kajita et al. 2003
        inverted), minus the ground reaction
        that balances the floating base, applied at the ZMP reference and shared between the soles by
        :meth:`support_shares`::

            tau = tau_inv,legs - sum_i a_i J_i,legs^T W,    J_base^T W = tau_inv,base

        (``J_i``: the 6 x nv Jacobian of the ZMP point moving with sole ``i``; its base columns are the same for
        every body, so one 6 x 6 solve gives the wrench ``W``). The swing leg's own inertia and weight and its
        reaction on the stance leg (e.g. the stance hip-roll load and the hip-yaw moment of the swing) are in it."""
        m, d, task = self._fmodel, self._fdata, self.task
        n = obs.shape[0]
        share = self.support_shares(obs, feet, feet_yaw)
        zmp_ref = obs[:, self.s_zmp_ref]
        acc = self._g_over_z * (obs[:, self.s_com_ref][:, :2] - zmp_ref)
        out = np.empty((n, 12))
        root = task._root
        point = np.zeros(3)
        for i in range(n):
            d.qpos[:] = task._q_stand
            d.qpos[root:root + 3] = pelvis[i]
            d.qpos[root + 3:root + 7] = (np.cos(0.5 * yaw[i]), 0.0, 0.0, np.sin(0.5 * yaw[i]))
            d.qpos[task._leg_qadr] = q[i]
            d.qvel[:] = 0.0
            d.qvel[self._leg_dof] = qd[i]
            d.qacc[:] = 0.0
            d.qacc[0:2] = acc[i]
            d.qacc[self._leg_dof] = qdd[i]
            mujoco.mj_inverse(m, d)
            tau = d.qfrc_inverse
            point[:2] = zmp_ref[i]
            point[2] = feet[i, :, 2].min()
            t_leg = tau[self._leg_dof].copy()
            wrench = None
            for f, body in enumerate(self._foot_body):
                mujoco.mj_jac(m, d, self._jacp, self._jacr, point, body)
                jac = np.vstack([self._jacp, self._jacr])
                if wrench is None:
                    wrench = np.linalg.solve(jac[:, :6].T, tau[:6])
                t_leg -= share[i, f] * (jac[:, self._leg_dof].T @ wrench)
            out[i] = t_leg
        return out

    def _rates(self, q: np.ndarray, episode_start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Backward differences ``(q_dot, q_ddot)`` (n, 12) of this row's pattern joints (per-row history of the
        last two ticks, reset to rest where ``episode_start``)."""
        if self._hist is None or self._hist.shape[1:] != q.shape:
            self._hist = np.repeat(q[None], 2, axis=0)
        rows = np.flatnonzero(episode_start)
        self._hist[:, rows] = q[rows]
        dt = self.task.dt
        qd = (q - self._hist[0]) / dt
        qdd = (q - 2.0 * self._hist[0] + self._hist[1]) / (dt * dt)
        self._hist[1] = self._hist[0]
        self._hist[0] = q
        return qd, qdd

    # ------------------------------------------------------------------ act
    def pattern_pose(self, obs: np.ndarray, correction: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
        """``(pelvis (n, 3), pelvis_yaw (n,), feet (n, 2, 3), feet_yaw (n, 2), q (n, 12))``: the pattern's pose
        from the observation's references (heading frame) and its leg IK angles."""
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
        return pelvis, yaw, feet, feet_yaw, q

    def joint_targets(self, obs: np.ndarray, correction: np.ndarray | None = None) -> np.ndarray:
        """Leg joint angles (n, 12) of the pattern's pose (the leg IK, without the servo feed-forward)."""
        return self.pattern_pose(obs, correction)[-1]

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

    def _velocity_lead(self, target: np.ndarray, episode_start: np.ndarray) -> np.ndarray:
        """Servo-lag lead ``(kv / kp) d(target)/dt`` (n, 12): the servo ``tau = kp (q_t - q) - kv q_dot`` follows a
        moving target ``q_t = q_ref + (kv / kp) q_dot_ref`` without the ``kv / kp`` lag (a first-order lag of
        40-80 ms on TEO's leg servos); the rate is the backward difference of this row's servo targets
        (per-row state, reset where ``episode_start``)."""
        if self._prev_target is None or self._prev_target.shape != target.shape:
            self._prev_target = target.copy()
        rows = np.flatnonzero(episode_start)
        self._prev_target[rows] = target[rows]
        lead = (target - self._prev_target) * (self._leg_lag / self.task.dt)
        self._prev_target[...] = target
        return lead

    def _ticks(self, n: int, episode_start: np.ndarray) -> np.ndarray:
        """Per-row pattern sample index: control steps since the row's episode start (per-row state)."""
        if self._tick is None or self._tick.shape[0] != n:
            self._tick = np.zeros(n, dtype=np.int64)
            episode_start = np.ones(n, dtype=bool)
        self._tick[np.flatnonzero(episode_start)] = 0
        k = np.minimum(self._tick, self.task.n_ticks - 1)
        self._tick += 1
        return k

    def dcm_error(self, obs: np.ndarray, k: np.ndarray, feet_yaw: np.ndarray,
                  vel_correction: np.ndarray | None = None) -> np.ndarray:
        """Measured minus reference DCM (n, 2; heading frame, m), relative to the stance sole (see
        :meth:`dcm_shift`); ``vel_correction`` (n, 2; heading frame) is added to the pattern's CoM velocity (the
        step adjustment's correction)."""
        from biped_envs.gait.phases import SINGLE_LEFT, SINGLE_RIGHT
        n = obs.shape[0]
        p = self.task.pattern
        phase = np.argmax(obs[:, self.s_phase], axis=1)
        feet_ref = obs[:, self.s_feet][:, :6].reshape(n, 2, 3)
        stance = np.where((phase == SINGLE_LEFT)[:, None], feet_ref[:, 1],
                          np.where((phase == SINGLE_RIGHT)[:, None], feet_ref[:, 0], feet_ref.mean(axis=1)))
        err = obs[:, self.s_com][:, :2] - (obs[:, self.s_com_ref][:, :2] - stance[:, :2])
        # the pattern's CoM velocity (world) in the heading frame of the observation
        if self.online:
            v_ref = obs[:, self.task.obs_layout["com_reference_vel"]][:, :2]
        else:
            v_ref = _turn(p["com_vel"][k, :2], feet_yaw[:, 0] - p["feet_yaw"][k, 0])
        if vel_correction is not None:
            v_ref = v_ref + vel_correction
        return err + (obs[:, self.s_com_vel][:, :2] - v_ref) / self._omega

    def dcm_shift(self, obs: np.ndarray, k: np.ndarray, feet_yaw: np.ndarray,
                  vel_correction: np.ndarray | None = None) -> np.ndarray:
        """ZMP shift (n, 2) of the DCM (capture-point) feedback on the measured CoM (heading frame, m).

        Divergent component of motion ``xi = c + c_dot / omega``, ``omega = sqrt(g / z_c)`` (Englsberger et al.
        2011, IROS, "Bipedal walking control based on capture point dynamics"; Pratt et al. 2006): the LIPM
        gives ``xi_dot = omega (xi - p)``, so shifting the ZMP by ``dp = dcm_gain (xi - xi_ref)`` (``dcm_gain``
        > 1) makes the DCM error decay at ``omega (dcm_gain - 1)``. ``xi - xi_ref`` is measured relative to the
        stance sole (the observation's ``com`` block against the pattern's CoM minus the planned sole centre,
        and the measured CoM velocity against the pattern's: :meth:`dcm_error`), ``|dp|`` is clipped to
        ``dcm_max_shift``."""
        dp = self.gains["dcm_gain"] * self.dcm_error(obs, k, feet_yaw, vel_correction)
        norm = np.linalg.norm(dp, axis=1, keepdims=True)
        cap = self.gains["dcm_max_shift"]
        dp *= np.minimum(1.0, cap / np.maximum(norm, 1e-12))
        return dp

    def ankle_offsets(self, dp: np.ndarray, share: np.ndarray, feet_yaw: np.ndarray) -> np.ndarray:
        """Ankle target offsets (n, 12) that shift the ZMP by ``dp`` (n, 2; heading frame, m): foot ``i`` carries
        ``a_i m g dp`` of extra moment (``a_i``: its share of the load, :meth:`support_shares`), so its ankle
        pitch target moves by ``+a_i m g dp_x' / kp`` and its roll by ``-a_i m g dp_y' / kp`` (``'``: the sole's
        axes; the position servo makes torque ``kp`` per radian of lag)."""
        out = np.zeros((dp.shape[0], 12))
        mg = self.task.weight
        for f in range(2):
            cf, sf = np.cos(feet_yaw[:, f]), np.sin(feet_yaw[:, f])
            dx = cf * dp[:, 0] + sf * dp[:, 1]
            dy = -sf * dp[:, 0] + cf * dp[:, 1]
            ip, ir = self._ankle_pitch[f], self._ankle_roll[f]
            out[:, ip] = share[:, f] * mg * dx / self._leg_kp[ip]
            out[:, ir] = -share[:, f] * mg * dy / self._leg_kp[ir]
        return out

    # ------------------------------------------------------------------ step adjustment (per-row state)
    def adjust_steps(self, obs: np.ndarray, k: np.ndarray, episode_start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The observation with its pattern blocks (``com_reference``, ``zmp_reference``, ``feet_reference``)
        moved to this row's adjusted pattern, and the CoM velocity correction (n, 2; heading frame).

        Per tick: the DCM error against the adjusted pattern (:meth:`dcm_error`), turned to the world frame,
        re-plans the footsteps (:meth:`biped_envs.gait.step_adjustment.StepAdjuster.update`); the adjuster's
        corrections at this tick (world) are turned into the observation's heading frame and added. The adjuster
        (one per batch size) resets the rows where ``episode_start`` is set."""
        n = obs.shape[0]
        task = self.task
        if self.adjuster is None or self.adjuster.n_rows != n:
            limits, law = self._step_settings
            self.adjuster = StepAdjuster(task.plan, self._gains, n, limits, law)
            episode_start = np.ones(n, dtype=bool)
        adj = self.adjuster
        rows = np.flatnonzero(episode_start)
        if rows.size:
            adj.reset(rows)
        feet_yaw = obs[:, self.s_feet][:, 6:8]
        phi = feet_yaw[:, 0] - task.pattern["feet_yaw"][k, 0]           # world -> heading
        com, vel, _ = adj.corrections()
        before = self._shift_pattern(obs, phi, com, adj.feet_offset, None)
        err = self.dcm_error(before, k, feet_yaw, _turn(vel, phi))
        adj.update(k, _turn(err, -phi))
        com, vel, zmp_ref, feet = adj.tick(k)
        return self._shift_pattern(obs, phi, com, feet, zmp_ref), _turn(vel, phi)

    def _shift_pattern(self, obs: np.ndarray, phi: np.ndarray, com: np.ndarray, feet: np.ndarray,
                       zmp_ref: np.ndarray | None) -> np.ndarray:
        """``obs`` with world-frame offsets of the CoM (n, 2), the soles (n, 2, 2) and the ZMP reference (n, 2)
        added to its pattern blocks (turned by ``phi`` into the heading frame)."""
        out = obs.copy()
        out[:, self.s_com_ref.start:self.s_com_ref.start + 2] += _turn(com, phi)
        f = self.s_feet.start
        block = out[:, f:f + 6].reshape(-1, 2, 3)
        block[..., :2] += _turn(feet, phi)
        out[:, f:f + 6] = block.reshape(-1, 6)
        if zmp_ref is not None:
            out[:, self.s_zmp_ref] += _turn(zmp_ref, phi)
        return out

    # ------------------------------------------------------------------ swing foot against the body's tilt
    def _swing_weights(self) -> np.ndarray:
        """(n_ticks, 2) weight of the tilt compensation of each leg: 1 while its foot swings (the pattern lifts
        it), falling linearly to 0 over the double support after its touch-down."""
        p = self.task.pattern
        up = p["feet_pos"][:, :, 2] > 0.0
        w = up.astype(float)
        ramp = max(int(round(self.task.plan.double_support / self.task.dt)), 1)
        for f in range(2):
            last = -10 ** 9
            for k in range(w.shape[0]):
                if up[k, f]:
                    last = k
                elif k - last <= ramp:
                    w[k, f] = 1.0 - (k - last) / ramp
        return w

    def tilt_compensated(self, obs: np.ndarray, k: np.ndarray, q: np.ndarray, feet: np.ndarray,
                         feet_yaw: np.ndarray) -> np.ndarray:
        """Leg angles ``q`` (n, 12) with each swinging leg re-solved for the measured pelvis: at the origin of the
        heading frame, tilted as the IMU's gravity says (roll ``phi = atan2(-g_y, -g_z)``, pitch
        ``theta = asin(g_x)``, ``R = R_y(theta) R_x(phi)``), so the swing sole reaches its planned pose on the
        floor whatever the body's tilt (an upright-pelvis IK puts the foot of a body rolled by ``phi`` at a
        lateral distance ``w`` about ``w phi`` lower: an early touch-down). Blended by
        ``swing_tilt_compensation`` times the leg's swing weight."""
        from biped_envs.robots.leg_ik import leg_ik_batch
        from biped_envs.tasks.walk import yaw_matrices

        if self._swing_weight is not None:
            w = self._swing_weight[k] * self.gains["swing_tilt_compensation"]      # (n, 2)
        else:       # an online pattern: the legs whose foot the pattern lifts (no ramp after the touch-down)
            z = obs[:, self.s_feet][:, [2, 5]]
            w = (z > 0.0) * self.gains["swing_tilt_compensation"]
        rows = np.flatnonzero(w.max(axis=1) > 0.0)
        if rows.size == 0:
            return q
        g = obs[rows][:, self.s_gravity]
        roll = np.arctan2(-g[:, 1], -g[:, 2])
        pitch = np.arcsin(np.clip(g[:, 0], -1.0, 1.0))
        cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
        rot = np.zeros((rows.size, 3, 3))
        rot[:, 0, 0], rot[:, 0, 1], rot[:, 0, 2] = cp, sp * sr, sp * cr
        rot[:, 1, 1], rot[:, 1, 2] = cr, -sr
        rot[:, 2, 0], rot[:, 2, 1], rot[:, 2, 2] = -sp, cp * sr, cp * cr
        out = q.copy()
        origin = np.zeros((rows.size, 3))
        for f, geom in enumerate(self.task.geoms):
            sel = w[rows, f] > 0.0
            if not sel.any():
                continue
            r = rows[sel]
            legs = slice(6 * f, 6 * f + 6)
            pose = (origin[sel], rot[sel])
            foot = (feet[r, f], yaw_matrices(feet_yaw[r, f]))
            try:
                qs = leg_ik_batch(geom, pose, foot)
            except ValueError:          # a row out of reach keeps its upright-pelvis angles; the others do not
                qs = q[r, legs].copy()
                for j in range(r.size):
                    try:
                        qs[j] = leg_ik_batch(geom, (pose[0][j:j + 1], pose[1][j:j + 1]),
                                             (foot[0][j:j + 1], foot[1][j:j + 1]))[0]
                    except ValueError:
                        pass
            out[r, legs] = q[r, legs] + w[r, f][:, None] * (qs - q[r, legs])
        return out

    #: the task-space corrections of :meth:`act_corrected` (a residual policy's inputs, ``residual_space='task'``)
    CORRECTIONS = ("zmp_shift_x", "zmp_shift_y")
    #: metres per unit of each correction for a residual policy (its action in [-1, 1] times this): ZMP shifts up
    #: to 3 cm (HOAP-3's sole reaches 5-6 cm from the ankle, TEO's 12 cm). A shift of the CoM reference was tried
    #: as well and left out: exploration noise on it jerks the pelvis (white noise of 0.4 cm fells HOAP-3 in every
    #: episode within 3 s, while 0.6 cm of ZMP-shift noise changes its falls by 1 of 16)
    correction_scale = (0.03, 0.03)

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        return self.act_corrected(obs, state, episode_start, None)

    def act_corrected(self, obs: np.ndarray, state: Any, episode_start: np.ndarray,
                      correction: np.ndarray | None) -> tuple[np.ndarray, Any]:
        """:meth:`act` with task-space corrections ``correction`` (n, 2) = :data:`CORRECTIONS` in metres (heading
        frame): a ZMP shift made by the ankles (:meth:`ankle_offsets`, added to the DCM feedback's shift; the
        ankle strategy of push recovery). Zero corrections give exactly :meth:`act`'s action."""
        com_shift = self._second_stage(obs, episode_start) if self.gains["second_stage"] else None
        if correction is not None:
            correction = check_correction(correction, obs.shape[0], self.CORRECTIONS)
        tick = None
        if self.gains["dcm_gain"] > 0.0 or self._step_settings is not None or self._tilt:
            tick = self._ticks(obs.shape[0], episode_start)
        vel_correction = None
        if self._step_settings is not None:
            obs, vel_correction = self.adjust_steps(obs, tick, episode_start)
        pelvis, yaw, feet, feet_yaw, q = self.pattern_pose(obs, com_shift)
        if self._tilt:
            q = self.tilt_compensated(obs, tick, q, feet, feet_yaw)
        k = self.gains["deflection_compensation"]
        if k > 0.0:
            qd, qdd = self._rates(q, episode_start)
            q = q + k * self.leg_torques(obs, pelvis, yaw, q, qd, qdd, feet, feet_yaw) / self._leg_kp
        dp = None
        if self.gains["dcm_gain"] > 0.0:
            dp = self.dcm_shift(obs, tick, feet_yaw, vel_correction)
        if correction is not None:
            dp = correction if dp is None else dp + correction
        if dp is not None:
            q = q + self.ankle_offsets(dp, self.support_shares(obs, feet, feet_yaw), feet_yaw)
        if self.gains["velocity_feedforward"] > 0.0:
            q = q + self.gains["velocity_feedforward"] * self._velocity_lead(q, episode_start)
        action = np.broadcast_to(self.hold, (obs.shape[0], self.hold.size)).copy()
        action[:, self.leg_act] = (q - self.mid[self.leg_act]) / self.half[self.leg_act]
        return action, state
