"""DCM step adjustment on a footstep plan: per-row footstep offsets, re-planned every tick from the measured
divergent component of motion (DCM), and the pattern's response to them.

Theory (linear inverted pendulum, LIPM; Englsberger et al. 2015, IEEE T-RO, "Three-dimensional bipedal walking
control based on divergent component of motion"; Khadiv et al. 2016, Humanoids, "Step timing adjustment: a step
toward generating robust gaits"): the DCM ``xi = c + c_dot / omega``, ``omega = sqrt(g / z_c)``, obeys
``xi_dot = omega (xi - p)``. With the ZMP ``p`` held on the stance foot, an error ``e`` of the DCM against its
reference at a time ``t_rem`` before touch-down grows to ``e exp(omega t_rem)`` at touch-down. Placing the
swing foot (and every later footstep) ``e exp(omega t_rem)`` further keeps the DCM's offset to the new stance
foot nominal, so the walk continues from the new footstep as planned (Englsberger 2015 §IV; Khadiv 2016 eq. 9).
The reference DCM itself moves with the shifted footsteps by ``exp(-omega t_rem)`` of the shift, so the update

    delta_i += gain * e * min(exp(omega t_rem), max_growth),    i, i+1, ... (the swing footstep and later)

re-evaluated every tick against the already adjusted reference is dead-beat for a LIPM at ``gain = 1`` and
converges at ``gain < 1``; ``max_growth`` bounds it where a position-servoed robot does not diverge like the
LIPM (its stiff legs hold the CoM over the stance foot until the foot tips).

The landing point is kept inside :class:`StepLimits` in the stance foot's frame (reach forward and back, a
minimum lateral distance so the legs never cross, a maximum one). Footstep offsets change only during single
support, and not in the last ``freeze`` fraction of the swing (the foot must not jerk sideways at touch-down).

Pattern response (superposition): the ZMP reference is linear in the footstep positions
(:mod:`biped_envs.gait.zmp_reference`), the swing trajectory is linear in its end points
(:mod:`biped_envs.gait.swing`), and the preview control law (Kajita et al. 2003) is linear in the reference.
So the adjusted pattern is the nominal one plus the pattern of the offsets alone: a second
:class:`~biped_envs.gait.preview.PreviewController`, started at rest at zero, tracking the ZMP reference of the
offsets gives the CoM correction, and the swing foot's offset moves from where it is to the (possibly new)
landing offset over the swing's remaining minimum-jerk progress::

    e <- e + (delta_i - e) (s(tau_k) - s(tau_{k-1})) / (1 - s(tau_{k-1}))

which equals the nominal interpolation ``delta_{i-2} + s (delta_i - delta_{i-2})`` while ``delta_i`` stays put
and lands exactly on ``delta_i``. Zero offsets give exactly zero corrections: the nominal pattern, bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_envs.gait.footsteps import LEFT, RIGHT, FootstepPlan
from biped_envs.gait.phases import FINAL_STANCE, support_phase
from biped_envs.gait.preview import PreviewController, PreviewGains
from biped_envs.gait.profiles import min_jerk
from biped_envs.gait.zmp_reference import zmp_reference
from biped_envs.validation import check_int, check_positive, check_real

__all__ = ["StepLimits", "StepAdjustment", "StepAdjuster", "clip_landing"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StepLimits:
    """Where a swing foot may land, in the stance foot's frame (x along the stance sole, y towards the swing
    foot's side), sole centre to sole centre (m).

    max_forward, max_backward: reach along the sole (both > 0). min_width: the smallest lateral distance (the
    legs never cross, the soles never overlap: at least the sole width plus a clearance). max_width: the
    largest lateral distance (the hip's reach sideways).
    """

    max_forward: float
    max_backward: float
    min_width: float
    max_width: float

    def __post_init__(self) -> None:
        check_positive("step_max_forward", self.max_forward)
        check_positive("step_max_backward", self.max_backward)
        check_positive("step_min_width", self.min_width)
        check_real("step_max_width", self.max_width, low=self.min_width, low_open=True)


@dataclass(frozen=True)
class StepAdjustment:
    """Gains of the step-adjustment law (module docstring).

    gain: fraction of the predicted touch-down DCM error placed per tick (0, 1]. max_growth: cap on
    ``exp(omega t_rem)`` (>= 1). deadband: DCM errors below this norm (m) are not acted on (tracking noise of
    an unpushed walk). freeze: the swing's last fraction of phase in which the landing point stays put [0, 0.95].
    """

    gain: float = 1.0
    max_growth: float = 3.0
    deadband: float = 0.005
    freeze: float = 0.25

    def __post_init__(self) -> None:
        check_real("step_gain", self.gain, low=0.0, low_open=True, high=1.0)
        check_real("step_max_growth", self.max_growth, low=1.0)
        check_real("step_deadband", self.deadband, low=0.0)
        check_real("step_freeze", self.freeze, low=0.0, high=0.95)


def clip_landing(landing: FloatArray, stance: FloatArray, stance_yaw: FloatArray, swing_side: FloatArray,
                 limits: StepLimits) -> FloatArray:
    """Landing points (n, 2) clipped into ``limits`` around the stance feet (n, 2) with yaw (n,), for swing feet
    on ``swing_side`` (n,) (+1 left of the stance foot, -1 right)."""
    c, s = np.cos(stance_yaw), np.sin(stance_yaw)
    d = landing - stance
    x = c * d[:, 0] + s * d[:, 1]
    y = (-s * d[:, 0] + c * d[:, 1]) * swing_side
    x = np.clip(x, -limits.max_backward, limits.max_forward)
    y = np.clip(y, limits.min_width, limits.max_width) * swing_side
    return stance + np.stack([c * x - s * y, s * x + c * y], axis=1)


class StepAdjuster:
    """Per-row footstep offsets on one nominal plan, their update from the measured DCM error and the pattern's
    response (module docstring). Ticks are the plan's samples ``t_k = k T``; rows are independent.

    Args:
        plan: the nominal plan (its positions are the ZMP rest points). gains: the pattern's preview gains (the
            same as the nominal pattern's: the superposition is exact). n_rows: rows. limits, law: see
            :class:`StepLimits` and :class:`StepAdjustment`.
    """

    def __init__(self, plan: FootstepPlan, gains: PreviewGains, n_rows: int, limits: StepLimits,
                 law: StepAdjustment = StepAdjustment()):
        self.plan = plan
        self.gains = gains
        self.n_rows = check_int("n_rows", n_rows, low=1)
        self.limits = limits
        self.law = law
        self.omega = math.sqrt(gains.g / gains.z_c)
        T = gains.T
        self.n_ticks = int(round(plan.duration / T)) + 1
        self._n_window = gains.n_preview + 1
        t = np.arange(self.n_ticks) * T
        phase, step, _ = support_phase(plan, t)
        k_total = plan.positions.shape[0]
        swing = np.where(phase == FINAL_STANCE, -1, step + 2)
        in_swing = (swing >= 2) & (t + 1e-9 >= plan.lift_off[np.maximum(swing, 0)])
        self._swing = np.where(in_swing, swing, -1)                    # footstep being swung at tick k, or -1
        tau = np.where(in_swing, (t - plan.lift_off[np.maximum(swing, 0)]) / plan.single_support, 0.0)
        self._tau = np.clip(tau, 0.0, 1.0)
        self._s = min_jerk(self._tau)[0]
        self._t_rem = np.where(in_swing, plan.touch_down[np.maximum(swing, 0)] - t, 0.0)
        self._foot = np.where(plan.side == RIGHT, 0, 1)               # foot axis of each footstep
        # the footstep each foot rests on at tick k (its latest touch-down; the stance pair at first)
        self._rest = np.empty((self.n_ticks, 2), dtype=np.int64)
        for f, sd in enumerate((RIGHT, LEFT)):
            ids = np.flatnonzero(plan.side == sd)
            landed = np.searchsorted(plan.touch_down[ids[1:]], t + 1e-9, side="right")
            self._rest[:, f] = ids[landed]
        self.offsets = np.zeros((self.n_rows, k_total, 2))       # planned footstep offsets (the feet's targets)
        self.committed = np.zeros((self.n_rows, k_total, 2))     # offsets the pattern's CoM follows
        self.feet_offset = np.zeros((self.n_rows, 2, 2))
        self.corrector = PreviewController(gains, (2, self.n_rows))
        self._active = np.zeros(self.n_rows, dtype=bool)               # rows with a non-zero offset

    def reset(self, rows: NDArray[np.int64] | slice = slice(None)) -> None:
        """Rows back to the nominal plan (zero offsets, corrector at rest at zero)."""
        self.offsets[rows] = 0.0
        self.committed[rows] = 0.0
        self.feet_offset[rows] = 0.0
        self.corrector.reset((slice(None), rows), 0.0)
        self._active[rows] = False

    def corrections(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(com (n, 2), com_vel (n, 2), zmp (n, 2))``: the CoM correction, its rate and its cart-table ZMP at
        the current tick (world frame, fresh arrays)."""
        st = self.corrector.state
        return st[..., 0].T.copy(), st[..., 1].T.copy(), self.corrector.zmp.T.copy()

    def update(self, k: NDArray[np.int64], dcm_error: FloatArray) -> None:
        """Re-plan the footsteps of rows at ticks ``k`` (n,) from their DCM errors (n, 2; world, m) against the
        committed pattern: the swing footstep and every later one are placed at the stance foot's offset plus the
        law's shift, the landing point clipped to the limits; at the freeze the offsets are committed."""
        law = self.law
        k = np.minimum(k, self.n_ticks - 1)
        swing = self._swing[k]
        moving = (swing >= 2) & (self._tau[k] < 1.0 - law.freeze)
        norm = np.sqrt(dcm_error[:, 0] ** 2 + dcm_error[:, 1] ** 2)
        shrink = np.where(norm > law.deadband, 1.0 - law.deadband / np.maximum(norm, 1e-12), 0.0)
        growth = np.minimum(np.exp(self.omega * self._t_rem[k]), law.max_growth)
        shift = (law.gain * growth * shrink)[:, None] * dcm_error
        plan = self.plan
        for r in np.flatnonzero(moving):
            i = swing[r]
            off = self.offsets[r]
            stance = plan.positions[i - 1] + off[i - 1]
            landing = plan.positions[i] + off[i - 1] + shift[r]
            landing = clip_landing(landing[None], stance[None], plan.yaw[i - 1:i], plan.side[i:i + 1].astype(float),
                                   self.limits)[0]
            off[i:] = landing - plan.positions[i]
            self._active[r] |= bool(np.any(off[i] != 0.0))
        # the freeze: the landing point is final, the pattern (the corrector's reference) takes it
        for r in np.flatnonzero((swing >= 2) & ~moving & self._active):
            i = swing[r]
            self.committed[r, i:] = self.offsets[r, i:]

    def tick(self, k: NDArray[np.int64]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Corrections at ticks ``k`` (n,), then advance the corrector and the swing offsets by one period.

        Returns world-frame ``(com (n, 2), com_vel (n, 2), zmp_ref (n, 2), feet (n, 2, 2))``: the CoM
        correction and its rate, the ZMP reference's offset and both soles' offsets (right, left)."""
        k = np.minimum(k, self.n_ticks - 1)
        com, vel, _ = self.corrections()
        zmp_ref = np.zeros((self.n_rows, 2))
        window = np.zeros((2, self.n_rows, self._n_window))
        T = self.gains.T
        for r in np.flatnonzero(self._active):
            shifted = dataclasses.replace(self.plan, positions=self.committed[r])
            p, _ = zmp_reference(shifted, (k[r] + np.arange(self._n_window)) * T)
            window[:, r] = p.T
            zmp_ref[r] = p[0]
        # the swing foot's offset: towards the landing offset over the remaining min-jerk progress; a resting
        # foot sits on its footstep's offset
        swing = self._swing[k]
        for r in np.flatnonzero(self._active):
            i = swing[r]
            for f in range(2):
                if i >= 2 and self._foot[i] == f:
                    s_now = self._s[k[r]]
                    s_prev = self._s[k[r] - 1] if k[r] > 0 and self._swing[k[r] - 1] == i else 0.0
                    e = self.feet_offset[r, f]
                    self.feet_offset[r, f] = e + (self.offsets[r, i] - e) * ((s_now - s_prev) / (1.0 - s_prev))
                else:
                    self.feet_offset[r, f] = self.offsets[r, self._rest[k[r], f]]
        feet = self.feet_offset.copy()
        self.corrector.step(window)
        return com, vel, zmp_ref, feet
