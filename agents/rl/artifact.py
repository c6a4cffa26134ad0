"""A training run directory as a :class:`~agents.policy.Policy`, and the shipped agents (the zoo).

``SB3Policy(env, path)`` loads ``model.zip`` (or the run's latest checkpoint) with its
``vecnormalize.pkl`` and acts deterministically: the observation is normalized with the saved
running mean / variance exactly as SB3's ``VecNormalize`` did in training (no statistics update),
the model's action is clipped to the action box as SB3 clips it before ``env.step``, and a
residual run (``config.yaml`` names a base controller) adds it to the base controller's action
(:func:`agents.rl.residual.combine`).

Policy specs: ``sb3:RUN_DIR`` or a name of :data:`ZOO` (a run directory committed under
``agents/zoo/<name>/``). This module imports stable-baselines3 only when a policy is built.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from ..controllers.registry import make_controller
from .residual import ResidualBase

ZOO_DIR = Path(__file__).resolve().parents[1] / "zoo"
#: shipped agent name -> (directory under agents/zoo, env id it was trained on)
ZOO: dict[str, tuple[str, str]] = {
    "ppo-ankle": ("ppo-ankle", "biped_envs/AnklePrototype-v0"),
    "ppo-dip-balance": ("ppo-dip-balance", "biped_envs/DoublePendulum-v0"),
    "ppo-dip-balance-ablation": ("ppo-dip-balance-ablation", "biped_envs/DoublePendulum-v0"),
    "ppo-teo-balance": ("ppo-teo-balance", "biped_envs/TEOBalance-v0"),
    "residual-hoap3-walk": ("residual-hoap3-walk", "biped_envs/HOAP3Walk-v0"),
}
PREFIX = "sb3:"


def is_artifact_spec(name: str) -> bool:
    """``sb3:RUN_DIR`` or a zoo name."""
    return name.startswith(PREFIX) or name in ZOO


def artifact_dir(name: str) -> Path:
    """The run directory of a policy spec (``sb3:RUN_DIR`` or a zoo name)."""
    if name.startswith(PREFIX):
        path = Path(name[len(PREFIX):]).expanduser()
        if not path.is_dir():
            raise ValueError(f"policy {name!r}: run directory {str(path)!r} does not exist")
        return path
    if name in ZOO:
        return ZOO_DIR / ZOO[name][0]
    raise ValueError(f"policy {name!r} is neither 'sb3:RUN_DIR' nor a shipped agent ({', '.join(ZOO)})")


def read_run_config(run_dir: Path) -> dict[str, Any]:
    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        raise ValueError(f"{str(run_dir)!r} is not a training run directory: no config.yaml")
    return yaml.safe_load(path.read_text())


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint directory (``checkpoints/step_*`` holding checkpoint.json)."""
    folder = Path(run_dir) / "checkpoints"
    done = sorted(p for p in folder.glob("step_*") if (p / "checkpoint.json").is_file()) if folder.is_dir() else []
    return done[-1] if done else None


def model_files(run_dir: Path) -> tuple[Path, Path | None]:
    """(model.zip, vecnormalize.pkl or None) of a run: the top-level files, else the latest checkpoint."""
    run_dir = Path(run_dir)
    for folder in (run_dir, latest_checkpoint(run_dir)):
        if folder is not None and (folder / "model.zip").is_file():
            norm = folder / "vecnormalize.pkl"
            return folder / "model.zip", (norm if norm.is_file() else None)
    raise ValueError(f"run directory {str(run_dir)!r} holds no model.zip and no complete checkpoint")


def load_normalizer(path: Path | None) -> Any:
    """The saved ``VecNormalize`` (statistics only, no env), frozen; None if there is none."""
    if path is None:
        return None
    with open(path, "rb") as f:
        norm = pickle.load(f)
    norm.training = False
    return norm


def algo_class(algo: str) -> Any:
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"algo={algo!r} is not known; choose one of {', '.join(classes)}")
    return classes[algo]


class ModelPolicy:
    """An SB3 model (+ observation normalizer, + optional residual base controller) as a Policy."""

    def __init__(self, model: Any, normalize: Callable[[np.ndarray], np.ndarray] | None = None,
                 residual: Any = None):
        self.model = model
        self.normalize = normalize
        self.residual = residual   # agents.rl.residual.ResidualBase or None

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        model_obs = self.normalize(batch) if self.normalize is not None else batch
        action, _ = self.model.predict(model_obs, deterministic=deterministic)
        if self.residual is not None:
            starts = np.ones(batch.shape[0], bool) if episode_start is None else np.atleast_1d(episode_start)
            action, state = self.residual.act(batch, state, starts, action)
        else:
            action = np.asarray(action, dtype=np.float32)
        return (action[0] if single else action), state


def build_base(env: Any, residual: dict[str, Any] | None, cfg: dict[str, Any]) -> ResidualBase | None:
    """The residual run's base controller for ``env`` with the run config's ``residual_scale`` and
    ``residual_space`` (:class:`agents.rl.residual.ResidualBase`; None for a plain run)."""
    if not residual:
        return None
    base = make_controller(residual["policy"], env, **dict(residual.get("policy_kwargs") or {}))
    return ResidualBase(base, float(cfg.get("residual_scale", 1.0)), cfg.get("residual_space", "action"),
                        residual["policy"])


class SB3Policy(ModelPolicy):
    """The policy saved in a training run directory (module docstring), for ``env`` (single or vector)."""

    def __init__(self, env: Any, path: str | Path):
        self.run_dir = Path(path)
        run = read_run_config(self.run_dir)
        env_id = getattr(getattr(env.unwrapped, "spec", None), "id", None)
        if env_id is not None and env_id != run["env"]:
            raise ValueError(f"run directory {str(self.run_dir)!r} was trained on {run['env']!r}; got env {env_id!r}")
        model_path, norm_path = model_files(self.run_dir)
        model = algo_class(run["algo"]).load(str(model_path), device="cpu")
        norm = load_normalizer(norm_path)
        super().__init__(model, norm.normalize_obs if norm is not None else None,
                         build_base(env, run.get("residual"), run["config"]))
        self.run = run
        self.num_timesteps = int(model.num_timesteps)

