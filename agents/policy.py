"""The Policy protocol shared by classical controllers and RL agents, and its base classes.

Shaped like stable-baselines3's ``predict(obs, state, episode_start, deterministic) ->
(action, state)``, so an SB3 model and a controller are evaluated by the same code. Every
policy works on batches: ``obs`` is (N, obs_dim) or (obs_dim,) for one env.

Policies by name: :mod:`agents.controllers.registry` (the registered controllers) and
:mod:`agents.registry` (a controller, a training run or a shipped agent).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Policy(Protocol):
    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        ...


class BatchPolicy:
    """Base class: handles the single/batch shapes; subclasses implement :meth:`act` on (N, obs_dim)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        starts = np.ones(batch.shape[0], bool) if episode_start is None else np.atleast_1d(
            np.asarray(episode_start, dtype=bool))
        action, state = self.act(batch, state, starts)
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        raise NotImplementedError


class ZeroPolicy(BatchPolicy):
    """Always the zero action (zero torque, or the joint-range midpoint for servos)."""

    def __init__(self, env: Any):
        self.nu = int(env.unwrapped.task.action_space.shape[0])

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        return np.zeros((obs.shape[0], self.nu)), state
