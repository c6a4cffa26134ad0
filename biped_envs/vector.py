"""The native ``gymnasium.vector.VectorEnv`` face of a task: a :class:`~biped_envs.core.BatchCore` of N.

All N physics states step together in MuJoCo's native thread pool (``mujoco.rollout``).
Supports Gymnasium's ``NEXT_STEP`` (default) and ``SAME_STEP`` autoreset modes with the same
semantics as :class:`gymnasium.vector.SyncVectorEnv`:

* NEXT_STEP: a row that ended is reset on the following ``step`` call, which returns its
  reset observation with reward 0 and ``terminated = truncated = False``.
* SAME_STEP: a row that ends is reset in the same call; its last observation and info are in
  ``info["final_obs"]`` (object array) and ``info["final_info"]`` (masked with ``"_final_obs"``
  / ``"_final_info"``).

In both modes a row that was just reset reports its reset info (ZMP read-outs of the initial
state, ``physics_error`` False) under the top-level keys; its other keys keep the step's values.

Seeding: ``reset(seed=s)`` seeds row i with ``s + i`` (a list seeds row by row), so row i
reproduces ``gym.make(id).reset(seed=s + i)`` bit for bit.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core import BatchCore
from .rendering import FrameRenderer, available_render_modes, check_render_args
from .tasks.base import Task
from .validation import check_int


def _masked(info: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in info.items():
        out[key] = value
        out[f"_{key}"] = mask
    return out


def _check_row(row: Any, num_envs: int) -> int:
    """A row index of the batch, 0 .. num_envs - 1 (the ``render_row`` kwarg)."""
    check_int("render_row", row, low=0)
    if row >= num_envs:
        raise ValueError(f"render_row={row} is out of range; choose 0 to {num_envs - 1} (num_envs={num_envs})")
    return row


class BipedVectorEnv(VectorEnv):
    """N environments of one task stepped as one batch."""

    def __init__(self, task_factory: Callable[..., Task], num_envs: int = 1,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 num_threads: int | None = None, render_mode: str | None = None, width: int = 640,
                 height: int = 480, render_camera: str | int | None = None, render_overlay: bool = False,
                 render_row: int = 0, **kwargs: Any):
        """Render kwargs as :class:`~biped_envs.env.BipedEnv` (``render_mode`` None or ``"rgb_array"``);
        ``render()`` draws one row, ``render_row`` (default 0; set the attribute to switch rows)."""
        check_int("num_envs", num_envs, low=1)
        try:
            autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError as exc:
            raise ValueError(f"autoreset_mode={autoreset_mode!r} is not allowed; choose "
                             f"{[m.value for m in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)]}") from exc
        if autoreset_mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode={autoreset_mode.value!r} is not supported; use next_step or same_step")
        self.task = task_factory(**kwargs)
        self._camera = check_render_args(self.task.model, render_mode, width, height, render_camera,
                                         allowed_modes=("rgb_array",))
        self.render_row = _check_row(render_row, num_envs)
        self.core = BatchCore(self.task, num_envs, num_threads)
        self.num_envs = num_envs
        self.obs_layout = self.task.obs_layout  # block name -> slice of one row's observation
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": autoreset_mode, "render_modes": available_render_modes(("rgb_array",)),
                         "render_fps": int(round(1.0 / self.task.dt))}
        self.render_mode = render_mode
        self.render_overlay = bool(render_overlay)
        self._size = (width, height)
        self._renderer: FrameRenderer | None = None
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._seeded = False

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if seed is not None or not self._seeded:
            if seed is None:
                seeds = [int(s) for s in np.random.SeedSequence().generate_state(n, dtype=np.uint64)]
            elif isinstance(seed, (int, np.integer)):
                seeds = [int(seed) + i for i in range(n)]
            else:
                seeds = list(seed)
                if len(seeds) != n:
                    raise ValueError(f"seed list has {len(seeds)} entries; expected num_envs={n}")
            self.core.seed(range(n), seeds)
            self._seeded = True
        rows = np.arange(n)
        if options and "reset_mask" in options:
            rows = np.flatnonzero(np.asarray(options["reset_mask"], dtype=bool))
        self.core.reset_rows(rows)
        self._autoreset[rows] = False
        info = self.core.reset_info(np.arange(n))
        return self.core.obs.copy(), _masked(info, np.ones(n, dtype=bool))

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        core = self.core
        mode = self.metadata["autoreset_mode"]
        pending = self._autoreset.copy() if mode == AutoresetMode.NEXT_STEP else np.zeros(self.num_envs, bool)
        obs, reward, terminated, truncated, info = core.step(actions, active=~pending)
        obs = obs.copy()
        done = terminated | truncated
        all_rows = np.ones(self.num_envs, dtype=bool)
        if pending.any():
            rows = np.flatnonzero(pending)
            obs[rows] = core.reset_rows(rows)
            reward = np.where(pending, 0.0, reward)
            terminated = terminated & ~pending
            truncated = truncated & ~pending
            for key, value in info.items():
                if key.startswith("reward/"):
                    info[key] = np.where(pending, 0.0, value)
            self._write_reset_info(info, rows)
        out_info = _masked(info, all_rows)
        if mode == AutoresetMode.SAME_STEP:
            if done.any():
                rows = np.flatnonzero(done)
                final_obs = np.full(self.num_envs, None, dtype=object)
                for r in rows:
                    final_obs[r] = obs[r].copy()
                out_info["final_obs"] = final_obs
                out_info["_final_obs"] = done.copy()
                out_info["final_info"] = _masked({k: v.copy() for k, v in info.items()}, done.copy())
                out_info["_final_info"] = done.copy()
                obs[rows] = core.reset_rows(rows)
                self._write_reset_info(out_info, rows)
        else:
            self._autoreset = done & ~pending
        return obs, reward, terminated, truncated, out_info

    def _write_reset_info(self, info: dict[str, Any], rows: np.ndarray) -> None:
        """Rows just reset report their reset info at top level (SyncVectorEnv semantics). Keys only a reset
        reports (``randomization/<name>``) carry every row's current draw."""
        for key, value in self.core.reset_info(rows).items():
            if key not in info:
                info[key] = self.core.randomizer.info(np.arange(self.num_envs))[key]
                if "_zmp" in info:   # a masked (SAME_STEP) info dict
                    info[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
                continue
            info[key] = info[key].copy()
            info[key][rows] = value

    def render(self) -> np.ndarray | None:
        """RGB frame (height, width, 3) of row ``render_row`` in ``rgb_array`` mode, else None."""
        if self.render_mode != "rgb_array":
            return None
        row = _check_row(self.render_row, self.num_envs)
        if self._renderer is None:
            self._renderer = FrameRenderer(self.task, *self._size, self._camera, self.render_overlay)
        self._renderer.overlay = self.render_overlay
        return self._renderer.frame(self.core.sim.state[row], self.core.sim.sensordata[row], self.core.sim.xfrc[row])

    def __getstate__(self) -> dict[str, Any]:
        """Pickle without any renderer (recreated on the next ``render()``); the physics pool is
        rebuilt by :class:`~biped_envs.sim.BatchSim` on unpickling."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state

    def close_extras(self, **kwargs: Any) -> None:
        if getattr(self, "_renderer", None) is not None:  # also after a failed construction
            self._renderer.close()
            self._renderer = None
        if hasattr(self, "core"):  # not after a failed construction
            self.core.close()
