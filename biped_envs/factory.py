"""Entry points named in the registry: build an env / a native vector env from a task factory path.

Both take the ``randomization`` kwarg (:mod:`biped_envs.randomization`): the spec is attached to the task
(``task.randomization``) for the :class:`~biped_envs.core.BatchCore` to draw from; ``"none"`` (the default)
builds exactly the task of no kwarg.

A ``TypeError`` of a construction (an unknown kwarg, a value of the wrong type) is raised as the user's error:
its message names the kwarg, the env id and the allowed kwargs, and never the registration's internal
``task_factory`` (:func:`user_error`).
"""

from __future__ import annotations

import functools
import importlib
from typing import Any, Callable, TypeVar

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


#: the tail Gymnasium's ``make`` appends to a ``TypeError`` of the env creator: ``" was raised from the
#: environment creator for ID with kwargs (...)"``, kwargs that include the internal ``task_factory``
GYMNASIUM_TAIL = " was raised from the environment creator for "

E = TypeVar("E", bound=TypeError)


def _keep_message(self: TypeError, *args: Any) -> None:
    if args and isinstance(args[0], str):
        args = (args[0].split(GYMNASIUM_TAIL, 1)[0], *args[1:])
    type(self).plain_class.__init__(self, *args)


def _reduce(self: TypeError) -> tuple[type, tuple[Any, ...]]:
    return type(self).plain_class, self.args


def _is_user_class(cls: type) -> bool:
    return "plain_class" in vars(cls)


@functools.lru_cache(maxsize=None)
def user_error_class(cls: type[E]) -> type[E]:
    """The subclass of the ``TypeError`` class ``cls`` (same name and module) whose message stays as raised:
    Gymnasium's ``make`` re-raises an env creator's ``TypeError`` as ``type(exc)(f"{exc} was raised from the
    environment creator for ...")``, a tail this class drops. Pickled, it is a plain ``cls``; a class this
    function made is returned as it is."""
    if _is_user_class(cls):
        return cls
    return type(cls.__name__, (cls,), {"__init__": _keep_message, "__reduce__": _reduce, "plain_class": cls,
                                       "__module__": cls.__module__, "__qualname__": cls.__qualname__})


def user_error(exc: TypeError) -> TypeError:
    """``exc`` (same message, a subclass of its class) as :func:`user_error_class` raises it."""
    return user_error_class(type(exc))(*exc.args)


def _construct(build: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``build(*args, **kwargs)``, a ``TypeError`` raised as :func:`user_error` (chained to the original)."""
    try:
        return build(*args, **kwargs)
    except TypeError as exc:
        if _is_user_class(type(exc)):
            raise
        raise user_error(exc) from exc


def make_env(task_factory: str | Callable[..., Task], randomization: Any = "none", **kwargs: Any):
    """The Gymnasium entry point: a :class:`~biped_envs.env.BipedEnv` of the task factory (module docstring)."""
    from .env import BipedEnv
    return _construct(BipedEnv, randomized_factory(load_factory(task_factory), randomization), **kwargs)


def make_vector_env(task_factory: str | Callable[..., Task], num_envs: int = 1, randomization: Any = "none",
                    **kwargs: Any):
    """The Gymnasium vector entry point: a :class:`~biped_envs.vector.BipedVectorEnv` of ``num_envs`` rows."""
    from .vector import BipedVectorEnv
    return _construct(BipedVectorEnv, randomized_factory(load_factory(task_factory), randomization),
                      num_envs=num_envs, **kwargs)
