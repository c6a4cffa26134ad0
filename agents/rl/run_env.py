"""A training run's vector env in this process: the run's env rows as an SB3 ``VecEnv``, with the residual
wrapper when the run names a base controller.

Shared by the local backend of :func:`agents.rl.train.learn` and each Ray actor of
:mod:`agents.rl.ray_backend` (which builds its share of the rows with it).
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.vec_env import VecEnv

from .residual import ResidualVectorEnv, check_scale
from .vec_env import make_vec_env


def make_run_env(meta: dict[str, Any]) -> VecEnv:
    """The VecEnv of the run ``meta`` (config.yaml: ``env``, ``residual`` and the ``config``'s ``num_envs``,
    ``vec_env``, ``env_kwargs``, ``residual_scale``, ``residual_space``)."""
    cfg = meta["config"]
    residual = meta.get("residual")
    wrap = None
    if residual:
        scale = check_scale(cfg.get("residual_scale", 1.0))
        space = cfg.get("residual_space", "action")

        def wrap(venv: Any) -> Any:
            return ResidualVectorEnv(venv, residual["policy"], scale, residual.get("policy_kwargs"), space)
    return make_vec_env(meta["env"], cfg["num_envs"], cfg.get("vec_env", "native"), cfg.get("env_kwargs", {}), wrap)
