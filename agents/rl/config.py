"""Training configuration: ``configs/rl/<algo>.yaml`` keyed by env id, ``--set`` overrides, schedules.

A file holds a ``default`` mapping and optional per-env-id mappings merged over it (nested mappings
merged key by key). Values are YAML literals only. A schedule is data,
``{schedule: linear, start: 3e-4, end: 0}`` or ``{schedule: constant, value: 0.2}``, read as a
function of SB3's ``progress_remaining`` p = 1 - t / T over the configured total T
(linear: start + (1 - p) (end - start)), so a resumed run continues the same curve.

Keys are of two kinds: the run's own (:data:`RUN_KEYS`) and the algorithm's constructor keywords
(the stable-baselines3 ``PPO`` / ``SAC`` keywords listed in :data:`ALGO_KEYS`). Anything else is
rejected by name with the allowed keys; a value of the wrong type is rejected with the type wanted.
"""

from __future__ import annotations

import copy
import os
from typing import Any, Mapping

import yaml

from biped_envs.config import ConfigError, load_yaml

ALGOS = ("ppo", "sac")
SCHEDULES = ("linear", "constant")
NUMBER = (int, float)

#: run keys -> allowed type(s); a mapping value is a nested schema
RUN_KEYS: dict[str, Any] = {
    "total_timesteps": int,
    "num_envs": int,
    "vec_env": str,
    "policy": str,
    "torch_threads": int,
    "env_kwargs": dict,
    "residual_scale": NUMBER,
    "residual_space": str,
    "normalize": {"obs": bool, "reward": bool, "clip_obs": NUMBER, "clip_reward": NUMBER, "gamma": NUMBER},
    "eval": {"freq": int, "episodes": int, "seed": int},
    "checkpoint": {"freq": int, "keep": int},
}

#: algo -> constructor keyword -> allowed type(s); "schedule" accepts a number or a schedule mapping
ALGO_KEYS: dict[str, dict[str, Any]] = {
    "ppo": {"learning_rate": "schedule", "n_steps": int, "batch_size": int, "n_epochs": int, "gamma": NUMBER,
            "gae_lambda": NUMBER, "clip_range": "schedule", "clip_range_vf": ("schedule", type(None)),
            "normalize_advantage": bool, "ent_coef": NUMBER, "vf_coef": NUMBER, "max_grad_norm": NUMBER,
            "use_sde": bool, "sde_sample_freq": int, "target_kl": (float, int, type(None)),
            "stats_window_size": int, "policy_kwargs": dict},
    "sac": {"learning_rate": "schedule", "buffer_size": int, "learning_starts": int, "batch_size": int,
            "tau": NUMBER, "gamma": NUMBER, "train_freq": (int, list), "gradient_steps": int,
            "optimize_memory_usage": bool, "n_steps": int, "ent_coef": (str, float, int),
            "target_update_interval": int, "target_entropy": (str, float, int), "use_sde": bool,
            "sde_sample_freq": int, "use_sde_at_warmup": bool, "stats_window_size": int, "policy_kwargs": dict},
}

#: ``policy_kwargs.activation_fn`` names -> torch.nn class names
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU"}


def config_file(algo: str) -> str:
    """The packaged default file of ``algo``."""
    check_algo(algo)
    return f"rl/{algo}.yaml"


def check_algo(algo: str) -> None:
    if algo not in ALGOS:
        raise ConfigError(f"algo={algo!r} is not known; choose one of {', '.join(ALGOS)}")


def merge(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``top`` over ``base``: nested mappings merged key by key, everything else replaced."""
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict) and "schedule" not in value:
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """``["a.b=1", "c=[64, 64]"]`` -> nested mapping; values parsed as YAML literals."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key or any(not part for part in key.split(".")):
            raise ConfigError(f"--set expects key=value (dotted keys for nested), got {pair!r}")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ConfigError(f"--set {pair!r}: the value is not a YAML literal ({exc})") from exc
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--set {pair!r}: {part!r} is set both as a value and as a mapping")
        node[parts[-1]] = value
    return out


def resolve(algo: str, env_id: str, path: str | os.PathLike | None = None,
            overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The checked configuration of ``algo`` on ``env_id``: file default, env entry, then overrides."""
    check_algo(algo)
    source = str(path) if path is not None else config_file(algo)
    data = load_yaml(source)
    if "default" not in data:
        raise ConfigError(f"{source}: needs a 'default' entry (and optional entries keyed by env id)")
    import biped_envs

    for key in data:
        if key != "default" and key not in biped_envs.ENV_IDS:
            raise ConfigError(f"{source}: entry {key!r} is neither 'default' nor a registered env id "
                              f"({', '.join(biped_envs.ENV_IDS)})")
    for key, value in data.items():
        if not isinstance(value, dict):
            raise ConfigError(f"{source}: entry {key!r} must be a mapping")
    cfg = merge(data["default"], data.get(env_id, {}))
    cfg = merge(cfg, overrides or {})
    check(algo, cfg, source + (" with the --set overrides" if overrides else ""))
    return cfg


def schema(algo: str) -> dict[str, Any]:
    return {**RUN_KEYS, **ALGO_KEYS[algo]}


def check(algo: str, cfg: Mapping[str, Any], where: str) -> None:
    """Reject unknown keys (naming the allowed ones) and values of the wrong type."""
    _check_mapping(cfg, schema(algo), where, "")
    from .vec_env import VEC_ENV_KINDS

    if "vec_env" in cfg and cfg["vec_env"] not in VEC_ENV_KINDS:
        raise ConfigError(f"{where}: vec_env={cfg['vec_env']!r} is not known; choose one of {', '.join(VEC_ENV_KINDS)}")
    for key in ("total_timesteps", "num_envs", "torch_threads"):
        if key in cfg and cfg[key] < 1:
            raise ConfigError(f"{where}: {key}={cfg[key]!r} must be >= 1")
    activation = cfg.get("policy_kwargs", {}).get("activation_fn")
    if activation is not None and activation not in ACTIVATIONS:
        raise ConfigError(f"{where}: policy_kwargs.activation_fn={activation!r} is not known; choose one of "
                          f"{', '.join(ACTIVATIONS)}")


def _check_mapping(cfg: Mapping[str, Any], spec: Mapping[str, Any], where: str, prefix: str) -> None:
    for key, value in cfg.items():
        name = prefix + str(key)
        if key not in spec:
            raise ConfigError(f"{where}: unknown key {name!r}; "
                              f"allowed keys{' under ' + prefix[:-1] if prefix else ''}: "
                              f"{', '.join(sorted(spec))}")
        want = spec[key]
        if isinstance(want, dict):
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: {name} must be a mapping with keys {', '.join(sorted(want))}, "
                                  f"got {value!r}")
            _check_mapping(value, want, where, name + ".")
        else:
            _check_value(name, value, want, where)


def _type_names(want: Any) -> str:
    items = want if isinstance(want, tuple) else (want,)
    names = []
    for w in items:
        names.append("number or schedule mapping" if w == "schedule" else "null" if w is type(None) else w.__name__)
    return " or ".join(dict.fromkeys(names))


def _check_value(name: str, value: Any, want: Any, where: str) -> None:
    items = want if isinstance(want, tuple) else (want,)
    for w in items:
        if w == "schedule":
            if isinstance(value, dict):
                check_schedule(name, value, where)
                return
            if isinstance(value, NUMBER) and not isinstance(value, bool):
                return
        elif w is bool:
            if isinstance(value, bool):
                return
        elif isinstance(value, w) and not isinstance(value, bool):
            return
    raise ConfigError(f"{where}: {name}={value!r} has type {type(value).__name__}; expected {_type_names(want)}")


def check_schedule(name: str, value: Mapping[str, Any], where: str = "config") -> None:
    kind = value.get("schedule")
    keys = {"linear": {"schedule", "start", "end"}, "constant": {"schedule", "value"}}
    if kind not in keys:
        raise ConfigError(f"{where}: {name}.schedule={kind!r} is not known; choose one of {', '.join(SCHEDULES)}")
    if set(value) != keys[kind]:
        raise ConfigError(f"{where}: {name} ({kind} schedule) needs exactly the keys {', '.join(sorted(keys[kind]))}; "
                          f"got {', '.join(sorted(value))}")
    for k in keys[kind] - {"schedule"}:
        if isinstance(value[k], bool) or not isinstance(value[k], NUMBER):
            raise ConfigError(f"{where}: {name}.{k}={value[k]!r} must be a number")


def build_schedule(value: Any) -> Any:
    """A number, or an SB3 schedule object (picklable) from a schedule mapping."""
    from stable_baselines3.common.utils import ConstantSchedule, LinearSchedule

    if not isinstance(value, dict):
        return value
    if value["schedule"] == "linear":
        return LinearSchedule(float(value["start"]), float(value["end"]), 1.0)
    return ConstantSchedule(float(value["value"]))


def algo_kwargs(algo: str, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The constructor keywords of the SB3 algorithm: schedules built, activation names resolved."""
    import torch

    out: dict[str, Any] = {}
    for key, want in ALGO_KEYS[algo].items():
        if key not in cfg:
            continue
        value = copy.deepcopy(cfg[key])
        if "schedule" in (want if isinstance(want, tuple) else (want,)):
            value = build_schedule(value)
        if key == "train_freq" and isinstance(value, list):
            value = tuple(value)
        if key == "policy_kwargs" and "activation_fn" in value:
            value["activation_fn"] = getattr(torch.nn, ACTIVATIONS[value["activation_fn"]])
        out[key] = value
    return out

