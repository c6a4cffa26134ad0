"""The Gymnasium ``Env`` face of a task: a :class:`~biped_envs.core.BatchCore` of one."""

from __future__ import annotations

from typing import Any, Callable

import gymnasium as gym
import numpy as np

from .core import BatchCore
from .rendering import RENDER_MODES, FrameRenderer, HumanViewer, available_render_modes, check_render_args
from .tasks.base import Task


def unbatch_info(info: dict[str, np.ndarray], row: int) -> dict[str, Any]:
    """Row ``row`` of a batched info dict: scalars as Python/NumPy scalars, vectors as arrays."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = value.item(row) if value.ndim == 1 else value[row].copy()
    return out


class BipedEnv(gym.Env):
    """A single environment. Construction validates every kwarg (see the task's docstring).

    Metadata: the class's ``metadata["render_modes"]`` lists every mode the class implements
    (:data:`~biped_envs.rendering.RENDER_MODES`; ``render_fps`` None: it is the task's control rate); an
    instance's lists, in the same order, the modes that work in this process
    (:func:`~biped_envs.rendering.available_render_modes`: ``human`` where a display exists, ``rgb_array``
    where an offscreen OpenGL platform loads), exactly the modes its construction accepts, and its
    ``render_fps`` is ``1 / dt``.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": None}

    def __init__(self, task_factory: Callable[..., Task], render_mode: str | None = None,
                 width: int = 640, height: int = 480, render_camera: str | int | None = None,
                 render_overlay: bool | None = None, **kwargs: Any):
        """Render kwargs (see :mod:`biped_envs.rendering`): ``render_mode`` None, ``"rgb_array"`` (frames of
        ``width`` x ``height``) or ``"human"`` (MuJoCo's viewer, drawn on every reset and step; needs a
        display); ``render_camera`` a camera name or id (default ``"track"``); ``render_overlay`` draws the
        ZMP, the support polygon, the CoM and the pushes (default: on in human mode, off in rgb_array mode).
        A mode that cannot work here (no display, no offscreen OpenGL platform) raises a one-line
        RuntimeError."""
        self.task = task_factory(**kwargs)
        self._camera = check_render_args(self.task.model, render_mode, width, height, render_camera)
        self.core = BatchCore(self.task, 1)
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.render_mode = render_mode
        self.render_overlay = (render_mode == "human") if render_overlay is None else bool(render_overlay)
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / self.task.dt)),
                             render_modes=available_render_modes())  # what works here (see the class doc)
        self._size = (width, height)
        self._renderer: FrameRenderer | None = None
        self._viewer: HumanViewer | None = None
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
        if self.render_mode == "human":
            self.render()
        return obs, unbatch_info(self.core.reset_info(np.array([0])), 0)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action has shape {action.shape}; expected {self.action_space.shape} in [-1, 1]")
        obs, reward, terminated, truncated, info = self.core.step(action[None])
        if self.render_mode == "human":
            self.render()
        return (obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]),
                unbatch_info(info, 0))

    def render(self) -> np.ndarray | None:
        """The current state: an RGB frame (height, width, 3) in ``rgb_array`` mode; in ``human`` mode the
        viewer window is updated (and None returned); None without a render mode."""
        sim = self.core.sim
        state, sensordata, xfrc = sim.state[0], sim.sensordata[0], sim.xfrc[0]
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = FrameRenderer(self.task, *self._size, self._camera, self.render_overlay)
            self._renderer.overlay = self.render_overlay
            return self._renderer.frame(state, sensordata, xfrc)
        if self.render_mode == "human":
            if self._viewer is None:
                self._viewer = HumanViewer(self.task, self._camera, self.render_overlay, self.metadata["render_fps"])
            self._viewer.overlay = self.render_overlay
            self._viewer.show(state, sensordata, xfrc)
        return None

    def __getstate__(self) -> dict[str, Any]:
        """Pickle without the renderer (recreated on the next ``render()``); the physics pool is
        rebuilt by :class:`~biped_envs.sim.BatchSim` on unpickling."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_viewer"] = None
        state.pop("_render_data", None)
        return state

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self.core.close()
        super().close()
