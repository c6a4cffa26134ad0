"""Reference trajectories over a batch: set-point schedules with smooth transitions.

A schedule is a start value r0 (N, J), switch times t_k (N, K) and increments d_k (N, K, J).
The reference is r(t) = r0 + sum_k d_k s(t - t_k) with a unit transition s:

* ``"filtered"``: the set-point steps seen through a motor model M(s) = w^2 / (s + w)^2
  (critically damped second order; thesis §2.3: theta_r is the output of the identified
  motor model M(s) = theta_r / theta_ref; its parameters are not published, so w is EST
  from config): s(t) = 1 - (1 + w t) e^{-w t}, s' = w^2 t e^{-w t}, s'' = w^2 (1 - w t) e^{-w t}.
* ``"min_jerk"``: minimum-jerk transitions of duration T (Flash & Hogan 1985):
  s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - t_k)/T clipped to [0, 1].

Both give the reference and its first two derivatives, so a controller and an RL agent see
the same (r, r', r'') in their observation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Switch times beyond this (s) never happen; used in place of inf to keep the basis finite.
NEVER = 1.0e9

REFERENCE_KINDS = ("thesis_steps", "thesis_smooth", "min_jerk", "random")


@dataclass
class Schedule:
    """Batched set-point schedule. Shapes: r0 (N, J), times (N, K), deltas (N, K, J)."""

    r0: np.ndarray
    times: np.ndarray
    deltas: np.ndarray
    transition: str          # "filtered" or "min_jerk"
    rate: float              # motor-model bandwidth w (rad/s) or 1 / transition duration (1/s)

    def evaluate(self, t: np.ndarray,
                 rows: np.ndarray | slice = slice(None)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference, velocity and acceleration (each (n, J)) at times t (n,) for ``rows``.

        Switch times may be ``inf`` (never); they are clipped to :data:`NEVER` so the basis stays finite.
        """
        dt = self._elapsed(t, rows)
        basis = np.empty((dt.shape[0], 3, dt.shape[1]))
        if self.transition == "filtered":
            w = self.rate
            on, x, decay = self._filtered_decay(dt)
            e = decay * on
            wx = w * x
            basis[:, 0] = on - (1.0 + wx) * e
            basis[:, 1] = (w * w) * x * e
            basis[:, 2] = (w * w) * (1.0 - wx) * e
        else:
            inv = self.rate
            tau = np.clip(dt * inv, 0.0, 1.0)
            tau2 = tau * tau
            inside = (tau > 0.0) & (tau < 1.0)
            one_minus = 1.0 - tau
            basis[:, 0] = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2)
            basis[:, 1] = (30.0 * inv) * tau2 * one_minus * one_minus * inside
            basis[:, 2] = (60.0 * inv * inv) * tau * one_minus * (1.0 - 2.0 * tau) * inside
        out = np.einsum("nsk,nkj->nsj", basis, self.deltas[rows])
        return self.r0[rows] + out[:, 0], out[:, 1], out[:, 2]


    def _elapsed(self, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """t - t_k (n, K), switch times clipped to :data:`NEVER`."""
        return t[:, None] - np.minimum(self.times[rows], NEVER)

    def _filtered_decay(self, dt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(on = dt > 0, x = dt * on, exp(-w x)) of the ``"filtered"`` transition at elapsed times dt."""
        on = dt > 0.0
        x = dt * on
        return on, x, np.exp(-self.rate * x)

    def decay(self, t: np.ndarray) -> np.ndarray:
        """exp(-w x) (N, K), x = max(t - t_k, 0), of a ``"filtered"`` schedule at times t (N,): the one
        transcendental of :meth:`evaluate`, for a compiled kernel that evaluates the rest row by row
        (:func:`biped_envs.kernels.pendulum_step`) with the same bits."""
        return self._filtered_decay(self._elapsed(t))[2]


def thesis_step_setpoints(amplitude: float, period: float, duration: float, njoints: int,
                          joint_lag: float) -> tuple[np.ndarray, np.ndarray]:
    """The thesis's ankle test (§3.3.2.3, §4.3): steps between +amplitude and -amplitude.

    Starts at 0, steps to +A at t = 0, then alternates sign every ``period`` until ``duration``.
    Joint j's schedule lags by j * joint_lag (so the two planes do not move in lockstep).
    Returns set points (K+1, J) and switch times (K, J).
    """
    base = np.arange(0.0, duration - 1e-9, period)
    values = amplitude * np.where(np.arange(base.size) % 2 == 0, 1.0, -1.0)
    setpoints = np.zeros((base.size + 1, njoints))
    setpoints[1:] = values[:, None]
    times = base[:, None] + joint_lag * np.arange(njoints)[None, :]
    return setpoints, times


def interleave_joints(setpoints: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Turn per-joint schedules (K+1, J) / (K, J) into one joint-separable schedule with K*J
    switches, each moving one joint: returns set points (K*J+1, J) and times (K*J,)."""
    k, j = times.shape
    order = np.argsort(times.ravel(), kind="stable")
    flat_t = times.ravel()[order]
    joint_of = np.tile(np.arange(j), k)[order]
    step_of = np.repeat(np.arange(k), j)[order]
    pts = [setpoints[0].copy()]
    cur = setpoints[0].copy()
    for jj, kk in zip(joint_of, step_of):
        cur = cur.copy()
        cur[jj] = setpoints[kk + 1, jj]
        pts.append(cur)
    return np.array(pts), flat_t


def random_setpoints(rng: np.random.Generator, low: np.ndarray, high: np.ndarray, count: int,
                     hold: float) -> tuple[np.ndarray, np.ndarray]:
    """Seeded random set points uniform in [low, high] (per joint), switching every ``hold`` s."""
    pts = rng.uniform(low, high, size=(count + 1, low.size))
    times = hold * np.arange(count, dtype=float)
    return pts, times
