"""Stable-baselines3 models as :class:`~agents.policy.Policy`: training run directories, plain model zips, and
the shipped agents (the zoo).

``SB3Policy(env, path)`` loads ``model.zip`` (or the run's latest checkpoint) with its
``vecnormalize.pkl`` and acts deterministically: the observation is normalized with the saved
running mean / variance exactly as SB3's ``VecNormalize`` did in training (no statistics update),
the model's action is clipped to the action box as SB3 clips it before ``env.step``, and a
residual run (``config.yaml`` names a base controller) adds it to the base controller's action
(:func:`agents.rl.residual.combine`).

``ZipPolicy(env, path)`` is a plain stable-baselines3 model file, a user's own ``model.save("model.zip")``
of PPO, SAC, TD3, A2C or DQN (:data:`PLAIN_ALGOS`): the algorithm is read from the zip's ``data`` (the policy
class SB3 saved, :func:`detect_algo`), the observation normalizer is ``vecnormalize.pkl`` beside the zip if
there is one, or the file of the policy kwarg ``vecnormalize=FILE``, and the model's observation and action
spaces must be the env's (:func:`check_spaces`, also applied to run directories).

Policy specs (:func:`load_policy`): ``sb3:PATH`` with PATH a run directory or a model zip (``PATH.zip`` where
PATH itself does not exist, as SB3's ``load`` does; a run's own ``model.zip``, beside its ``config.yaml``, is
the run directory), or a name of :data:`ZOO` (a run directory committed under ``agents/zoo/<name>/``). This
module imports stable-baselines3 only when a policy is built.
"""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml
from gymnasium import spaces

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
    """``sb3:PATH`` or a zoo name."""
    return name.startswith(PREFIX) or name in ZOO


def artifact_path(name: str) -> Path:
    """The run directory or model zip of a policy spec (``sb3:PATH`` or a zoo name; module docstring)."""
    if name.startswith(PREFIX):
        path = Path(name[len(PREFIX):]).expanduser()
        if not path.exists() and path.suffix != ".zip" and path.with_name(path.name + ".zip").is_file():
            path = path.with_name(path.name + ".zip")
        if path.is_dir() or (path.is_file() and path.suffix == ".zip"):
            return path
        raise ValueError(f"policy {name!r}: {str(path)!r} is neither a run directory nor a model .zip"
                         + ("" if path.exists() else " (it does not exist)"))
    if name in ZOO:
        return ZOO_DIR / ZOO[name][0]
    raise ValueError(f"policy {name!r} is neither 'sb3:PATH' nor a shipped agent ({', '.join(ZOO)})")


def load_policy(name: str, env: Any, **kwargs: Any) -> "ModelPolicy":
    """The policy of the spec ``name`` for ``env``: a run directory (:class:`SB3Policy`, no kwargs) or a plain
    model zip (:class:`ZipPolicy`, the kwarg ``vecnormalize``)."""
    path = artifact_path(name)
    if path.is_file() and not (path.name == "model.zip" and (path.parent / "config.yaml").is_file()):
        unknown = sorted(set(kwargs) - {"vecnormalize"})
        if unknown:
            raise ValueError(f"policy {name!r} (an SB3 model .zip) takes only the policy kwarg vecnormalize=FILE; "
                             f"got {unknown}")
        return ZipPolicy(env, path, **kwargs)
    if kwargs:
        raise ValueError(f"policy {name!r} (a training run) takes no policy kwargs; got {sorted(kwargs)}")
    return SB3Policy(env, path if path.is_dir() else path.parent)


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
    """The SB3 class of a run's ``algo`` (``ppo`` or ``sac``, what ``biped train`` trains)."""
    from stable_baselines3 import PPO, SAC

    classes = {"ppo": PPO, "sac": SAC}
    if algo not in classes:
        raise ValueError(f"algo={algo!r} is not known; choose one of {', '.join(classes)}")
    return classes[algo]


#: the SB3 algorithms a plain model zip may hold
PLAIN_ALGOS = ("PPO", "SAC", "TD3", "A2C", "DQN")
#: the module of the policy class SB3 saves in a zip's ``data`` -> its algorithm (DDPG's policy is TD3's: it loads
#: as TD3); PPO and A2C share :data:`ACTOR_CRITIC_MODULE`
POLICY_MODULES = {"stable_baselines3.sac.policies": "SAC", "stable_baselines3.td3.policies": "TD3",
                  "stable_baselines3.dqn.policies": "DQN"}
ACTOR_CRITIC_MODULE = "stable_baselines3.common.policies"
#: saved training schedules replaced on load (prediction never calls them; a zip pickled under another Python
#: may not unpickle them), as the rl-baselines3-zoo loads models
INFERENCE_OBJECTS: dict[str, Any] = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}


def read_zip_data(path: Path) -> dict[str, Any]:
    """The JSON ``data`` entry of an SB3 model zip (what ``model.save`` stores besides the weights)."""
    try:
        with zipfile.ZipFile(path) as archive:
            return json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, ValueError) as exc:
        raise ValueError(f"{str(path)!r} is not a stable-baselines3 model .zip ({exc})") from None


def detect_algo(data: dict[str, Any], path: Path) -> str:
    """The algorithm (one of :data:`PLAIN_ALGOS`) of a model zip's ``data``: by its policy class's module
    (:data:`POLICY_MODULES`); an actor-critic policy is PPO's where the data has PPO's ``clip_range``, else A2C's."""
    policy_class = data.get("policy_class")
    module = policy_class.get("__module__") if isinstance(policy_class, dict) else None
    if module == ACTOR_CRITIC_MODULE:
        return "PPO" if "clip_range" in data else "A2C"
    if module not in POLICY_MODULES:
        raise ValueError(f"{str(path)!r}: cannot tell its SB3 algorithm (policy class of module {module!r}); "
                         f"supported: {', '.join(PLAIN_ALGOS)}")
    return POLICY_MODULES[module]


def plain_algo_class(algo: str) -> Any:
    """The stable-baselines3 class named ``algo`` (one of :data:`PLAIN_ALGOS`)."""
    import stable_baselines3

    return getattr(stable_baselines3, algo)


def _env_id(env: Any) -> str | None:
    return getattr(getattr(env.unwrapped, "spec", None), "id", None)


def _space_text(space: Any) -> str:
    shape = getattr(space, "shape", None)
    return f"{type(space).__name__}{tuple(shape)}" if shape else str(space)


def check_spaces(env: Any, what: str, observation_space: Any, action_space: Any = None,
                 residual: ResidualBase | None = None) -> None:
    """Raise ValueError (one line naming both) unless ``observation_space`` (and ``action_space`` unless None)
    of ``what`` (a model, a normalizer) have the type and shape of ``env``'s (single or vector); a task-space
    ``residual``'s action is its correction vector (:attr:`~agents.rl.residual.ResidualBase.size`)."""
    name = f"env {_env_id(env) or '?'}"
    expected = {"observation": (getattr(env, "single_observation_space", env.observation_space), name),
                "action": (getattr(env, "single_action_space", env.action_space), name)}
    if residual is not None and residual.size is not None:
        expected["action"] = (spaces.Box(-1.0, 1.0, (residual.size,), np.float32), f"{name}'s task-space residual")
    for kind, space in (("observation", observation_space), ("action", action_space)):
        want, owner = expected[kind]
        if space is None:
            continue
        if type(space) is not type(want) or getattr(space, "shape", None) != getattr(want, "shape", None):
            raise ValueError(f"{what}: its {kind} space is {_space_text(space)}, {owner} has {_space_text(want)}")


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
        env_id = _env_id(env)
        if env_id is not None and env_id != run["env"]:
            raise ValueError(f"run directory {str(self.run_dir)!r} was trained on {run['env']!r}; got env {env_id!r}")
        model_path, norm_path = model_files(self.run_dir)
        model = algo_class(run["algo"]).load(str(model_path), device="cpu")
        base = build_base(env, run.get("residual"), run["config"])
        check_spaces(env, f"run directory {str(self.run_dir)!r}", model.observation_space, model.action_space, base)
        norm = load_normalizer(norm_path)
        super().__init__(model, norm.normalize_obs if norm is not None else None, base)
        self.run = run
        self.num_timesteps = int(model.num_timesteps)


class ZipPolicy(ModelPolicy):
    """A plain SB3 model zip (module docstring) for ``env`` (single or vector), with the VecNormalize statistics
    of ``vecnormalize`` (a file; None: ``vecnormalize.pkl`` beside the zip if there is one)."""

    def __init__(self, env: Any, path: str | Path, vecnormalize: str | Path | None = None):
        self.path = Path(path)
        self.algo = detect_algo(read_zip_data(self.path), self.path)
        model = plain_algo_class(self.algo).load(str(self.path), device="cpu", custom_objects=INFERENCE_OBJECTS)
        what = f"model {str(self.path)!r} ({self.algo})"
        check_spaces(env, what, model.observation_space, model.action_space)
        self.vecnormalize = self._normalizer_path(vecnormalize)
        norm = load_normalizer(self.vecnormalize)
        if norm is not None:
            check_spaces(env, f"VecNormalize file {str(self.vecnormalize)!r}", norm.observation_space)
        super().__init__(model, norm.normalize_obs if norm is not None else None)
        self.num_timesteps = int(model.num_timesteps)

    def _normalizer_path(self, vecnormalize: str | Path | None) -> Path | None:
        """The VecNormalize file: ``vecnormalize`` (which must exist), else the zip's sibling, else None."""
        if vecnormalize is not None:
            path = Path(vecnormalize).expanduser()
            if not path.is_file():
                raise ValueError(f"vecnormalize={str(vecnormalize)!r}: no such file")
            return path
        sibling = self.path.with_name("vecnormalize.pkl")
        return sibling if sibling.is_file() else None

