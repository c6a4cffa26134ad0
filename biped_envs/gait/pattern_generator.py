"""Walking pattern generator (Kajita et al. 2003, ICRA, §4): footstep plan -> ZMP reference ->
CoM (x, y at constant height ``z_c``, preview control of the cart-table model) -> swing-foot
trajectories -> (optional) leg IK -> joint targets.

:class:`WalkingPatternGenerator` ticks a batch of rows (environments), each with its own clock,
all on one plan. Per tick it returns the task-space targets at the row's current time
``t_k = k T`` (CoM, ZMP reference, both feet's sole poses, support phase) and then advances the
preview controller by one period. :meth:`WalkingPatternGenerator.trajectory` precomputes the
whole pattern of one row with the same code.

Default numbers (:data:`HOAP3_GAIT`): the thesis's HOAP-3 walk (§6.4.2: CoG height 0.32 m,
preview time 0.75 s, 8 cm steps); the sole is 0.108 x 0.073 m (HOAP-3 instruction manual, foot
outline; SL-hoap3 ``SL_user.h``) and the sole centres are 0.088 m apart (hips 0.078 m apart,
HOAP-3 manual Table 6.1-2 LEG_LINK1; sole centre 5 mm outboard of the ankle). The 5 ms period is
the thesis's control period choice here; the 2 cm step height is an estimate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from biped_envs.gait.footsteps import FootstepPlan
from biped_envs.gait.phases import SupportPhaseMachine
from biped_envs.gait.preview import PreviewController, PreviewGains, TwoStagePreviewController
from biped_envs.gait.swing import foot_poses
from biped_envs.gait.zmp_reference import sample_zmp_reference
from biped_envs.validation import check_int, check_positive, check_real

__all__ = ["GaitParameters", "HOAP3_GAIT", "GaitTargets", "WalkingPatternGenerator", "IKFunction"]

FloatArray = NDArray[np.float64]

#: ``ik(pelvis_pos (B, 3), pelvis_yaw (B,), feet_pos (B, 2, 3), feet_yaw (B, 2)) -> q (B, J)``.
IKFunction = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]
#: ``multibody_zmp(com, com_vel, com_acc) -> p*``, each ``(2, B)`` (x and y rows).
MultibodyZMP = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


@dataclass(frozen=True)
class GaitParameters:
    """Pattern-generator parameters (see the module docstring for the default numbers).

    T: control period (s). z_c: CoM height (m). preview_time: s (>= T). Qe, Qx, R: preview cost
    weights (Kajita 2003 eq. 8). g: gravity. step_height: swing apex (m). sole_length,
    sole_width: sole rectangle (m), used for validation and plots. max_height: optional reach
    bound on z_c (m).
    """

    T: float = 0.005
    z_c: float = 0.32
    preview_time: float = 0.75
    Qe: float = 1.0
    Qx: float = 0.0
    R: float = 1e-6
    g: float = 9.81
    step_height: float = 0.02
    sole_length: float = 0.108
    sole_width: float = 0.073
    max_height: float | None = None

    def __post_init__(self) -> None:
        check_positive("T", self.T)
        check_positive("z_c", self.z_c)
        check_positive("preview_time", self.preview_time)
        check_real("Qe", self.Qe, low=0.0, low_open=True)
        check_real("Qx", self.Qx, low=0.0)
        check_positive("R", self.R)
        check_positive("g", self.g)
        check_real("step_height", self.step_height, low=0.0)
        check_positive("sole_length", self.sole_length)
        check_positive("sole_width", self.sole_width)

    def gains(self) -> PreviewGains:
        return PreviewGains.design(self.T, self.z_c, self.preview_time, self.g, self.Qe, self.Qx,
                                   self.R, self.max_height)


HOAP3_GAIT = GaitParameters()


@dataclass
class GaitTargets:
    """Targets of one tick, rows first. Arrays are owned by the caller (fresh each tick).

    t (B,); com, com_vel, com_acc (B, 3) (z = z_c, zero z rates); zmp_ref, zmp (B, 2) (the
    reference and the cart-table ZMP ``C x`` of the CoM pattern); feet_pos (B, 2, 3), feet_vel
    (B, 2, 3), feet_yaw (B, 2) (right, left sole centres); pelvis_yaw (B,); phase, step (B,) and
    time_in_phase (B,); joint_targets (B, J) when an IK function is given.
    """

    t: FloatArray
    com: FloatArray
    com_vel: FloatArray
    com_acc: FloatArray
    zmp_ref: FloatArray
    zmp: FloatArray
    feet_pos: FloatArray
    feet_vel: FloatArray
    feet_yaw: FloatArray
    pelvis_yaw: FloatArray
    phase: NDArray[np.int8]
    step: NDArray[np.int64]
    time_in_phase: FloatArray
    joint_targets: FloatArray | None = field(default=None)


class WalkingPatternGenerator:
    """Batched walking pattern generator on one footstep plan.

    Args:
        plan: the footstep plan (its timing sets the phases). params: :class:`GaitParameters`.
        n_envs: number of rows. ik: optional :data:`IKFunction` turning (pelvis pose, foot poses)
            into joint targets; the pelvis pose passed is the CoM position and ``pelvis_yaw``.
        second_stage: add Kajita's second preview stage (needs ``multibody_zmp``).
        multibody_zmp: :data:`MultibodyZMP` of the multibody model for the second stage.
    """

    def __init__(self, plan: FootstepPlan, params: GaitParameters = HOAP3_GAIT, n_envs: int = 1,
                 ik: IKFunction | None = None, second_stage: bool = False,
                 multibody_zmp: MultibodyZMP | None = None):
        self.plan = plan
        self.params = params
        self.n_envs = check_int("n_envs", n_envs, low=1)
        self.ik = ik
        self.gains = params.gains()
        n = self.gains.n_preview
        if params.preview_time > plan.initial_hold + 1e-9:
            raise ValueError(f"plan.initial_hold={plan.initial_hold!r} must be >= preview_time="
                             f"{params.preview_time!r}: the preview controller must start at rest")
        self.n_ticks = int(round(plan.duration / params.T)) + 1
        _, ref = sample_zmp_reference(plan, params.T, pad=2 * n + 1)
        self._ref_t = np.ascontiguousarray(ref.T)            # (2, n_samples)
        # The controllers run relative to the first ZMP sample: the law is not translation invariant when the
        # preview sum is truncated (Gx[0] + sum Gp != 0), so a pattern resting away from the origin would get a
        # kick in its first samples; relative to its rest point it starts exactly at rest (u = 0).
        self._origin = self._ref_t[:, :1].copy()            # (2, 1)
        self._ref_rel = self._ref_t - self._origin
        # the feet do not depend on the CoM: sampled once on the tick grid
        self._feet_pos, self._feet_vel, self._feet_yaw = foot_poses(
            plan, np.arange(self.n_ticks) * params.T, params.step_height)
        d = self._feet_yaw[:, 1] - self._feet_yaw[:, 0]
        self._pelvis_yaw = self._feet_yaw[:, 0] + 0.5 * np.arctan2(np.sin(d), np.cos(d))
        self._last = self._ref_t.shape[1] - 1
        # the per-tick samples in one table, so that a tick gathers its rows once:
        # feet_pos (6), feet_vel (6), feet_yaw (2), pelvis_yaw (1), zmp_ref (2)
        self._table = np.concatenate([self._feet_pos.reshape(-1, 6), self._feet_vel.reshape(-1, 6),
                                      self._feet_yaw, self._pelvis_yaw[:, None],
                                      self._ref_t[:, :self.n_ticks].T], axis=1)
        # the reference followed by N + 1 copies of its last sample: the window of rows starting at sample
        # m <= last is windows[:, m] = ref[min(m + j, last)], j = 0 .. N (a view, no copy)
        ext = np.concatenate([self._ref_rel, np.repeat(self._ref_rel[:, -1:], n + 1, axis=1)], axis=1)
        self._windows = np.lib.stride_tricks.sliding_window_view(ext, n + 1, axis=1)
        self._ahead = 0
        if second_stage:
            if multibody_zmp is None:
                raise ValueError("second_stage=True needs multibody_zmp(com, com_vel, com_acc)")
            origin = self._origin

            def relative_zmp(c: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
                return multibody_zmp(c + origin, v, a) - origin
            self.controller: PreviewController | TwoStagePreviewController = \
                TwoStagePreviewController(self.gains, (2, self.n_envs), relative_zmp)
            self._multibody_zmp = multibody_zmp
            self._ahead = n
        else:
            self.controller = PreviewController(self.gains, (2, self.n_envs))
        self.phases = SupportPhaseMachine(plan, params.T, self.n_envs)
        self.k = np.zeros(self.n_envs, dtype=np.int64)
        self.reset()

    def reset(self, rows: NDArray[np.int64] | slice | None = None) -> None:
        """Restart ``rows`` (default all) at ``t = 0``, CoM at rest above the initial ZMP."""
        sel = slice(None) if rows is None else rows
        self.k[sel] = 0
        p0 = np.broadcast_to(self._ref_rel[:, 0][:, None], (2, self.n_envs))
        if isinstance(self.controller, TwoStagePreviewController):
            self.controller.reset(p0, (slice(None), sel), p0[:, sel])
        else:
            self.controller.reset((slice(None), sel), p0[:, sel])
        self.phases.reset(sel)

    def _com_arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(CoM, its velocity and acceleration, cart-table ZMP), each (2, n_envs), in world coordinates."""
        c = self.controller
        o = self._origin
        if isinstance(c, TwoStagePreviewController):
            return c.com + o, c.com_vel, c.com_acc, c.zmp + o
        x = c.state
        return x[..., 0] + o, x[..., 1], x[..., 2], c.zmp + o

    def tick(self) -> GaitTargets:
        """Targets at every row's current time, then advance every row by one period.

        The arrays are the same numbers as :meth:`trajectory`'s samples, gathered with few NumPy calls (at
        small batches a tick is NumPy's per-call overhead): the CoM block in one (3, B, 3) array, the foot,
        pelvis and ZMP-reference samples from one per-tick table (so ``feet_pos`` and the like are views of
        one fresh array)."""
        p = self.params
        t = self.k * p.T
        b = self.n_envs
        c = self.controller
        kin = np.zeros((3, b, 3))                          # com, com_vel, com_acc
        if isinstance(c, TwoStagePreviewController):
            pos, vel, acc, zmp = self._com_arrays()
            kin[0, :, :2] = pos.T
            kin[1, :, :2] = vel.T
            kin[2, :, :2] = acc.T
        else:
            kin[:, :, :2] = c.state.transpose(2, 1, 0)
            kin[0, :, :2] += self._origin.T
            zmp = c.zmp + self._origin
        kin[0, :, 2] = p.z_c
        row = self._table[np.minimum(self.k, self.n_ticks - 1)]
        feet_pos = row[:, 0:6].reshape(b, 2, 3)
        feet_yaw = row[:, 12:14]
        pelvis_yaw = row[:, 14]
        phases = self.phases
        out = GaitTargets(t=t, com=kin[0], com_vel=kin[1], com_acc=kin[2], zmp_ref=row[:, 15:17],
                          zmp=zmp.T.copy(), feet_pos=feet_pos, feet_vel=row[:, 6:12].reshape(b, 2, 3),
                          feet_yaw=feet_yaw, pelvis_yaw=pelvis_yaw, phase=phases.phase.copy(),
                          step=phases.step.copy(), time_in_phase=phases.time_in_phase)
        if self.ik is not None:
            out.joint_targets = self.ik(kin[0], pelvis_yaw, feet_pos, feet_yaw)
        self._advance()
        return out

    def _advance(self) -> None:
        start = np.minimum(self.k + self._ahead, self._last)
        c = self.controller
        if isinstance(c, TwoStagePreviewController):
            c.step(self._windows[:, start])
        else:
            c.window[...] = self._windows[:, start]
            c.step(None)
        self.k += 1
        self.phases.advance()

    def trajectory(self) -> dict[str, FloatArray]:
        """The whole pattern of one row (a fresh single-row generator on the same plan).

        Returns arrays over ``n_ticks`` samples: ``t``, ``com``, ``com_vel``, ``com_acc`` (n, 3),
        ``zmp_ref``, ``zmp`` (n, 2), ``feet_pos``, ``feet_vel`` (n, 2, 3), ``feet_yaw`` (n, 2),
        ``pelvis_yaw``, ``phase``, ``step``, and ``joint_targets`` (the IK applied to all samples
        at once) if an IK function is set. Equal to the rows of :meth:`tick` sample by sample.
        """
        two = isinstance(self.controller, TwoStagePreviewController)
        gen = WalkingPatternGenerator(self.plan, self.params, 1, self.ik, two,
                                      self._multibody_zmp if two else None)
        n = self.n_ticks
        cx = np.empty((4, n, 2))           # com, com_vel, com_acc, zmp
        phase = np.empty(n, dtype=np.int8)
        step = np.empty(n, dtype=np.int64)
        for k in range(n):                 # the loop of tick() without its per-tick outputs
            for j, arr in enumerate(gen._com_arrays()):
                cx[j, k] = arr[:, 0]
            phase[k] = gen.phases.phase[0]
            step[k] = gen.phases.step[0]
            gen._advance()
        z = np.zeros((3, n, 3))
        z[:, :, :2] = cx[:3]
        z[0, :, 2] = self.params.z_c
        res = {"t": np.arange(n) * self.params.T, "com": z[0], "com_vel": z[1], "com_acc": z[2],
               "zmp_ref": self._ref_t[:, :n].T.copy(), "zmp": cx[3], "feet_pos": self._feet_pos,
               "feet_vel": self._feet_vel, "feet_yaw": self._feet_yaw,
               "pelvis_yaw": self._pelvis_yaw, "phase": phase, "step": step}
        if self.ik is not None:
            res["joint_targets"] = self.ik(res["com"], self._pelvis_yaw, self._feet_pos, self._feet_yaw)
        return res
