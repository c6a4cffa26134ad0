"""External pushes on one body over a batch: seeded random pushes or deterministic schedules.

A push is a constant world-frame force F = J / T on the body's CoM (``xfrc_applied``) for
``duration`` T, i.e. an impulse J. Random pushes (``PushSettings``): impulse uniform in
``impulse``, horizontal direction uniform in ``directions`` (deg), the next push an ``interval``
(uniform) after the previous one ends, the first one an interval after reset. Schedules are
``[t, impulse_x, impulse_y]`` rows, each delivered at the first control step at or after t.

Each row draws only from its own generator, only when it is active (a row about to be reset
draws nothing), and always in the same order, so pushed trajectories stay bit-identical on the
single-env and vector-env paths.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .tasks.settings import PushSettings
from .validation import check_real


def check_push_schedule(value: Any, name: str = "push_schedule") -> np.ndarray:
    """A push schedule: a ``[t, impulse_x, impulse_y]`` triple or a sequence of them -> (K, 3) array sorted by t.

    Times are s (>= 0), impulses N s (world frame); everything finite. An empty sequence means no pushes.
    """
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, (list, tuple, np.ndarray)):
        raise TypeError(f"{name}={value!r} must be a [t, impulse_x, impulse_y] triple or a list of them")
    items = list(value)
    if items and not isinstance(items[0], (list, tuple, np.ndarray)):
        items = [items]
    rows = []
    for item in items:
        if not isinstance(item, (list, tuple, np.ndarray)) or len(item) != 3:
            raise ValueError(f"{name}={value!r}: each entry must be a [t, impulse_x, impulse_y] triple, got {item!r}")
        t = check_real(f"{name} time", item[0], low=0.0)
        jx = check_real(f"{name} impulse_x", item[1])
        jy = check_real(f"{name} impulse_y", item[2])
        rows.append((t, jx, jy))
    return np.array(sorted(rows), dtype=np.float64).reshape(-1, 3)


class PushGenerator:
    """Pushes on body ``body`` for N rows: ``random`` pushes, or the deterministic ``schedule`` (K, 3)."""

    def __init__(self, settings: PushSettings, body: int, random: bool, schedule: np.ndarray | None = None):
        if random and schedule is not None:
            raise ValueError("pushes=True (random pushes) and push_schedule (deterministic pushes) exclude each "
                             "other; pass one of them")
        self.settings = settings
        self.body = body
        self.random = random
        self.schedule = schedule
        self.enabled = random or schedule is not None

    def allocate(self, n: int, rngs: list[np.random.Generator]) -> None:
        self._rngs = rngs
        self._next = np.full(n, np.inf)
        self._end = np.zeros(n)
        self._force = np.zeros((n, 3))
        empty = np.zeros((0, 3))
        self._row_schedule = [empty if self.schedule is None else self.schedule for _ in range(n)]
        self._index = np.zeros(n, dtype=np.int64)

    def set_schedule(self, rows: Any, schedule: Any) -> None:
        """Give ``rows`` (an index or a sequence) their own schedule; it applies from their next reset."""
        if self.schedule is None:
            raise ValueError("set_push_schedule needs a task built with push_schedule (e.g. push_schedule=[])")
        n = len(self._row_schedule)
        rows = np.atleast_1d(np.asarray(rows, dtype=np.int64))
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            raise ValueError(f"rows={rows.tolist()} must lie in [0, {n})")
        sched = check_push_schedule(schedule)
        for row in rows:
            self._row_schedule[row] = sched

    def reset_row(self, row: int, rng: np.random.Generator) -> None:
        """Forget row ``row``'s pushes; with random pushes, draw the time of its first one."""
        if self.random:
            lo, hi = self.settings.interval
            self._next[row] = rng.uniform(lo, hi)
        self._end[row] = 0.0
        self._force[row] = 0.0
        self._index[row] = 0

    def apply(self, t: np.ndarray, xfrc: np.ndarray, active: np.ndarray) -> None:
        """Write the push forces of the control step starting at times t into ``xfrc`` (N, nbody, 6)."""
        if not self.enabled:
            return
        p = self.settings
        if self.random:
            for row in np.flatnonzero((t >= self._next) & active):
                rng = self._rngs[row]
                impulse = rng.uniform(*p.impulse)
                angle = math.radians(rng.uniform(*p.directions))
                self._force[row] = impulse / p.duration * np.array([math.cos(angle), math.sin(angle), 0.0])
                self._end[row] = t[row] + p.duration
                self._next[row] = t[row] + p.duration + rng.uniform(*p.interval)
        else:
            for row in np.flatnonzero(active):
                sched = self._row_schedule[row]
                k = self._index[row]
                if k < len(sched) and t[row] >= sched[k, 0] - 1e-9:
                    self._force[row] = np.array([sched[k, 1], sched[k, 2], 0.0]) / p.duration
                    self._end[row] = t[row] + p.duration
                    self._index[row] = k + 1
        pushing = t < self._end - 1e-12
        xfrc[:, self.body, :3] = np.where(pushing[:, None], self._force, 0.0)
