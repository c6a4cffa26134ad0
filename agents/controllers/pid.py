"""PID per joint (the thesis's baseline): tau = kp e + ki int(e) dt + kd e', e = r - q.

The integrator is the policy's recurrent ``state`` (N, J), zeroed where ``episode_start``;
it is clamped (anti-windup) so ki * int(e) stays within the joint's torque limit.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..policy import BatchPolicy
from .common import PendulumView, policy_settings


@dataclass(frozen=True)
class PIDGains:
    """Per-joint gains (a number or one per joint): kp N m/rad, ki N m/(rad s), kd N m s/rad."""

    kp: Any
    ki: Any
    kd: Any


class PIDPolicy(BatchPolicy):
    def __init__(self, env: Any, **kwargs: Any):
        self.view = PendulumView.of(env, policy="pid")
        gains = asdict(policy_settings(PIDGains, "pid.yaml", kwargs, "pid", section=self.view.platform))
        j = self.view.njoints
        self.kp, self.ki, self.kd = (np.broadcast_to(np.asarray(gains[k], float), (j,)).copy()
                                     for k in ("kp", "ki", "kd"))
        for name, g in (("kp", self.kp), ("ki", self.ki), ("kd", self.kd)):
            if not np.all(np.isfinite(g)) or np.any(g < 0):
                raise ValueError(f"pid {name}={g.tolist()} must be finite and >= 0")
        limit = np.divide(self.view.torque_limits, self.ki, out=np.full(j, np.inf), where=self.ki > 0)
        self.windup = limit

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        q, qd, r, rd, _ = self.view.split(obs)
        n = obs.shape[0]
        if state is None or np.shape(state) != (n, self.view.njoints):
            state = np.zeros((n, self.view.njoints))
        state = np.where(episode_start[:, None], 0.0, state)
        e = r - q
        state = np.clip(state + e * self.view.dt, -self.windup, self.windup)
        torque = self.kp * e + self.ki * state + self.kd * (rd - qd)
        return self.view.normalize(torque), state
