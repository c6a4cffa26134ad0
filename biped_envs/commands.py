"""Velocity commands of the joystick envs: their settings, their env kwargs and the per-row command process.

A command is ``(v_x, v_y, yaw_rate)`` (m/s, m/s, rad/s) in the walking path's frame (x forward). Per row, one of:

* **random** (default): a command drawn uniformly from ``command_range`` (``[[vx_lo, vx_hi], [vy_lo, vy_hi],
  [wz_lo, wz_hi]]``; a zero command, standing still, with probability ``stand_probability``), held for a time
  drawn uniformly from ``command_interval`` (s), then the next one (as MuJoCo Playground's joystick envs resample
  their velocity commands);
* **fixed**: ``command=[vx, vy, wz]`` for the whole episode;
* **scheduled**: ``command_schedule=[[t, vx, vy, wz], ...]``: from time ``t`` (s, increasing, the first at 0) on,
  that command.

Random draws come from the row's own generator (``EpisodeState.rng``), so a row's commands depend only on its seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .validation import check_real

__all__ = ["CommandSettings", "CommandRows", "check_command", "check_command_schedule", "range_overrides"]

AXES = ("vx", "vy", "yaw_rate")


def _pair(name: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value):
        raise ValueError(f"{name}={value!r} must be a [low, high] pair of finite numbers")
    if value[0] > value[1]:
        raise ValueError(f"{name}={list(value)!r} must have low <= high")
    return float(value[0]), float(value[1])


@dataclass(frozen=True)
class CommandSettings:
    """The ``command`` section of a joystick config: ranges of v_x, v_y (m/s) and the yaw rate (rad/s), the hold
    time range (s) and the probability of a zero command (module docstring)."""

    vx: tuple = (0.0, 0.067)
    vy: tuple = (0.0, 0.0)
    yaw_rate: tuple = (0.0, 0.0)
    interval: tuple = (2.0, 6.0)
    stand_probability: float = 0.1

    def __post_init__(self) -> None:
        for axis in AXES:
            object.__setattr__(self, axis, _pair(f"command_range {axis}", getattr(self, axis)))
        object.__setattr__(self, "interval", _pair("command_interval", self.interval))
        if self.interval[0] <= 0.0:
            raise ValueError(f"command_interval={list(self.interval)!r} must be > 0 s")
        check_real("stand_probability", self.stand_probability, low=0.0, high=1.0)

    @property
    def low(self) -> np.ndarray:
        return np.array([getattr(self, a)[0] for a in AXES])

    @property
    def high(self) -> np.ndarray:
        return np.array([getattr(self, a)[1] for a in AXES])


def range_overrides(command_range: Any) -> dict[str, tuple[float, float]]:
    """``command_range`` ``[[vx_lo, vx_hi], [vy_lo, vy_hi], [wz_lo, wz_hi]]`` -> settings overrides."""
    if not isinstance(command_range, (list, tuple)) or len(command_range) != 3:
        raise ValueError(f"command_range={command_range!r} must be [[vx_lo, vx_hi], [vy_lo, vy_hi], [wz_lo, wz_hi]] "
                         "(m/s, m/s, rad/s)")
    return {f"command.{axis}": _pair(f"command_range {axis}", pair) for axis, pair in zip(AXES, command_range)}


def check_command(value: Any, settings: CommandSettings, name: str = "command") -> np.ndarray:
    """A fixed command ``[vx, vy, wz]`` inside the settings' ranges (zero is always allowed: standing)."""
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 3:
        raise ValueError(f"{name}={value!r} must be [vx, vy, yaw_rate] (m/s, m/s, rad/s)")
    out = np.array([check_real(f"{name} {a}", v) for a, v in zip(AXES, value)])
    if np.any(out != 0.0):
        lo, hi = settings.low, settings.high
        for i, axis in enumerate(AXES):
            if not lo[i] - 1e-12 <= out[i] <= hi[i] + 1e-12:
                raise ValueError(f"{name}={list(value)!r}: {axis}={out[i]:g} is outside command_range "
                                 f"[{lo[i]:g}, {hi[i]:g}]")
    return out


def check_command_schedule(value: Any, settings: CommandSettings) -> np.ndarray:
    """``command_schedule`` rows ``[t, vx, vy, wz]`` -> (K, 4): times increasing from 0, commands in range."""
    if not isinstance(value, (list, tuple, np.ndarray)) or not len(value):
        raise ValueError(f"command_schedule={value!r} must be a non-empty list of [t, vx, vy, yaw_rate] rows")
    rows = []
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple, np.ndarray)) or len(row) != 4:
            raise ValueError(f"command_schedule row {i}={row!r} must be [t, vx, vy, yaw_rate]")
        t = check_real(f"command_schedule row {i} t", row[0], low=0.0)
        rows.append([t, *check_command(list(row[1:]), settings, f"command_schedule row {i}")])
    out = np.array(rows)
    if out[0, 0] != 0.0:
        raise ValueError(f"command_schedule starts at t={out[0, 0]:g} s; its first row must be at t=0")
    if np.any(np.diff(out[:, 0]) <= 0.0):
        raise ValueError("command_schedule times must increase strictly")
    return out


class CommandRows:
    """The command of each of ``n`` rows and when it next changes (module docstring)."""

    def __init__(self, settings: CommandSettings, n: int, fixed: np.ndarray | None = None,
                 schedule: np.ndarray | None = None):
        self.settings = settings
        self.fixed = fixed
        self.schedule = schedule
        self.value = np.zeros((n, 3))
        self.next_change = np.zeros(n)

    def _draw(self, rng: np.random.Generator) -> tuple[np.ndarray, float]:
        s = self.settings
        hold = float(rng.uniform(*s.interval))
        if rng.uniform() < s.stand_probability:
            return np.zeros(3), hold
        return rng.uniform(s.low, s.high), hold

    def reset_row(self, row: int, rng: np.random.Generator) -> None:
        self.next_change[row] = 0.0
        self.update(np.array([row]), np.zeros(1), [rng])

    def update(self, rows: np.ndarray, t: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Rows whose command is due at times ``t`` (one per row) take their next one."""
        for row, tt, rng in zip(rows, t, rngs):
            if tt + 1e-9 < self.next_change[row]:
                continue
            if self.fixed is not None:
                self.value[row], self.next_change[row] = self.fixed, math.inf
            elif self.schedule is not None:
                i = int(np.searchsorted(self.schedule[:, 0], tt + 1e-9, side="right")) - 1
                self.value[row] = self.schedule[i, 1:]
                self.next_change[row] = self.schedule[i + 1, 0] if i + 1 < len(self.schedule) else math.inf
            else:
                value, hold = self._draw(rng)
                self.value[row], self.next_change[row] = value, tt + hold
