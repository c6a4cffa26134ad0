"""The task interface the batched core drives (one implementation per task family)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Sequence

import copy

import mujoco
import numpy as np
from gymnasium import spaces

from ..robots.spec import RobotSpec


def sensor_slice(model: mujoco.MjModel, name: str) -> slice:
    """Columns of ``sensordata`` holding sensor ``name``."""
    s = model.sensor(name)
    return slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))


def obs_layout_of(blocks: Sequence[tuple[str, int]]) -> dict[str, slice]:
    """The named, contiguous blocks of a flat observation: ``[("q", 12), ("qd", 12), ...]`` ->
    ``{"q": slice(0, 12), "qd": slice(12, 24), ...}`` in observation order (an ordered dict)."""
    layout: dict[str, slice] = {}
    start = 0
    for name, size in blocks:
        if name in layout:
            raise ValueError(f"observation block {name!r} appears twice")
        layout[name] = slice(start, start + int(size))
        start += int(size)
    return layout


def with_timestep(model: mujoco.MjModel, timestep: float) -> mujoco.MjModel:
    """``model`` itself if it already steps at ``timestep``, else a copy that does (builders cache and
    share their models, so they are never edited in place)."""
    if model.opt.timestep == timestep:
        return model
    model = copy.deepcopy(model)
    model.opt.timestep = timestep
    return model


class Task(ABC):
    """Observation, reward terms, termination and reset distribution over a batch axis.

    Attributes set by implementations: ``model`` (MjModel), ``spec`` (RobotSpec),
    ``frame_skip``, ``dt`` (control period, s), ``max_steps`` (truncation),
    ``observation_space`` / ``action_space`` (of one env), ``obs_layout`` (observation block name ->
    slice of the flat observation, in order and covering it; like Gymnasium's ``observation_structure``
    or dm_control's named observations: ``obs[..., task.obs_layout["com"]]``).
    """

    model: mujoco.MjModel
    spec: RobotSpec
    frame_skip: int
    dt: float
    max_steps: int
    observation_space: spaces.Box
    action_space: spaces.Box
    obs_layout: dict[str, slice]

    @abstractmethod
    def allocate(self, n: int, rngs: list[np.random.Generator]) -> None:
        """Preallocate per-row task state for ``n`` rows driven by ``rngs``."""

    @abstractmethod
    def reset_row(self, row: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Sample row ``row``'s task state; return its initial (qpos, qvel)."""

    @abstractmethod
    def observe(self, sensordata: np.ndarray, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Observations (n, obs_dim) of batch ``rows`` from their sensordata (n, nsensordata) at times t (n,)."""

    @abstractmethod
    def apply_pushes(self, t: np.ndarray, xfrc: np.ndarray, active: np.ndarray) -> None:
        """Write external wrenches for the step starting at times t into xfrc (N, nbody, 6);
        rows not ``active`` are about to be reset and must draw no random numbers."""

    @abstractmethod
    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(reward (N,), terminated (N,), info arrays) for the step that ended at times t."""

    @abstractmethod
    def zmp(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(zmp (N, 2), valid (N,), signed margin to the support polygon (N,), normal force)."""

    def close(self) -> None:
        """Release resources (renderers etc.)."""
