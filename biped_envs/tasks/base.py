"""The task interface the batched core drives (one implementation per task family)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Sequence

import copy

import mujoco
import numpy as np
from gymnasium import spaces

from ..pushes import PushGenerator
from ..references import Schedule
from ..robots.spec import RobotSpec
from .state import EpisodeState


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
    #: actuator mask (nu,) whose ctrl ramps linearly from the previous control step's over the physics steps
    #: (:func:`biped_envs.sim.ramped_controls`); None: every ctrl is held over the control step
    ramped_actuators: np.ndarray | None = None

    def new_state(self, n: int) -> EpisodeState:
        """The episode state of ``n`` rows (:mod:`biped_envs.tasks.state`): unseeded generators, zero
        steps, the nominal action as the previous one, no pushes, the task's reference schedule."""
        pusher = getattr(self, "pusher", None)
        push = pusher.new_state(n) if pusher is not None else PushGenerator.idle_state(n)
        return EpisodeState(step=np.zeros(n, dtype=np.int64), rng=[np.random.default_rng() for _ in range(n)],
                            prev_action=np.tile(self.nominal_action, (n, 1)),
                            prev_ctrl=np.tile(self.nominal_ctrl, (n, 1)), push=push,
                            reference=self.new_reference(n))

    #: the action that holds the nominal pose (zeros unless a task says otherwise)
    @property
    def nominal_action(self) -> np.ndarray:
        return np.zeros(self.model.nu)

    @property
    def nominal_ctrl(self) -> np.ndarray:
        """The MuJoCo ctrl of :attr:`nominal_action`."""
        return np.asarray(self.nominal_action, dtype=np.float64)

    def new_reference(self, n: int) -> Schedule | None:
        """The reference schedule of ``n`` rows, or None for tasks without a stateful reference."""
        return None

    @abstractmethod
    def reset_row(self, row: int, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """Sample row ``row``'s episode (its ``reference``, ``push``, ``prev_action``/``prev_ctrl``
        entries of ``state``, drawing from ``state.rng[row]`` only); return its initial (qpos, qvel)."""

    def reset_info(self, state: EpisodeState, rows: np.ndarray) -> dict[str, np.ndarray]:
        """The task's own entries of freshly reset ``rows``' info (``BatchCore.reset_info`` adds them to the
        common ones); none by default."""
        return {}

    def potential(self, sensordata: np.ndarray) -> np.ndarray | None:
        """Shaping potential Phi (n,) of states read from sensordata (n, nsensordata), or None for tasks without
        potential-based shaping. The core stores it in ``state.potential`` after a reset; ``evaluate`` then
        reports the next one as ``info["potential"]``."""
        return None

    def reference(self, state: EpisodeState, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> Any:
        """The reference of batch ``rows`` at times t (n,), computed once per step by the core and handed
        to :meth:`observe` and :meth:`evaluate`; None for tasks without one."""
        return None

    def controls(self, action: np.ndarray, state: EpisodeState) -> tuple[np.ndarray, np.ndarray]:
        """(MuJoCo ctrl (N, nu), per-row flag: a rate limit cut the command) of a clipped action batch;
        reads ``state.prev_ctrl`` only. Default: the action is the ctrl."""
        return action, np.zeros(action.shape[0], dtype=bool)

    @abstractmethod
    def observe(self, sensordata: np.ndarray, ref: Any) -> np.ndarray:
        """Observations (n, obs_dim) from sensordata (n, nsensordata) and the rows' reference ``ref``."""

    def apply_pushes(self, state: EpisodeState, t: np.ndarray, xfrc: np.ndarray, active: np.ndarray) -> None:
        """Advance ``state.push`` to the step starting at times t, record the force each row gets over the step
        (``state.push_force``, ``state.push_active``) and write it into xfrc (N, nbody, 6); rows not ``active``
        are about to be reset and draw no random numbers."""
        pusher = getattr(self, "pusher", None)
        if pusher is not None:
            pusher.apply(state.push, state.rng, t, xfrc, active)

    @abstractmethod
    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: Any, state: EpisodeState) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(reward (N,), terminated (N,), info arrays) for the step that ended with ``sensordata``, after
        ``action``, with reference ``ref``; reads ``state`` (e.g. ``prev_action``), never writes it."""

    def outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """(observation, reward, terminated, info) of every row after a step that ended at times t (N,):
        the reference computed once, then :meth:`evaluate` and :meth:`observe`. Tasks may fuse the three
        (e.g. a compiled kernel beside the task, :mod:`biped_envs.tasks.pendulum_kernel`) as long as the results
        are theirs."""
        ref = self.reference(state, t)
        reward, terminated, info = self.evaluate(sensordata, action, ref, state)
        return self.observe(sensordata, ref), reward, terminated, info

    @abstractmethod
    def zmp(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(zmp (N, 2), valid (N,), signed margin to the support polygon (N,), normal force)."""

    def close(self) -> None:  # noqa: B027 - an optional hook: the tasks that hold resources override it
        """Release resources (renderers etc.)."""

    def init_weight_rewards_pushes(self, settings: Any) -> None:
        """Set the robot's ``total_mass``, ``gravity`` (from ``model.opt.gravity``), ``weight``, the contact
        threshold ``min_fz`` (``settings.min_normal_force_fraction`` of the weight), the reward ``weights`` and
        ``scales`` and the ``pusher`` of ``settings.push`` on its body (random with ``self.pushes_enabled``,
        scheduled with ``self.push_schedule``): the standing and walking tasks of the legged robots share them."""
        from ..robots.stance import gravity

        model = self.model
        self.total_mass = float(model.body_subtreemass[0])
        self.gravity = gravity(model)
        self.weight = self.total_mass * self.gravity
        self.min_fz = settings.min_normal_force_fraction * self.weight
        self.weights = dict(settings.reward_weights)
        self.scales = dict(settings.reward_scales)
        pushed = self.pushes_enabled or self.push_schedule is not None
        self.push_body = model.body(settings.push.body).id if pushed else -1
        self.pusher = PushGenerator(settings.push, self.push_body, self.pushes_enabled, self.dt, self.push_schedule)
