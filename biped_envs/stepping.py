"""Counting steps from the feet's normal forces: a touch-down of a foot after it has left the floor.

A foot is *airborne* once its normal force has stayed below ``lift_fraction`` of the robot's weight for at least
``min_air_ticks`` consecutive control steps, and it *touches down* at the first control step at which an airborne
foot's normal force reaches ``touch_fraction`` of the weight (``touch_fraction > lift_fraction``: the hysteresis
keeps a foot that only unloads, or chatters on its edge, from counting). Every touch-down is one step.

The counter reads the per-foot normal force divided by the weight m g, which is TEOBalance's observation block
``foot_force`` (``obs[:, task.obs_layout["foot_force"]]``); any (N, F) array of normal forces over the weight does.
Per row and foot it keeps only the airborne flag and the length of the current low-force run, so it runs on a
batch of any size and rows are reset independently.

``info["steps_taken"]`` of TEOBalance is meant to be this count: the task would keep one :class:`StepCounter`
per batch, call :meth:`StepCounter.reset` for the rows it resets (``reset_row``) and
:meth:`StepCounter.update` with the step's ``fz / weight`` in ``evaluate`` (or the kernel path's outputs).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .validation import check_int, check_real

__all__ = ["StepCounter", "count_steps"]


class StepCounter:
    """Touch-downs of airborne feet (module docstring) over a batch of ``n`` rows and ``feet`` feet."""

    def __init__(self, n: int, feet: int = 2, lift_fraction: float = 0.02, touch_fraction: float = 0.10,
                 min_air_ticks: int = 2):
        self.n = check_int("n", n, low=1)
        self.feet = check_int("feet", feet, low=1)
        self.lift = check_real("lift_fraction", lift_fraction, low=0.0)
        self.touch = check_real("touch_fraction", touch_fraction, low=0.0)
        if self.touch <= self.lift:
            raise ValueError(f"touch_fraction={touch_fraction!r} must exceed lift_fraction={lift_fraction!r}")
        self.min_air = check_int("min_air_ticks", min_air_ticks, low=1)
        self.airborne = np.zeros((self.n, self.feet), dtype=bool)
        self.low_run = np.zeros((self.n, self.feet), dtype=np.int64)
        self.steps = np.zeros(self.n, dtype=np.int64)

    def reset(self, rows: ArrayLike | None = None) -> None:
        """Forget the feet's history and the count of ``rows`` (an index, a sequence, a bool mask; None: all)."""
        sel = slice(None) if rows is None else rows
        self.airborne[sel] = False
        self.low_run[sel] = 0
        self.steps[sel] = 0

    def update(self, foot_force: ArrayLike) -> NDArray[np.int64]:
        """Advance one control step with ``foot_force`` (N, F) (normal force / weight); returns the (N,) step
        counts so far (a copy)."""
        f = np.asarray(foot_force, dtype=np.float64)
        if f.shape != (self.n, self.feet):
            raise ValueError(f"foot_force has shape {f.shape}; expected ({self.n}, {self.feet})")
        landed = self.airborne & (f >= self.touch)
        self.steps += landed.sum(axis=1)
        self.airborne &= ~landed
        self.low_run = np.where(f < self.lift, self.low_run + 1, 0)
        self.airborne |= self.low_run >= self.min_air
        return self.steps.copy()


def count_steps(foot_force: ArrayLike, **kwargs: float) -> NDArray[np.int64]:
    """Step counts (N,) of a whole history ``foot_force`` (T, N, F) (or (T, F) for one row: a scalar array),
    by :class:`StepCounter` with ``kwargs``."""
    f = np.asarray(foot_force, dtype=np.float64)
    single = f.ndim == 2
    f = f[:, None] if single else f
    counter = StepCounter(f.shape[1], f.shape[2], **kwargs)
    for row in f:
        counter.update(row)
    return counter.steps[0] if single else counter.steps.copy()
