"""Per-row episode state of a batch: every array that changes during an episode, in one place.

A task's *settings* (model, config, weights) never change while it runs; everything that does is an
:class:`EpisodeState` owned by the :class:`~biped_envs.core.BatchCore` (like MuJoCo Playground's
``State.info``), one entry per row of the batch:

=================  ===========  ==========================================================================
field              shape        meaning
=================  ===========  ==========================================================================
``step``           (N,) int     control steps since the row's reset (time = step * dt)
``rng``            N Generators the row's own random stream (seeded by the env's ``reset(seed=...)``)
``prev_action``    (N, nu)      the action of the previous control step (its value at reset: the action
                                that holds the task's nominal pose)
``prev_ctrl``      (N, nu)      the MuJoCo ``ctrl`` of the previous control step (the rate limit on servo
                                targets reads it)
``push``           PushState    push times, forces and deterministic schedules (:mod:`biped_envs.pushes`)
``reference``      Schedule     the reference set-point schedule (pendulum tasks), else ``None``
``potential``      (N,)         the shaping potential Phi(s) of the row's current state (tasks with
                                potential-based shaping; zeros otherwise)
=================  ===========  ==========================================================================

Who writes what:

* ``BatchCore.reset_rows``: ``step[row] = 0``; the task's ``reset_row(row, state)`` writes the row's
  ``reference``, ``push`` and ``prev_action`` / ``prev_ctrl`` entries, drawing from ``rng[row]`` only.
* ``BatchCore.step``: ``Task.apply_pushes`` advances ``push`` (the push generator draws from ``rng`` only
  for active rows whose push starts); after the physics, ``step += 1``; the task's ``reference``,
  ``observe`` and ``evaluate`` only *read* the state; then the core writes ``prev_action`` (the clipped
  action) and ``prev_ctrl`` (the ctrl sent); ``potential`` from ``info["potential"]`` when the task reports
  one (and, after a reset, from ``Task.potential`` of the initial state).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..references import Schedule


@dataclass
class PushState:
    """Per-row push state (see :mod:`biped_envs.pushes`). Shapes: (N,), force (N, 3); the
    deterministic schedules padded to K entries: times (N, K) (``inf`` past ``count``), impulses (N, K, 2)."""

    next: np.ndarray        # time of the next random push (s)
    end: np.ndarray         # end time of the current push (s)
    force: np.ndarray       # world force of the current push (N)
    index: np.ndarray       # next schedule entry
    times: np.ndarray       # schedule times (s)
    impulses: np.ndarray    # schedule impulses (N s, world x, y)
    count: np.ndarray       # schedule entries per row


@dataclass
class EpisodeState:
    """Per-row episode state of a batch of N rows (module docstring)."""

    step: np.ndarray
    rng: list[np.random.Generator]
    prev_action: np.ndarray
    prev_ctrl: np.ndarray
    push: PushState
    reference: Schedule | None = None
    potential: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.potential is None:
            self.potential = np.zeros(self.step.shape[0])

    @property
    def num_rows(self) -> int:
        return int(self.step.shape[0])
