"""LQR on the linearized pendulum models, with the nonlinear model as feed-forward.

Double pendulum: (A, B) of thesis eq. 2.18 (docs/sources.md#double-pendulum) in absolute angles x = [t1, t1d, t2, t2d]
and generalized forces u (tau = T^T u). Ankle prototype: one SIP per plane,
A = [[0, 1], [g/l, -k/m]], B = [0, 1/(m l^2)] (docs/sources.md#single-pendulum). K = R^-1 B^T P with P from the
continuous algebraic Riccati equation (``scipy.linalg.solve_continuous_are``).
Law: tau = M(r) r'' + h(r, r') - K (x - x_r): the feed-forward holds the reference, LQR
rejects the deviation; with r = 0 (balance) it is the plain regulator u = -K x.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_continuous_are

from biped_envs.robots.dip import linear_model

from ..policy import BatchPolicy
from .common import PendulumView, policy_settings
from .dynamics import T_ABS, sip_linearization


@dataclass(frozen=True)
class LQRWeights:
    """State weights ``q`` (per [angle, rate] of each link) and the input weight ``r``."""

    q: Any
    r: float


def lqr_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """K = R^-1 B^T P, P solving A^T P + P A - P B R^-1 B^T P + Q = 0."""
    p = solve_continuous_are(a, b, q, r)
    return np.linalg.solve(r, b.T @ p)


class LQRPolicy(BatchPolicy):
    def __init__(self, env: Any, **kwargs: Any):
        self.view = PendulumView.of(env, policy="lqr")
        gains = asdict(policy_settings(LQRWeights, "lqr.yaml", kwargs, "lqr", section=self.view.platform))
        qw = np.asarray(gains["q"], float)
        rw = float(gains["r"])
        if np.any(qw < 0) or rw <= 0:
            raise ValueError(f"lqr q={qw.tolist()} must be >= 0 and r={rw} > 0")
        p = self.view.params
        if self.view.platform == "DoublePendulum-v0":
            a, b = linear_model(p)
            self.k = lqr_gain(a, b, np.diag(qw), rw * np.eye(2))      # (2, 4) on absolute state
        else:
            a, b = sip_linearization(p.mass, p.length, p.gravity, p.damping)
            self.k = lqr_gain(a, b, np.diag(qw), np.array([[rw]]))    # (1, 2), same for both planes
        self.closed_loop_eigenvalues = np.linalg.eigvals(a - b @ self.k)

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        view = self.view
        q, qd, r, rd, rdd = view.split(obs)
        m, h = view.dynamics(r, rd)
        feedforward = np.einsum("nij,nj->ni", m, rdd) + h
        if view.platform == "DoublePendulum-v0":
            x = np.stack([q @ T_ABS.T, qd @ T_ABS.T], axis=2).reshape(-1, 4)      # [t1, t1d, t2, t2d]
            xr = np.stack([r @ T_ABS.T, rd @ T_ABS.T], axis=2).reshape(-1, 4)
            u = -(x - xr) @ self.k.T                                            # generalized forces
            feedback = u @ T_ABS                                                # tau = T^T u
        else:
            k = self.k[0]
            feedback = -(k[0] * (q - r) + k[1] * (qd - rd))
        return view.normalize(feedforward + feedback), state
