"""Any policy by name: a registered controller (:mod:`agents.controllers.registry`), a training run
``sb3:RUN_DIR`` or a shipped agent (:data:`agents.rl.artifact.ZOO`).

Everything that takes a policy name (``biped eval``, ``compare``, ``push-sweep``, ``sweep``, the reproductions)
resolves it here; the controllers' table does not know the trained agents, so the RL library (residual base
controllers) builds its controllers without this module.
"""

from __future__ import annotations

from typing import Any

from .controllers.registry import CONTROLLERS, make_controller
from .policy import Policy
from .rl.artifact import ZOO, SB3Policy, artifact_dir, is_artifact_spec


def is_known_policy(name: str) -> bool:
    """A registered controller, ``sb3:RUN_DIR`` or a shipped agent."""
    return name in CONTROLLERS or is_artifact_spec(name)


def make_policy(name: str, env: Any, **kwargs: Any) -> Policy:
    """Build the policy ``name`` for ``env`` (single or vector): a registered controller (built with ``kwargs``),
    a training run ``sb3:RUN_DIR`` or a shipped agent's name. Unknown names list the allowed ones."""
    if is_artifact_spec(name):
        if kwargs:
            raise ValueError(f"policy {name!r} (a trained agent) takes no policy kwargs; got {sorted(kwargs)}")
        return SB3Policy(env, artifact_dir(name))
    if name not in CONTROLLERS:
        raise ValueError(f"policy={name!r} is not known; choose one of {', '.join(sorted(CONTROLLERS))}, "
                         f"sb3:RUN_DIR or a shipped agent ({', '.join(ZOO)})")
    return make_controller(name, env, **kwargs)
