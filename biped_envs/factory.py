"""Entry points named in the registry: build an env / a native vector env from a task factory path."""

from __future__ import annotations

import importlib
from typing import Any, Callable

from .tasks.base import Task


def load_factory(path: str | Callable[..., Task]) -> Callable[..., Task]:
    """Resolve ``"module:function"`` to the task factory (callables pass through)."""
    if callable(path):
        return path
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def make_env(task_factory: str | Callable[..., Task], **kwargs: Any):
    from .env import BipedEnv
    return BipedEnv(load_factory(task_factory), **kwargs)


def make_vector_env(task_factory: str | Callable[..., Task], num_envs: int = 1, **kwargs: Any):
    from .vector import BipedVectorEnv
    return BipedVectorEnv(load_factory(task_factory), num_envs=num_envs, **kwargs)
