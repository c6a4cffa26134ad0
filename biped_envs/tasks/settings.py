"""Frozen task settings loaded from ``configs/envs/*.yaml`` (unknown keys are rejected)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from ..config import number_table_field, section_field
from ..pushes import PushSettings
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
class BaseTaskSettings:
    """Settings every task config has (physics step, control rate, episode, resets, rewards, pushes)."""

    timestep: float = 0.002
    frame_skip: int = 5
    episode_seconds: float = 10.0
    reset_noise_deg: float = 0.5
    min_normal_force_fraction: float = 0.05
    reward_weights: Mapping[str, float] = field(default_factory=dict)
    reward_scales: Mapping[str, float] = field(default_factory=dict)
    push: PushSettings = section_field(PushSettings)

    def __post_init__(self) -> None:
        check_positive("timestep", self.timestep)
        check_int("frame_skip", self.frame_skip, low=1)
        check_positive("episode_seconds", self.episode_seconds)
        check_real("reset_noise_deg", self.reset_noise_deg, low=0.0)
        check_real("min_normal_force_fraction", self.min_normal_force_fraction, low=0.0)
        for k, v in self.reward_scales.items():
            check_positive(f"reward_scales.{k}", v)


REWARD_TERMS = ("tracking", "zmp_margin", "zmp_outside", "capture_margin", "zmp_shaping", "control", "alive")
REWARD_SCALES = ("tracking_deg", "zmp_margin", "capture_margin")


@dataclass(frozen=True)
class TaskSettings(BaseTaskSettings):
    """The pendulum tasks' settings (configs/envs/ankle_prototype.yaml, double_pendulum.yaml)."""

    balance_tilt_deg: float = 5.0
    free_foot_tilt_deg: float | None = None   # balance task on base="foot" (None: balance_tilt_deg)
    fall_deg: float = 20.0
    foot_tip_deg: float = 10.0
    shaping_gamma: float = 0.99     # gamma of the potential-based ZMP shaping (the agent's discount)
    reference: ReferenceSettings = section_field(ReferenceSettings)
    reward_weights: Mapping[str, float] = number_table_field(REWARD_TERMS)
    reward_scales: Mapping[str, float] = number_table_field(REWARD_SCALES)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.free_foot_tilt_deg is not None:
            check_real("free_foot_tilt_deg", self.free_foot_tilt_deg, low=0.0)
        check_real("shaping_gamma", self.shaping_gamma, low=0.0, high=1.0)
