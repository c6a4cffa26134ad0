"""Support phases of a footstep plan as an explicit, batched state machine.

Phases: ``DOUBLE_SUPPORT`` (initial hold and each transfer before a swing) -> ``SINGLE_LEFT``
(left foot supports, right swings) or ``SINGLE_RIGHT`` -> ``DOUBLE_SUPPORT`` of the next step ...
-> ``FINAL_STANCE`` after the last touch-down (held for ever). A standing plan is in
``FINAL_STANCE`` from the start. Step ``j`` (0-based) is swing step ``j`` of the plan (footstep
``j + 2``); in the final stance the step index equals the number of steps.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_envs.gait.footsteps import LEFT, FootstepPlan
from biped_envs.validation import check_int, check_positive

__all__ = ["DOUBLE_SUPPORT", "SINGLE_LEFT", "SINGLE_RIGHT", "FINAL_STANCE", "PHASE_NAMES",
           "phase_table", "support_phase", "SupportPhaseMachine"]

DOUBLE_SUPPORT, SINGLE_LEFT, SINGLE_RIGHT, FINAL_STANCE = 0, 1, 2, 3
PHASE_NAMES = ("double_support", "single_left", "single_right", "final_stance")

#: Times within this of a boundary count as after it (floating-point sample times).
_EPS = 1e-9


def phase_table(plan: FootstepPlan) -> tuple[NDArray[np.float64], NDArray[np.int8], NDArray[np.int64]]:
    """``(start (S,), phase (S,), step (S,))`` of the plan's phase segments in time order."""
    starts, phases, steps = [], [], []
    for j in range(plan.n_steps):
        i = j + 2
        starts += [0.0 if j == 0 else float(plan.touch_down[i - 1]), float(plan.lift_off[i])]
        support = -int(plan.side[i])
        phases += [DOUBLE_SUPPORT, SINGLE_LEFT if support == LEFT else SINGLE_RIGHT]
        steps += [j, j]
    starts.append(plan.walk_end if plan.n_steps else 0.0)
    phases.append(FINAL_STANCE)
    steps.append(plan.n_steps)
    return np.array(starts), np.array(phases, dtype=np.int8), np.array(steps, dtype=np.int64)


def support_phase(plan: FootstepPlan, t: ArrayLike) -> tuple[NDArray[np.int8], NDArray[np.int64],
                                                            NDArray[np.float64]]:
    """``(phase, step, time_in_phase)`` at times ``t`` (any shape), directly from the table."""
    tt = np.asarray(t, dtype=np.float64)
    start, phase, step = phase_table(plan)
    s = np.searchsorted(start, tt + _EPS, side="right") - 1
    s = np.maximum(s, 0)
    return phase[s], step[s], tt - start[s]


class SupportPhaseMachine:
    """Per-row support-phase state advanced one control period ``T`` per :meth:`advance`.

    State per row: segment, phase, step and ticks in phase. Transition rule: when the ticks in a
    phase reach its duration (``round(duration / T)``), DOUBLE_SUPPORT -> SINGLE_(support side
    of the step), SINGLE_* -> DOUBLE_SUPPORT of the next step, or -> FINAL_STANCE after the last
    step; FINAL_STANCE has no exit. Rows are independent (integer arithmetic, exact).
    """

    def __init__(self, plan: FootstepPlan, T: float, n_rows: int):
        T = check_positive("T", T)
        n_rows = check_int("n_rows", n_rows, low=1)
        start, self._phase_of, self._step_of = phase_table(plan)
        ticks = np.round(start / T).astype(np.int64)
        self._dur = np.append(np.diff(ticks), np.iinfo(np.int64).max)
        self.T = T
        self.segment = np.zeros(n_rows, dtype=np.int64)
        self.ticks = np.zeros(n_rows, dtype=np.int64)
        self.phase = np.empty(n_rows, dtype=np.int8)
        self.step = np.empty(n_rows, dtype=np.int64)
        self._sync()

    def _sync(self) -> None:
        np.take(self._phase_of, self.segment, out=self.phase)
        np.take(self._step_of, self.segment, out=self.step)

    @property
    def time_in_phase(self) -> NDArray[np.float64]:
        return self.ticks * self.T

    def reset(self, rows: ArrayLike | slice = slice(None)) -> None:
        """Put ``rows`` back at the start of the plan."""
        self.segment[rows] = 0
        self.ticks[rows] = 0
        self._sync()

    def advance(self) -> None:
        """One control period for every row."""
        self.ticks += 1
        done = self.ticks >= self._dur[self.segment]
        if done.any():
            self.segment[done] += 1
            self.ticks[done] = 0
            self._sync()
