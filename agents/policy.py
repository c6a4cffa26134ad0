"""The Policy protocol shared by classical controllers and RL agents.

Shaped like stable-baselines3's ``predict(obs, state, episode_start, deterministic) ->
(action, state)``, so an SB3 model and a controller are evaluated by the same code. Every
policy works on batches: ``obs`` is (N, obs_dim) or (obs_dim,) for one env.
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


PENDULUM_ENVS = ("biped_envs/AnklePrototype-v0", "biped_envs/DoublePendulum-v0")
TEO_ENVS = ("biped_envs/TEOBalance-v0", "biped_envs/TEOSquat-v0")
WALK_ENVS = ("biped_envs/HOAP3Walk-v0", "biped_envs/TEOWalk-v0")

#: policy name -> ("module:Class", env ids it supports; () = every env). Classes are built as
#: ``Class(env, **policy_kwargs)`` and imported only when asked for.
POLICIES: dict[str, tuple[str, tuple[str, ...]]] = {
    "model-matching": ("agents.controllers.model_matching:ModelMatchingPolicy", PENDULUM_ENVS),
    "pid": ("agents.controllers.pid:PIDPolicy", PENDULUM_ENVS),
    "lqr": ("agents.controllers.lqr:LQRPolicy", PENDULUM_ENVS),
    "zero": ("agents.policy:ZeroPolicy", ()),
    "balance": ("agents.controllers.balance:BalancePolicy", TEO_ENVS),
    "squat": ("agents.controllers.squat:SquatPolicy", ("biped_envs/TEOSquat-v0",)),
    "zmp-preview": ("agents.controllers.zmp_preview:ZMPPreviewPolicy", WALK_ENVS),
}


def policy_names(env_id: str | None = None) -> list[str]:
    """Registered policy names (those supporting ``env_id`` if given)."""
    return sorted(n for n, (_, envs) in POLICIES.items() if env_id is None or not envs or env_id in envs)


def is_known_policy(name: str) -> bool:
    """A registered controller, ``sb3:RUN_DIR`` or a shipped agent (agents.rl.artifact.ZOO)."""
    from .rl.artifact import is_artifact_spec
    return name in POLICIES or is_artifact_spec(name)


def make_policy(name: str, env: Any, **kwargs: Any) -> Policy:
    """Build the policy ``name`` for ``env`` (single or vector): a registered controller, a training
    run ``sb3:RUN_DIR`` or a shipped agent's name. Unknown names list the allowed ones."""
    from .rl.artifact import ZOO, artifact_dir, is_artifact_spec
    if is_artifact_spec(name):
        if kwargs:
            raise ValueError(f"policy {name!r} (a trained agent) takes no policy kwargs; got {sorted(kwargs)}")
        from .rl.artifact import SB3Policy
        return SB3Policy(env, artifact_dir(name))
    if name not in POLICIES:
        raise ValueError(f"policy={name!r} is not known; choose one of {', '.join(sorted(POLICIES))}, "
                         f"sb3:RUN_DIR or a shipped agent ({', '.join(ZOO)})")
    envs = POLICIES[name][1]
    spec = getattr(env.unwrapped, "spec", None)
    env_id = getattr(spec, "id", None)
    if envs and env_id is not None and env_id not in envs:
        raise ValueError(f"policy {name!r} supports {', '.join(envs)}; got env {env_id!r}")
    return policy_class(name)(env, **kwargs)


def policy_class(name: str) -> type:
    """The class of the registered controller ``name`` (imported on demand)."""
    import importlib

    module, _, cls = POLICIES[name][0].partition(":")
    return getattr(importlib.import_module(module), cls)
