"""Entry points named in the registry: build an env / a native vector env from a task factory path.

Both take the ``randomization`` kwarg (:mod:`biped_envs.randomization`): the spec is attached to the task
(``task.randomization``) for the :class:`~biped_envs.core.BatchCore` to draw from; ``"none"`` (the default)
builds exactly the task of no kwarg.
"""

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


def randomized_factory(task_factory: Callable[..., Task], randomization: Any) -> Callable[..., Task]:
    """``task_factory`` itself for ``randomization="none"``, else a factory whose tasks carry the spec
    (``task.randomization``), with the push kwargs :func:`~biped_envs.randomization.task_kwargs_for` adds."""
    from .randomization import load_randomization, task_kwargs_for

    spec = load_randomization(randomization)
    if spec is None:
        return task_factory

    def build(**kwargs: Any) -> Task:
        task = task_factory(**task_kwargs_for(spec, kwargs))
        task.randomization = spec
        return task

    return build


def make_env(task_factory: str | Callable[..., Task], randomization: Any = "none", **kwargs: Any):
    from .env import BipedEnv
    return BipedEnv(randomized_factory(load_factory(task_factory), randomization), **kwargs)


def make_vector_env(task_factory: str | Callable[..., Task], num_envs: int = 1, randomization: Any = "none",
                    **kwargs: Any):
    from .vector import BipedVectorEnv
    return BipedVectorEnv(randomized_factory(load_factory(task_factory), randomization), num_envs=num_envs,
                          **kwargs)
