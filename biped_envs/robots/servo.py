"""The normalized position servo's mapping between MuJoCo ``ctrl`` and joint targets.

A servo of :mod:`biped_envs.robots.actuation` maps ctrl in [-1, 1] affinely onto its joint's range:
q_target = mid + half * ctrl, mid = (lo + hi) / 2, half = (hi - lo) / 2; so ctrl = (q_target - mid) / half.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class ServoMap:
    """Per actuator (model order): its joint's name, range [lower, upper], mid-point and half-range (rad)."""

    joints: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel) -> "ServoMap":
        """The mapping of every actuator of ``model`` (each drives one joint, ``actuator_trnid``)."""
        jids = model.actuator_trnid[:, 0]
        lo, hi = model.jnt_range[jids].T
        return cls(tuple(model.joint(int(j)).name for j in jids), lo.copy(), hi.copy())

    @property
    def mid(self) -> np.ndarray:
        return 0.5 * (self.lower + self.upper)

    @property
    def half(self) -> np.ndarray:
        return 0.5 * (self.upper - self.lower)

    def ctrl(self, target: np.ndarray) -> np.ndarray:
        """Normalized ctrl (..., nu) of joint targets (..., nu) (rad)."""
        return (target - self.mid) / self.half

    def target(self, ctrl: np.ndarray) -> np.ndarray:
        """Joint targets (rad) of normalized ctrl."""
        return self.mid + self.half * ctrl


def holding_ctrl(model: mujoco.MjModel, qpos: np.ndarray, actuation: str) -> np.ndarray:
    """The normalized ctrl that holds ``qpos``: servo targets at its joint angles for ``actuation="position"``,
    zero torque for motors."""
    if actuation != "position":
        return np.zeros(model.nu)
    servo = ServoMap.of(model)
    return servo.ctrl(qpos[model.jnt_qposadr[model.actuator_trnid[:, 0]]])
