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
``push``           PushState    push times, forces and deterministic schedules, and the force applied
                                over the current control step (:class:`biped_envs.pushes.PushState`)
``reference``      Schedule     the reference set-point schedule (pendulum tasks), else ``None``
``potential``      (N,)         the shaping potential Phi(s) of the row's current state (tasks with
                                potential-based shaping; zeros otherwise)
``feet``           StepCounter  the feet's contact history and each row's count of steps taken (biped
                                standing tasks: ``info["steps_taken"]``; :class:`biped_envs.stepping.StepCounter`),
                                else ``None``
``gait``           JoystickRows the velocity command and the online walking pattern of each row (joystick
                                envs: :class:`biped_envs.tasks.joystick.JoystickRows`), else ``None``
=================  ===========  ==========================================================================

Who writes what:

* ``BatchCore.reset_rows``: ``step[row] = 0``; the task's ``reset_row(row, state)`` writes the row's
  ``reference``, ``push`` and ``prev_action`` / ``prev_ctrl`` entries, drawing from ``rng[row]`` only.
* ``BatchCore.step``: ``Task.apply_pushes`` advances ``push`` (the push generator draws from ``rng`` only
  for active rows whose push starts); after the physics, ``step += 1``; the task's ``reference``,
  ``observe`` and ``evaluate`` only *read* the state; then the core writes ``prev_action`` (the clipped
  action) and ``prev_ctrl`` (the ctrl sent); ``potential`` from ``info["potential"]`` when the task reports
  one (and, after a reset, from ``Task.potential`` of the initial state).
* ``feet``: reset per row by the task's ``reset_row``; advanced once per control step by the task's ``outputs``
  with the step's foot forces (the observation's ``foot_force`` block), the same on every path.
* ``gait``: reset per row by the joystick task's ``reset_row`` (a command drawn from ``rng[row]``); advanced
  once per control step by its ``outputs`` (commands due at the new time, then one pattern tick).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..pushes import PushState
from ..references import Schedule
from ..stepping import StepCounter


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
    feet: StepCounter | None = None
    gait: Any = None

    def __post_init__(self) -> None:
        if self.potential is None:
            self.potential = np.zeros(self.step.shape[0])

    @property
    def num_rows(self) -> int:
        return int(self.step.shape[0])

    @property
    def push_force(self) -> np.ndarray:
        """(N, 3) world force (N) each row's push body gets over the current control step (zeros when none):
        ``push_force[row]`` is the arrow to draw; ``info["push_force"]`` of the step reports the same."""
        return self.push.applied

    @property
    def push_active(self) -> np.ndarray:
        """(N,) whether a push acts on each row in the current control step (``info["push_active"]``)."""
        return self.push.active
