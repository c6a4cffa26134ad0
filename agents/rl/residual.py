"""Residual RL: the learned action corrects a classical controller's (Johannink et al. 2019, ICRA,
"Residual Reinforcement Learning for Robot Control", eq. 1, u = pi_base(s) + pi_theta(s)).

Two residual spaces (run config key ``residual_space``):

* ``action`` (default): ``action = clip(base(obs) + residual_scale * residual, -1, 1)`` in the env's
  normalized action space. Any registered controller (:data:`agents.controllers.registry.CONTROLLERS`) can be the base.
* ``task``: the residual enters the base controller's own task-space inputs, ``action =
  base.act_corrected(obs, residual_scale * correction_scale * residual)``, e.g. ``zmp-preview``'s ZMP
  shift made by the ankles (metres; :attr:`ZMPPreviewPolicy.CORRECTIONS`).
  The residual policy then acts in a low-dimensional space of physical units instead of 28 servo
  targets (the feedback a push needs, e.g. a capture-point law, is a few gains there; Johannink et al.
  2019 learn their residual on the controller's Cartesian command as well).

In both, a zero residual reproduces the base controller exactly (tested bitwise). The base's
recurrent state (e.g. the PID integrator, zmp-preview's pattern tick) lives in the wrapper, one row
per vector row, and is reset with the row (``episode_start``), so rows stay independent.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorWrapper

from ..controllers.registry import make_controller


def combine(base_action: np.ndarray, residual: np.ndarray, scale: float) -> np.ndarray:
    """``clip(base + scale * residual, -1, 1)`` as float32 (the env's action dtype)."""
    out = np.asarray(base_action, dtype=np.float64) + float(scale) * np.asarray(residual, dtype=np.float64)
    return np.clip(out, -1.0, 1.0).astype(np.float32)


def check_scale(scale: Any) -> float:
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not np.isfinite(scale) or scale < 0:
        raise ValueError(f"residual_scale={scale!r} must be a finite number >= 0")
    return float(scale)


RESIDUAL_SPACES = ("action", "task")


def check_space(space: Any, base_name: str | None = None, base: Any = None) -> str:
    """``space`` checked against :data:`RESIDUAL_SPACES`; ``task`` needs a base with ``act_corrected``."""
    if space not in RESIDUAL_SPACES:
        raise ValueError(f"residual_space={space!r} is not allowed; choose one of {', '.join(RESIDUAL_SPACES)}")
    if space == "task" and base is not None and not hasattr(base, "act_corrected"):
        raise ValueError(f"residual_space='task' needs a base controller with task-space corrections; "
                         f"{base_name!r} has none (use residual_space='action', or the base zmp-preview)")
    return str(space)


class ResidualBase:
    """A base controller and the way a residual enters it (module docstring): ``act(obs, state, starts,
    residual) -> (action, state)`` on a batch, ``size`` the residual's dimension (None: the env's action)."""

    def __init__(self, base: Any, scale: float, space: str = "action", base_name: str | None = None):
        self.base = base
        self.scale = check_scale(scale)
        self.space = check_space(space, base_name, base)
        self.correction_scale = (np.asarray(base.correction_scale, dtype=np.float64) if self.space == "task"
                                 else None)

    @property
    def size(self) -> int | None:
        return None if self.correction_scale is None else int(self.correction_scale.size)

    def act(self, obs: np.ndarray, state: Any, starts: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, Any]:
        if self.correction_scale is None:
            base_action, state = self.base.predict(obs, state, starts, deterministic=True)
            return combine(base_action, residual, self.scale), state
        correction = self.scale * self.correction_scale * np.asarray(residual, dtype=np.float64)
        action, state = self.base.act_corrected(np.asarray(obs, dtype=np.float64), state,
                                                np.asarray(starts, dtype=bool), correction)
        return np.clip(action, -1.0, 1.0).astype(np.float32), state


class ResidualVectorEnv(VectorWrapper):
    """A vector env whose action is the residual added to ``base``'s action (module docstring)."""

    def __init__(self, env: gym.vector.VectorEnv, base: str, scale: float, base_kwargs: dict | None = None,
                 space: str = "action"):
        super().__init__(env)
        self.base_name = base
        self.base_kwargs = dict(base_kwargs or {})
        self.scale = check_scale(scale)
        self.base = make_controller(base, env, **self.base_kwargs)
        self.residual = ResidualBase(self.base, self.scale, space, base)
        if self.residual.size is not None:
            self.single_action_space = gym.spaces.Box(-1.0, 1.0, (self.residual.size,), np.float32)
            self.action_space = gym.vector.utils.batch_space(self.single_action_space, env.num_envs)
        self._mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        n = env.num_envs
        self._obs: np.ndarray | None = None
        self._state: Any = None
        self._starts = np.ones(n, dtype=bool)
        self._pending = np.zeros(n, dtype=bool)

    def reset(self, *, seed: Any = None, options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        rows = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            rows = np.asarray(options["reset_mask"], dtype=bool)
        self._obs = obs
        self._starts = self._starts | rows
        self._pending = self._pending & ~rows
        return obs, info

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError("ResidualVectorEnv.step called before reset")
        action, self._state = self.residual.act(self._obs, self._state, self._starts, actions)
        obs, reward, terminated, truncated, info = self.env.step(action)
        done = terminated | truncated
        if self._mode == AutoresetMode.SAME_STEP:
            self._starts = done.copy()           # ended rows were reset within this call
        else:
            self._starts = self._pending.copy()  # rows reset by this call (they ended on the last one)
            self._pending = done.copy()
        self._obs = obs
        return obs, reward, terminated, truncated, info
