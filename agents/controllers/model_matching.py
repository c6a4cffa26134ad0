"""Model matching (input-output linearization) for the pendulum platforms.

Thesis (ch. 2.3, eq. 2.5-2.12; docs/sources.md#model-matching), per joint treated as one inverted pendulum:
u = m l^2 [ -(g/l) sin x1 + (k/m) x2 + v ]  (gravity sign for theta from the upward vertical),
so that ydd = v, with the published outer law v = r' + a (r - y), a = 0.8. That closed loop
is ydd + a y = a r + r': undamped, so errors never decay (docs/sources.md#model-matching).

Corrected (default): computed torque through the full model of the platform,
tau = M(q) v + h(q, qd), v = r'' + kd (r' - y') + kp (r - y)  => e'' + kd e' + kp e = 0.
With a free foot (``base="foot"``, ankle prototype or double pendulum) the corrected law clips the
ankle torques to those whose ground reaction keeps the ZMP inside the sole (``zmp_margin`` from the edge).
For the double pendulum, the thesis variant uses the same full-model linearization with
v = r' + a (r - y) per joint.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from biped_envs.validation import check_choice, check_real

from ..policy import BatchPolicy
from .common import PendulumView, policy_settings

VARIANTS = ("corrected", "thesis")


@dataclass(frozen=True)
class ModelMatchingGains:
    """Law variant, the thesis's ``a``, the corrected law's kp (1/s^2), kd (1/s) (one number for every joint, or
    one per joint), the free foot's ZMP margin (m)."""

    variant: str
    a: float
    kp: Any
    kd: Any
    zmp_margin: float


class ModelMatchingPolicy(BatchPolicy):
    def __init__(self, env: Any, **kwargs: Any):
        self.view = PendulumView.of(env, policy="model-matching")
        gains = asdict(policy_settings(ModelMatchingGains, "model_matching.yaml", kwargs, "model-matching",
                                       section=self.view.platform))
        self.variant = check_choice("variant", gains["variant"], VARIANTS)
        self.a = check_real("a", gains["a"], low=0.0)
        self.kp = _joint_gain("kp", gains["kp"], self.view.njoints)
        self.kd = _joint_gain("kd", gains["kd"], self.view.njoints)
        self.zmp_bounds = self.view.zmp_torque_bounds(check_real("zmp_margin", gains["zmp_margin"], low=0.0))

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        view = self.view
        q, qd, r, rd, rdd = view.split(obs)
        if self.variant == "thesis":
            v = rd + self.a * (r - q)
            if view.platform == "AnklePrototype-v0":
                p = view.params
                ml2 = p.mass * p.length ** 2
                torque = ml2 * (-(p.gravity / p.length) * np.sin(q) + (p.friction / p.mass) * qd + v)
                return view.normalize(torque), state
        else:
            v = rdd + self.kd * (rd - qd) + self.kp * (r - q)
        m, h = view.dynamics(q, qd)
        torque = np.einsum("nij,nj->ni", m, v) + h
        if self.zmp_bounds is not None:  # free foot: never ask for a torque the sole cannot react
            torque = np.clip(torque, *self.zmp_bounds)
        return view.normalize(torque), state


def _joint_gain(name: str, value: Any, njoints: int) -> float | np.ndarray:
    """A gain >= 0 for every joint (a number) or one per joint (a sequence of ``njoints`` numbers)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        gains = [check_real(f"{name}[{i}]", v, low=0.0) for i, v in enumerate(value)]
        if len(gains) != njoints:
            raise ValueError(f"{name}={list(value)!r} must hold one gain per joint ({njoints})")
        return np.asarray(gains, dtype=float)
    return check_real(name, value, low=0.0)
