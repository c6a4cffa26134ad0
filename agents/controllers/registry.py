"""The registered controllers by name: ``CONTROLLERS`` and :func:`make_controller`.

A name maps to ``"module:Class"`` and the env ids the class supports; classes are imported only when asked
for and built as ``Class(env, **policy_kwargs)``. A trained agent is not a controller: :func:`agents.registry.
make_policy` resolves both kinds of name.
"""

from __future__ import annotations

import importlib
from typing import Any

from ..policy import Policy

PENDULUM_ENVS = ("biped_envs/AnklePrototype-v0", "biped_envs/DoublePendulum-v0")
TEO_ENVS = ("biped_envs/TEOBalance-v0", "biped_envs/TEOSquat-v0")
WALK_ENVS = ("biped_envs/HOAP3Walk-v0", "biped_envs/TEOWalk-v0")
JOYSTICK_ENVS = ("biped_envs/HOAP3Joystick-v0", "biped_envs/TEOJoystick-v0")

#: controller name -> ("module:Class", env ids it supports; () = every env)
CONTROLLERS: dict[str, tuple[str, tuple[str, ...]]] = {
    "model-matching": ("agents.controllers.model_matching:ModelMatchingPolicy", PENDULUM_ENVS),
    "pid": ("agents.controllers.pid:PIDPolicy", PENDULUM_ENVS),
    "lqr": ("agents.controllers.lqr:LQRPolicy", PENDULUM_ENVS),
    "zero": ("agents.policy:ZeroPolicy", ()),
    "balance": ("agents.controllers.balance:BalancePolicy", TEO_ENVS),
    "squat": ("agents.controllers.squat:SquatPolicy", ("biped_envs/TEOSquat-v0",)),
    "zmp-preview": ("agents.controllers.zmp_preview:ZMPPreviewPolicy", WALK_ENVS + JOYSTICK_ENVS),
    "capture-step": ("agents.controllers.capture_step:CaptureStepPolicy", ("biped_envs/TEOBalance-v0",)),
}


def controller_names(env_id: str | None = None) -> list[str]:
    """Registered controller names (those supporting ``env_id`` if given)."""
    return sorted(n for n, (_, envs) in CONTROLLERS.items() if env_id is None or not envs or env_id in envs)


def controller_class(name: str) -> type:
    """The class of the registered controller ``name`` (imported on demand)."""
    module, _, cls = CONTROLLERS[name][0].partition(":")
    return getattr(importlib.import_module(module), cls)


def resolved_kwargs(name: str, env_id: str, kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """``kwargs`` with the controller's defaults for ``env_id`` filled in, where the class can say them (a
    ``resolved_kwargs(env_id, kwargs)`` classmethod; else ``kwargs`` as given): a run directory records these, so
    a loaded agent's base controller is the one it was trained with whatever the defaults become."""
    cls = controller_class(name)
    resolve = getattr(cls, "resolved_kwargs", None)
    return dict(resolve(env_id, dict(kwargs or {}))) if resolve is not None else dict(kwargs or {})


def make_controller(name: str, env: Any, **kwargs: Any) -> Policy:
    """The registered controller ``name`` for ``env`` (single or vector), built with ``kwargs``; ValueError unless
    ``name`` is registered and supports the env."""
    if name not in CONTROLLERS:
        raise ValueError(f"policy={name!r} is not a registered controller; choose one of "
                         f"{', '.join(sorted(CONTROLLERS))}")
    envs = CONTROLLERS[name][1]
    env_id = getattr(getattr(env.unwrapped, "spec", None), "id", None)
    if envs and env_id is not None and env_id not in envs:
        raise ValueError(f"policy {name!r} supports {', '.join(envs)}; got env {env_id!r}")
    return controller_class(name)(env, **kwargs)
