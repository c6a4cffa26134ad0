"""The Gymnasium ``Env`` face of a task: a :class:`~biped_envs.core.BatchCore` of one."""

from __future__ import annotations

from typing import Any, Callable

import gymnasium as gym
import mujoco
import numpy as np

from .core import BatchCore
from .tasks.base import Task


def unbatch_info(info: dict[str, np.ndarray], row: int) -> dict[str, Any]:
    """Row ``row`` of a batched info dict: scalars as Python/NumPy scalars, vectors as arrays."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        v = value[row]
        out[key] = v.copy() if isinstance(v, np.ndarray) else v.item()
    return out


class BipedEnv(gym.Env):
    """A single environment. Construction validates every kwarg (see the task's docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, task_factory: Callable[..., Task], render_mode: str | None = None,
                 width: int = 640, height: int = 480, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not allowed; choose None or 'rgb_array'")
        self.task = task_factory(**kwargs)
        self.core = BatchCore(self.task, 1)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / self.task.dt)))
        self._size = (width, height)
        self._renderer: mujoco.Renderer | None = None
        self._render_data: mujoco.MjData | None = None
        self._seeded = False

    @property
    def obs_layout(self) -> dict[str, slice]:
        """Observation block name -> slice of the observation (the task's ``obs_layout``)."""
        return self.task.obs_layout

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if seed is not None:
            self.core.seed([0], [seed])
        elif not self._seeded:
            self.core.seed([0], [int(self.np_random.integers(2**63))])
        self._seeded = True
        obs = self.core.reset_rows(np.array([0]))[0].copy()
        return obs, unbatch_info(self.core.reset_info(np.array([0])), 0)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action has shape {action.shape}; expected {self.action_space.shape} in [-1, 1]")
        obs, reward, terminated, truncated, info = self.core.step(action[None])
        return (obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]),
                unbatch_info(info, 0))

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        model = self.task.model
        if self._renderer is None:
            self._renderer = mujoco.Renderer(model, width=self._size[0], height=self._size[1])
            self._render_data = mujoco.MjData(model)
        d = self._render_data
        mujoco.mj_setState(model, d, self.core.sim.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_forward(model, d)
        camera = "side" if model.ncam else -1
        self._renderer.update_scene(d, camera=camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.core.close()
        super().close()
