"""Frozen task settings loaded from ``configs/envs/*.yaml`` (unknown keys are rejected)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from ..config import ConfigError, from_mapping, load_yaml
from ..validation import check_int, check_positive, check_real


@dataclass(frozen=True)
class ReferenceSettings:
    amplitude_deg: float = 10.0
    period: float = 2.0
    joint_lag: float = 0.0
    motor_bandwidth: float = 6.0
    min_jerk_duration: float = 1.0
    random_low_deg: tuple = (-10.0, -10.0)
    random_high_deg: tuple = (10.0, 10.0)
    free_foot_low_deg: tuple = ()     # random/min_jerk set points when the foot stands free (base="foot")
    free_foot_high_deg: tuple = ()
    random_count: int = 4
    smooth_ankle_deg: tuple = ()
    smooth_hip_deg: tuple = ()
    smooth_times: tuple = ()

    def __post_init__(self) -> None:
        check_int("random_count", self.random_count, low=1)
        for name in ("motor_bandwidth", "min_jerk_duration", "period"):
            check_positive(name, getattr(self, name))
        check_real("amplitude_deg", self.amplitude_deg)
        check_real("joint_lag", self.joint_lag, low=0.0)


@dataclass(frozen=True)
class PushSettings:
    body: str = ""
    impulse: tuple = (1.0, 2.0)
    duration: float = 0.1
    interval: tuple = (2.0, 4.0)
    directions: tuple = (0.0, 360.0)

    def __post_init__(self) -> None:
        for name in ("impulse", "interval", "directions"):
            pair = getattr(self, name)
            if not isinstance(pair, (list, tuple)):
                raise ValueError(f"push {name}={pair!r} must be a [low, high] pair of numbers")
            if len(pair) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair):
                raise ValueError(f"push {name}={pair!r} must be a [low, high] pair of numbers")
            if not all(math.isfinite(v) for v in pair):
                raise ValueError(f"push {name}={list(pair)!r} must be finite")
            if pair[0] > pair[1]:
                raise ValueError(f"push {name}={list(pair)!r} must have low <= high")
        check_real("push impulse low", self.impulse[0], low=0.0)
        check_real("push interval low", self.interval[0], low=0.0, low_open=True)
        check_positive("push duration", self.duration)


@dataclass(frozen=True)
class TaskSettings:
    timestep: float = 0.002
    frame_skip: int = 5
    episode_seconds: float = 10.0
    reset_noise_deg: float = 0.5
    balance_tilt_deg: float = 5.0
    fall_deg: float = 20.0
    foot_tip_deg: float = 10.0
    min_normal_force_fraction: float = 0.05
    reference: ReferenceSettings = field(default_factory=ReferenceSettings)
    reward_weights: Mapping[str, float] = field(default_factory=dict)
    reward_scales: Mapping[str, float] = field(default_factory=dict)
    push: PushSettings = field(default_factory=PushSettings)

    def __post_init__(self) -> None:
        check_positive("timestep", self.timestep)
        check_int("frame_skip", self.frame_skip, low=1)
        check_positive("episode_seconds", self.episode_seconds)


REWARD_TERMS = ("tracking", "zmp_margin", "zmp_outside", "control", "alive")
REWARD_SCALES = ("tracking_deg", "zmp_margin")


def load_task_settings(path: str, overrides: Mapping[str, Any] | None = None) -> TaskSettings:
    """Read a task YAML file into :class:`TaskSettings`; ``overrides`` replace top-level scalars."""
    data = dict(load_yaml(path))
    data.update(overrides or {})
    where = str(path)
    nested = {}
    for key, cls in (("reference", ReferenceSettings), ("push", PushSettings)):
        raw = data.pop(key, {}) or {}
        if not isinstance(raw, dict):
            raise ConfigError(f"{where}: {key} must be a mapping")
        raw = {k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()}
        try:
            nested[key] = from_mapping(cls, raw, f"{where}:{key}")
        except ConfigError:
            raise
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{where}:{key}: {exc}") from exc
    for key, allowed in (("reward_weights", REWARD_TERMS), ("reward_scales", REWARD_SCALES)):
        raw = data.pop(key, None)
        if not isinstance(raw, dict):
            raise ConfigError(f"{where}: {key} must be a mapping with keys {', '.join(allowed)}")
        missing = sorted(set(allowed) - set(raw))
        extra = sorted(set(raw) - set(allowed))
        if missing or extra:
            raise ConfigError(f"{where}: {key} has unknown {extra} / missing {missing}; allowed: {', '.join(allowed)}")
        for k, v in raw.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ConfigError(f"{where}: {key}.{k}={v!r} must be a number")
        nested[key] = {k: float(v) for k, v in raw.items()}
    settings = from_mapping(TaskSettings, {**data, **nested}, where)
    return settings
