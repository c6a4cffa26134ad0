"""Residual RL: the learned action corrects a classical controller's (Johannink et al. 2019, ICRA,
"Residual Reinforcement Learning for Robot Control", eq. 1, u = pi_base(s) + pi_theta(s)).

Here ``action = clip(base(obs) + residual_scale * residual, -1, 1)`` in the env's normalized action
space, so a zero residual reproduces the base controller exactly. The base controller is any
registered policy (:data:`agents.policy.POLICIES`); its recurrent state (e.g. the PID integrator)
lives in the wrapper, one row per vector row, and is reset with the row (``episode_start``), so
rows stay independent.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorWrapper


def combine(base_action: np.ndarray, residual: np.ndarray, scale: float) -> np.ndarray:
    """``clip(base + scale * residual, -1, 1)`` as float32 (the env's action dtype)."""
    out = np.asarray(base_action, dtype=np.float64) + float(scale) * np.asarray(residual, dtype=np.float64)
    return np.clip(out, -1.0, 1.0).astype(np.float32)


def check_scale(scale: Any) -> float:
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not np.isfinite(scale) or scale < 0:
        raise ValueError(f"residual_scale={scale!r} must be a finite number >= 0")
    return float(scale)


class ResidualVectorEnv(VectorWrapper):
    """A vector env whose action is the residual added to ``base``'s action (module docstring)."""

    def __init__(self, env: gym.vector.VectorEnv, base: str, scale: float, base_kwargs: dict | None = None):
        from agents.policy import make_policy

        super().__init__(env)
        self.base_name = base
        self.base_kwargs = dict(base_kwargs or {})
        self.scale = check_scale(scale)
        self.base = make_policy(base, env, **self.base_kwargs)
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
        base_action, self._state = self.base.predict(self._obs, self._state, self._starts, deterministic=True)
        obs, reward, terminated, truncated, info = self.env.step(combine(base_action, actions, self.scale))
        done = terminated | truncated
        if self._mode == AutoresetMode.SAME_STEP:
            self._starts = done.copy()           # ended rows were reset within this call
        else:
            self._starts = self._pending.copy()  # rows reset by this call (they ended on the last one)
            self._pending = done.copy()
        self._obs = obs
        return obs, reward, terminated, truncated, info
