"""External pushes on one body over a batch: seeded random pushes or deterministic schedules.

A push is a constant world-frame force F = J / T on the body's CoM (``xfrc_applied``) for
``duration`` T, i.e. an impulse J. The force is held over whole control steps of length dt; when T is
not a multiple of dt, the last step of the push carries the force scaled by the fraction of that step
inside [t0, t0 + T), so the delivered impulse is exactly J (F dt floor(T/dt) + F (T - dt floor(T/dt))).
Random pushes (:class:`PushSettings`): impulse uniform in ``impulse``, horizontal direction uniform in
``directions`` (deg), the next push an ``interval`` (uniform) after the previous one ends, the first
one an interval after reset. Schedules are ``[t, impulse_x, impulse_y]`` rows, each delivered at the
first control step at or after t. On a sagittal (planar) model the lateral component is dropped.

The generator itself is constant; its per-row arrays are the :class:`PushState` of the batch's
:class:`~biped_envs.tasks.state.EpisodeState`. Each row draws only from its own generator, only when
it is active (a row about to be reset draws nothing), and always in the same order, so pushed
trajectories stay bit-identical on the single-env and vector-env paths.

What a step applied is kept in the state: ``PushState.applied`` (N, 3), the world force (N) on the body
over the control step (zeros when none; the sum over steps of ``applied * dt`` is the delivered impulse),
and ``PushState.active`` (N,), whether a push acts in that step. The core reports them per step as
``info["push_force"]`` and ``info["push_active"]``.

This module is a lower layer of the tasks: it imports nothing from :mod:`biped_envs.tasks`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .validation import check_positive, check_real

#: slack (s) on time comparisons of control steps (times are multiples of dt, up to rounding)
TIME_EPS = 1e-9


@dataclass(frozen=True)
class PushSettings:
    """The ``push`` section of a task config: the push body, random pushes' impulse range (N s), duration
    (s), interval between pushes (s) and direction range (deg, world frame, 0 = +x)."""

    body: str = ""
    impulse: tuple = (1.0, 2.0)
    duration: float = 0.1
    interval: tuple = (2.0, 4.0)
    directions: tuple = (0.0, 360.0)

    def __post_init__(self) -> None:
        for name in ("impulse", "interval", "directions"):
            pair = getattr(self, name)
            if not isinstance(pair, (list, tuple)):
                raise ValueError(f"push {name}={pair!r} must be a [low, high] pair of numbers")
            if len(pair) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair):
                raise ValueError(f"push {name}={pair!r} must be a [low, high] pair of numbers")
            if not all(math.isfinite(v) for v in pair):
                raise ValueError(f"push {name}={list(pair)!r} must be finite")
            if pair[0] > pair[1]:
                raise ValueError(f"push {name}={list(pair)!r} must have low <= high")
        check_real("push impulse low", self.impulse[0], low=0.0)
        check_real("push interval low", self.interval[0], low=0.0, low_open=True)
        check_positive("push duration", self.duration)


@dataclass
class PushState:
    """Per-row push state of N rows. Shapes: (N,), forces (N, 3); the deterministic schedules padded to
    K entries: times (N, K) (``inf`` past ``count``), impulses (N, K, 2)."""

    next: np.ndarray        # time of the next random push (s)
    end: np.ndarray         # end time of the current push (s)
    force: np.ndarray       # world force of the current push (N)
    index: np.ndarray       # next schedule entry
    times: np.ndarray       # schedule times (s)
    impulses: np.ndarray    # schedule impulses (N s, world x, y)
    count: np.ndarray       # schedule entries per row
    applied: np.ndarray     # world force on the body over the current control step (N; zeros when none)
    active: np.ndarray      # a push acts in the current control step

    @classmethod
    def empty(cls, n: int, k: int = 1) -> "PushState":
        """The state of ``n`` rows never pushed, with room for ``k`` schedule entries each."""
        return cls(next=np.full(n, np.inf), end=np.zeros(n), force=np.zeros((n, 3)),
                   index=np.zeros(n, dtype=np.int64), times=np.full((n, k), np.inf), impulses=np.zeros((n, k, 2)),
                   count=np.zeros(n, dtype=np.int64), applied=np.zeros((n, 3)), active=np.zeros(n, dtype=bool))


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


def check_push_impulse(value: Any) -> tuple[float, float]:
    """``push_impulse``: a float (fixed impulse) or a [low, high] pair, N s, 0 <= low <= high."""
    if isinstance(value, (list, tuple, np.ndarray)):
        pair = tuple(value)
        if len(pair) != 2:
            raise ValueError(f"push_impulse={value!r} must be a number or a [low, high] pair")
    else:
        pair = (value, value)
    low = check_real("push_impulse", pair[0], low=0.0)
    high = check_real("push_impulse", pair[1], low=0.0)
    if low > high:
        raise ValueError(f"push_impulse={[low, high]!r} must have low <= high")
    return low, high


class PushGenerator:
    """Pushes on body ``body`` for N rows: ``random`` pushes, or the deterministic ``schedule`` (K, 3);
    ``dt`` is the control period (s); ``sagittal``: the pushes act along x only (a planar model's)."""

    def __init__(self, settings: PushSettings, body: int, random: bool, dt: float,
                 schedule: np.ndarray | None = None, sagittal: bool = False):
        if random and schedule is not None:
            raise ValueError("pushes=True (random pushes) and push_schedule (deterministic pushes) exclude each "
                             "other; pass one of them")
        self.settings = settings
        self.body = body
        self.random = random
        self.dt = float(dt)
        self.schedule = schedule
        self.sagittal = bool(sagittal)
        self.enabled = random or schedule is not None

    def new_state(self, n: int) -> PushState:
        """The push state of ``n`` rows, each with the generator's own schedule (if any)."""
        sched = np.zeros((0, 3)) if self.schedule is None else self.schedule
        state = PushState.empty(n, max(1, len(sched)))
        state.times[:, :len(sched)] = sched[:, 0]
        state.impulses[:, :len(sched)] = sched[:, 1:]
        state.count[:] = len(sched)
        return state

    @staticmethod
    def idle_state(n: int) -> PushState:
        """The push state of ``n`` rows that are never pushed."""
        return PushState.empty(n)

    def set_schedule(self, state: PushState, rows: Any, schedule: Any) -> None:
        """Give ``rows`` (an index or a sequence) their own schedule; it applies from their next reset."""
        if self.schedule is None:
            raise ValueError("set_push_schedule needs a task built with push_schedule (e.g. push_schedule=[])")
        n = state.count.shape[0]
        rows = np.atleast_1d(np.asarray(rows, dtype=np.int64))
        if rows.size and (rows.min() < 0 or rows.max() >= n):
            raise ValueError(f"rows={rows.tolist()} must lie in [0, {n})")
        sched = check_push_schedule(schedule)
        k = len(sched)
        if k > state.times.shape[1]:  # widen the padded table
            extra = k - state.times.shape[1]
            state.times = np.pad(state.times, ((0, 0), (0, extra)), constant_values=np.inf)
            state.impulses = np.pad(state.impulses, ((0, 0), (0, extra), (0, 0)))
        state.times[rows] = np.inf
        state.impulses[rows] = 0.0
        state.times[rows, :k] = sched[:, 0]
        state.impulses[rows, :k] = sched[:, 1:]
        state.count[rows] = k

    def reset_row(self, state: PushState, row: int, rng: np.random.Generator) -> None:
        """Forget row ``row``'s pushes; with random pushes, draw the time of its first one."""
        if self.random:
            lo, hi = self.settings.interval
            state.next[row] = rng.uniform(lo, hi)
        state.end[row] = 0.0
        state.force[row] = 0.0
        state.index[row] = 0
        state.applied[row] = 0.0
        state.active[row] = False

    def apply(self, state: PushState, rngs: list[np.random.Generator], t: np.ndarray, xfrc: np.ndarray,
              active: np.ndarray) -> None:
        """Advance ``state`` to the control step starting at times t, record the force each row gets over it
        (``state.applied``, ``state.active``) and write that force into ``xfrc`` (N, nbody, 6)."""
        if not self.enabled:
            return
        p = self.settings
        if self.random:
            for row in np.flatnonzero((t >= state.next) & active):  # only the rows whose push starts
                rng = rngs[row]
                impulse = rng.uniform(*p.impulse)
                angle = math.radians(rng.uniform(*p.directions))
                state.force[row] = impulse / p.duration * np.array([math.cos(angle), math.sin(angle), 0.0])
                state.end[row] = t[row] + p.duration
                state.next[row] = t[row] + p.duration + rng.uniform(*p.interval)
        else:
            k = state.index
            has = k < state.count
            kk = np.minimum(k, state.times.shape[1] - 1)
            rows = np.arange(k.shape[0])
            start = active & has & (t >= state.times[rows, kk] - TIME_EPS)
            if start.any():
                idx = np.flatnonzero(start)
                state.force[idx, :2] = state.impulses[idx, kk[idx]] / p.duration
                state.force[idx, 2] = 0.0
                state.end[idx] = t[idx] + p.duration
                state.index[idx] += 1
        remaining = state.end - t
        # whole steps carry the full force; the last, partial one the fraction of it inside the push
        fraction = np.where(remaining >= self.dt - TIME_EPS, 1.0, np.clip(remaining / self.dt, 0.0, 1.0))
        fraction = np.where(remaining > TIME_EPS, fraction, 0.0)
        np.multiply(state.force, fraction[:, None], out=state.applied)
        if self.sagittal:
            state.applied[:, 1] = 0.0
        np.greater(fraction, 0.0, out=state.active)
        xfrc[:, self.body, :3] = state.applied
