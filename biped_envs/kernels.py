"""Compiled per-step kernels (optional): one fused pass over the rows of a batch instead of dozens of
NumPy calls, for the tasks whose per-step work is a few arithmetic operations per row.

The kernels compute exactly what the tasks' NumPy implementations compute (which stay in place as the
reference and the fallback), with the same operations in the same order on IEEE doubles, so every
result matches bit for bit except where a transcendental function is involved: LLVM's ``exp``,
``expm1`` and ``atan2`` (numba) and NumPy's SIMD versions differ by at most one unit in the last
place on a few percent of arguments (measured, x86-64 AVX-512, numba 0.68 / NumPy 2.4). Single env
and vector env rows always go through the same implementation, so they stay bit-identical to each
other either way.

Compiled with numba when it is installed (the ``fast`` extra) and not disabled by the environment
variable ``BIPED_ENVS_NUMBA=0``; :data:`AVAILABLE` says which.
"""

from __future__ import annotations

import math
import os

import numpy as np

try:  # optional dependency
    if os.environ.get("BIPED_ENVS_NUMBA", "1") == "0":
        raise ImportError("disabled by BIPED_ENVS_NUMBA=0")
    import numba
except ImportError:  # pragma: no cover - depends on the installation
    numba = None

#: True when the kernels are compiled (numba importable and not disabled)
AVAILABLE: bool = numba is not None

#: transition codes of :class:`~biped_envs.references.Schedule` for the kernels
FILTERED, MIN_JERK = 0, 1

#: columns of the pendulum kernel's float block (after the J tracking errors: the 5 reward parts, the reward)
PENDULUM_TERMS = ("tracking", "zmp_margin", "zmp_outside", "control", "alive")


def _jit(fn):
    return numba.njit(cache=True, nogil=True)(fn) if numba is not None else fn


@_jit
def _maximum(a: float, b: float) -> float:
    """``np.maximum`` of two scalars (NaN propagates, a tie returns ``a``)."""
    return a if (a >= b or a != a) else b


@_jit
def _minimum(a: float, b: float) -> float:
    """``np.minimum`` of two scalars (NaN propagates, a tie returns ``a``)."""
    return a if (a <= b or a != a) else b


@_jit
def _reference_row(i: int, ti: float, r0: np.ndarray, times: np.ndarray, deltas: np.ndarray, transition: int,
                   rate: float, never: float, decay: np.ndarray, out: np.ndarray, col: int) -> None:
    """Row i of :meth:`Schedule.evaluate` at time ti: r, r', r'' (J each) into ``out[i, col:col + 3J]``.
    r(t) = r0 + sum_k d_k s(t - t_k); the basis s, s', s'' as in :mod:`biped_envs.references`. For the
    ``"filtered"`` transition ``decay`` holds exp(-w max(t - t_k, 0)) (NumPy's, :meth:`Schedule.decay`), so
    the reference has NumPy's bits."""
    nk, nj = times.shape[1], r0.shape[1]
    for j in range(nj):
        out[i, col + j] = 0.0
        out[i, col + nj + j] = 0.0
        out[i, col + 2 * nj + j] = 0.0
    for k in range(nk):
        tk = times[i, k]
        dt = ti - (tk if tk <= never else never)
        if transition == FILTERED:
            w = rate
            on = 1.0 if dt > 0.0 else 0.0
            x = dt * on
            e = decay[i, k] * on
            wx = w * x
            b0 = on - (1.0 + wx) * e
            b1 = (w * w) * x * e
            b2 = (w * w) * (1.0 - wx) * e
        else:
            inv = rate
            tau = _minimum(_maximum(dt * inv, 0.0), 1.0)
            tau2 = tau * tau
            inside = 1.0 if (tau > 0.0 and tau < 1.0) else 0.0
            om = 1.0 - tau
            b0 = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2)
            b1 = (30.0 * inv) * tau2 * om * om * inside
            b2 = (60.0 * inv * inv) * tau * om * (1.0 - 2.0 * tau) * inside
        for j in range(nj):
            d = deltas[i, k, j]
            out[i, col + j] += b0 * d
            out[i, col + nj + j] += b1 * d
            out[i, col + 2 * nj + j] += b2 * d
    for j in range(nj):
        out[i, col + j] = r0[i, j] + out[i, col + j]


@_jit
def pendulum_step(sd: np.ndarray, action: np.ndarray, t: np.ndarray, qqd_idx: np.ndarray,
                  r0: np.ndarray, times: np.ndarray, deltas: np.ndarray, transition: int, rate: float,
                  never: float, decay: np.ndarray, free_foot: bool, cols: np.ndarray, fixed_sole: np.ndarray, min_fz: float,
                  half_length: float, half_width: float, tracking_scale: float, margin_scale: float,
                  weights: np.ndarray, cos_tip: float, no_support: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference, observation and evaluation of :class:`~biped_envs.tasks.pendulum.PendulumTask` for all rows.

    ``cols``: sensordata columns (contact or force-plate force start, torque start, point start, sole
    position, sole x axis, sole z axis). Returns (obs (n, 5J), float block (n, 4 + J + 6): zmp x, y,
    margin, normal force, tracking errors (J), the weighted reward parts (tracking, zmp_margin,
    zmp_outside, control, alive), reward; bool block (n, 3): zmp valid, foot tipping, foot tipped).
    ``decay``: :meth:`Schedule.decay` at t for a ``"filtered"`` schedule (unused otherwise).
    Each quantity is the one of the NumPy implementation (ZMP from the wrench, Vukobratovic & Borovac
    2004; margin to the sole rectangle; Gaussian and bounded kernels), computed in the same order.
    """
    n = sd.shape[0]
    nj = qqd_idx.shape[0] // 2
    nu = action.shape[1]
    obs = np.empty((n, 5 * nj))
    f = np.empty((n, 4 + nj + 6))
    b = np.zeros((n, 3), dtype=np.bool_)
    cf, ct, cp, cpos, cx, cz = cols[0], cols[1], cols[2], cols[3], cols[4], cols[5]
    for i in range(n):
        for j in range(2 * nj):
            obs[i, j] = sd[i, qqd_idx[j]]
        _reference_row(i, t[i], r0, times, deltas, transition, rate, never, decay, obs, 2 * nj)
        # tracking: mean over the joints of exp(-(e / scale)^2), summed joint by joint
        track = 0.0
        for j in range(nj):
            err = obs[i, j] - obs[i, 2 * nj + j]
            f[i, 4 + j] = err
            z = err / tracking_scale
            k = math.exp(-(z * z))
            track = k if j == 0 else track + k
        track = track / nj
        # ZMP of the ground wrench about the point O (contact point, or the fixed sole centre)
        f0, f1, fz = sd[i, cf], sd[i, cf + 1], sd[i, cf + 2]
        t0, t1 = sd[i, ct], sd[i, ct + 1]
        if free_foot:
            o0, o1, o2 = sd[i, cp], sd[i, cp + 1], sd[i, cp + 2]
        else:
            o0, o1, o2 = fixed_sole[0], fixed_sole[1], fixed_sole[2]
        valid = (fz >= min_fz) and (fz > 0.0)
        inv = 1.0 / fz if valid else 0.0
        zx = o0 - (t1 + o2 * f0) * inv
        zy = (t0 - o2 * f1) * inv + o1
        if free_foot:
            heading = math.atan2(sd[i, cx + 1], sd[i, cx])
            d0, d1 = zx - sd[i, cpos], zy - sd[i, cpos + 1]
            c, s = math.cos(heading), math.sin(heading)
            lx = c * d0 + s * d1
            ly = -s * d0 + c * d1
            b[i, 2] = sd[i, cz + 2] < cos_tip
        else:
            lx, ly = zx - fixed_sole[0], zy - fixed_sole[1]
        qx = abs(lx - 0.0) - half_length
        qy = abs(ly) - half_width
        outside = math.hypot(_maximum(qx, 0.0), _maximum(qy, 0.0))
        margin = -(outside + _minimum(_maximum(qx, qy), 0.0)) if valid else no_support
        f[i, 0], f[i, 1], f[i, 2], f[i, 3] = zx, zy, margin, fz
        b[i, 0] = valid
        b[i, 1] = margin < 0.0
        ctrl = 0.0
        for j in range(nu):
            a2 = action[i, j] * action[i, j]
            ctrl = a2 if j == 0 else ctrl + a2
        ctrl = ctrl / nu
        base = 4 + nj
        p0 = weights[0] * track
        p1 = weights[1] * -math.expm1(-_maximum(margin, 0.0) / margin_scale)
        p2 = weights[2] * _maximum(-margin, 0.0)
        p3 = weights[3] * ctrl
        p4 = weights[4] * 1.0
        f[i, base], f[i, base + 1], f[i, base + 2], f[i, base + 3], f[i, base + 4] = p0, p1, p2, p3, p4
        f[i, base + 5] = p0 + p1 + p2 + p3 + p4
    return obs, f, b


@_jit
def diverged(state: np.ndarray, sensordata: np.ndarray, t: np.ndarray, max_clock_error: float, qvel_start: int,
             qvel_stop: int, max_speed: float) -> np.ndarray:
    """Rows (N,) whose state or sensors hold a non-finite value, whose clock ``state[:, 0]`` is off t by
    ``max_clock_error`` or more, or whose joint speed (``state[:, qvel_start:qvel_stop]``) reaches
    ``max_speed`` or is NaN: :meth:`biped_envs.core.BatchCore._diverged`, entry by entry."""
    n = state.shape[0]
    out = np.empty(n, dtype=np.bool_)
    for i in range(n):
        bad = not abs(state[i, 0] - t[i]) < max_clock_error
        for j in range(state.shape[1]):
            if not math.isfinite(state[i, j]):
                bad = True
        for j in range(sensordata.shape[1]):
            if not math.isfinite(sensordata[i, j]):
                bad = True
        for j in range(qvel_start, qvel_stop):
            if not abs(state[i, j]) < max_speed:
                bad = True
        out[i] = bad
    return out


@_jit
def clip_action(action: np.ndarray) -> tuple[np.ndarray, bool]:
    """(float64 copy of a (N, nu) action clipped to [-1, 1], every entry finite): the clip of
    :meth:`biped_envs.core.BatchCore.check_action` (``minimum(., 1)`` then ``maximum(., -1)``)."""
    n, m = action.shape
    out = np.empty((n, m))
    finite = True
    for i in range(n):
        for j in range(m):
            a = np.float64(action[i, j])
            if not math.isfinite(a):
                finite = False
            out[i, j] = _maximum(_minimum(a, 1.0), -1.0)
    return out, finite
