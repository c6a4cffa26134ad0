"""Any policy by name: a registered controller (:mod:`agents.controllers.registry`), ``sb3:PATH`` (a training run
directory or a plain stable-baselines3 model zip, :func:`agents.rl.artifact.load_policy`) or a shipped agent
(:data:`agents.rl.artifact.ZOO`).

Everything that takes a policy name (``biped eval``, ``compare``, ``push-sweep``, ``sweep``, the reproductions)
resolves it here; the controllers' table does not know the trained agents, so the RL library (residual base
controllers) builds its controllers without this module.
"""

from __future__ import annotations

from typing import Any

from .controllers.registry import CONTROLLERS, make_controller
from .policy import Policy
from .rl.artifact import ZOO, is_artifact_spec, load_policy


def is_known_policy(name: str) -> bool:
    """A registered controller, ``sb3:PATH`` or a shipped agent."""
    return name in CONTROLLERS or is_artifact_spec(name)


def make_policy(name: str, env: Any, **kwargs: Any) -> Policy:
    """Build the policy ``name`` for ``env`` (single or vector): a registered controller (built with ``kwargs``),
    ``sb3:PATH`` (a training run, no kwargs; a model zip, the kwarg ``vecnormalize``) or a shipped agent's name.
    Unknown names list the allowed ones."""
    if is_artifact_spec(name):
        return load_policy(name, env, **kwargs)
    if name not in CONTROLLERS:
        raise ValueError(f"policy={name!r} is not known; choose one of {', '.join(sorted(CONTROLLERS))}, "
                         f"sb3:PATH or a shipped agent ({', '.join(ZOO)})")
    return make_controller(name, env, **kwargs)
