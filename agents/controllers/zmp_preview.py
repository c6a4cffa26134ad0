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
            "second_stage_gain": check_real("second_stage_gain", gains["second_stage_gain"], low=0.0)}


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

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        correction = self._second_stage(obs, episode_start) if self.gains["second_stage"] else None
        q = self.joint_targets(obs, correction)
        action = np.broadcast_to(self.hold, (obs.shape[0], self.hold.size)).copy()
        action[:, self.leg_act] = (q - self.mid[self.leg_act]) / self.half[self.leg_act]
        return action, state
