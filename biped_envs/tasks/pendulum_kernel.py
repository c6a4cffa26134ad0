"""The compiled step of :class:`~biped_envs.tasks.pendulum.PendulumTask`: reference, observation and evaluation
of every row in one pass (the task's NumPy methods are the reference; :mod:`biped_envs.kernels` says how
the two agree).

Named inputs: :data:`COLUMNS` (the sensordata columns the step reads), :data:`CONSTANTS` (thresholds, scales,
weights), the reference schedule's arrays by name; named outputs: the observation and one :func:`outputs_dtype`
record per row (ZMP, margin, flags, tracking errors, weighted reward terms).

Per row: the reference r(t) = r0 + sum_k d_k s(t - t_k) and its two derivatives (:mod:`biped_envs.references`);
the ZMP of the ground wrench about the point O (the contact point, or the clamped sole centre):
p_x = O_x - (tau_y + O_z f_x) / f_z, p_y = O_y + (tau_x - O_z f_y) / f_z (Vukobratovic & Borovac 2004);
its signed margin to the sole rectangle (in the sole frame); the reward terms of :data:`TERMS`: the mean over
the joints of exp(-(e / s)^2), 1 - exp(-max(m, 0) / s), max(-m, 0), the mean squared action, 1.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..kernels import jit, maximum, minimum, record

#: the reward terms the kernel computes, in summation order (the task runs its NumPy path when another term
#: of :data:`biped_envs.tasks.pendulum.REWARD_ORDER` has a weight)
TERMS = ("tracking", "zmp_margin", "zmp_outside", "control", "alive")

#: transition codes of :class:`~biped_envs.references.Schedule`
FILTERED, MIN_JERK = 0, 1

#: start columns in sensordata: ground force, torque, point (contact sensor of a free foot, else the force
#: plate; ``point`` unused for the plate), sole position, sole x axis, sole z axis
COLUMNS = np.dtype([("force", np.int64), ("torque", np.int64), ("point", np.int64), ("sole_pos", np.int64),
                    ("sole_x", np.int64), ("sole_z", np.int64)], align=True)

#: the step's constants: free foot (else the clamped one at ``fixed_sole``), the contact threshold (N), sole
#: half length and width (m), the tracking scale (rad) and ZMP-margin scale (m), cos of the foot-tip angle,
#: the margin without support, and the weight of each of :data:`TERMS` (``w_<term>``)
CONSTANTS = np.dtype([("free_foot", np.bool_), ("fixed_sole", np.float64, (3,)), ("min_fz", np.float64),
                      ("half_length", np.float64), ("half_width", np.float64), ("tracking_scale", np.float64),
                      ("margin_scale", np.float64), ("cos_tip", np.float64), ("no_support", np.float64)]
                     + [(f"w_{term}", np.float64) for term in TERMS], align=True)

#: the read-outs of :func:`outputs_dtype` that are info entries under their own name, in the info's order
READOUTS = ("zmp", "zmp_valid", "zmp_margin", "tracking_error", "foot_tipping", "normal_force")


def outputs_dtype(njoints: int) -> np.dtype:
    """The per-row outputs of :func:`pendulum_step` for ``njoints`` joints: :data:`READOUTS`, ``foot_tipped``
    (free foot), the reward and each weighted term ``reward_<term>``."""
    return np.dtype([("zmp", np.float64, (2,)), ("zmp_valid", np.bool_), ("zmp_margin", np.float64),
                     ("tracking_error", np.float64, (njoints,)), ("foot_tipping", np.bool_),
                     ("normal_force", np.float64), ("foot_tipped", np.bool_), ("reward", np.float64)]
                    + [(f"reward_{term}", np.float64) for term in TERMS], align=True)


def constants(**values: Any) -> np.ndarray:
    """The :data:`CONSTANTS` record (every field by name)."""
    return record(CONSTANTS, **values)


def columns(**values: Any) -> np.ndarray:
    """The :data:`COLUMNS` record (every field by name)."""
    return record(COLUMNS, **values)


@jit
def reference_row(i: int, ti: float, r0: np.ndarray, times: np.ndarray, deltas: np.ndarray, transition: int,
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
            tau = minimum(maximum(dt * inv, 0.0), 1.0)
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


@jit
def pendulum_step(sd: np.ndarray, action: np.ndarray, t: np.ndarray, qqd_idx: np.ndarray, r0: np.ndarray,
                  times: np.ndarray, deltas: np.ndarray, transition: int, rate: float, never: float,
                  decay: np.ndarray, cols: np.ndarray, consts: np.ndarray, obs: np.ndarray, out: np.ndarray) -> None:
    """Write every row's observation ``obs`` (n, 5J: q, q', r, r', r'') and outputs ``out`` (n,
    :func:`outputs_dtype`) after a step ending with sensordata ``sd`` at times ``t``.

    ``qqd_idx``: the 2J sensordata columns of the joint angles, then velocities; ``r0, times, deltas,
    transition, rate``: the rows' :class:`~biped_envs.references.Schedule`, times clamped to ``never``;
    ``decay``: :meth:`Schedule.decay` at t for a ``"filtered"`` schedule (unused otherwise); ``cols``,
    ``consts``: the :data:`COLUMNS` and :data:`CONSTANTS` records.
    """
    c = cols[0]
    k = consts[0]
    n = sd.shape[0]
    nj = qqd_idx.shape[0] // 2
    nu = action.shape[1]
    cf, ct, cp = c.force, c.torque, c.point
    for i in range(n):
        o = out[i]
        for j in range(2 * nj):
            obs[i, j] = sd[i, qqd_idx[j]]
        reference_row(i, t[i], r0, times, deltas, transition, rate, never, decay, obs, 2 * nj)
        # tracking: mean over the joints of exp(-(e / scale)^2), summed joint by joint
        track = 0.0
        for j in range(nj):
            err = obs[i, j] - obs[i, 2 * nj + j]
            o.tracking_error[j] = err
            z = err / k.tracking_scale
            g = math.exp(-(z * z))
            track = g if j == 0 else track + g
        track = track / nj
        # ZMP of the ground wrench about the point O (contact point, or the fixed sole centre)
        f0, f1, fz = sd[i, cf], sd[i, cf + 1], sd[i, cf + 2]
        t0, t1 = sd[i, ct], sd[i, ct + 1]
        if k.free_foot:
            o0, o1, o2 = sd[i, cp], sd[i, cp + 1], sd[i, cp + 2]
        else:
            o0, o1, o2 = k.fixed_sole[0], k.fixed_sole[1], k.fixed_sole[2]
        valid = (fz >= k.min_fz) and (fz > 0.0)
        inv = 1.0 / fz if valid else 0.0
        zx = o0 - (t1 + o2 * f0) * inv
        zy = (t0 - o2 * f1) * inv + o1
        if k.free_foot:
            heading = math.atan2(sd[i, c.sole_x + 1], sd[i, c.sole_x])
            d0, d1 = zx - sd[i, c.sole_pos], zy - sd[i, c.sole_pos + 1]
            cs, sn = math.cos(heading), math.sin(heading)
            lx = cs * d0 + sn * d1
            ly = -sn * d0 + cs * d1
            o.foot_tipped = sd[i, c.sole_z + 2] < k.cos_tip
        else:
            lx, ly = zx - k.fixed_sole[0], zy - k.fixed_sole[1]
            o.foot_tipped = False
        # signed margin to the sole rectangle (positive inside)
        qx = abs(lx - 0.0) - k.half_length
        qy = abs(ly) - k.half_width
        outside = math.hypot(maximum(qx, 0.0), maximum(qy, 0.0))
        margin = -(outside + minimum(maximum(qx, qy), 0.0)) if valid else k.no_support
        o.zmp[0], o.zmp[1] = zx, zy
        o.zmp_margin = margin
        o.normal_force = fz
        o.zmp_valid = valid
        o.foot_tipping = margin < 0.0
        ctrl = 0.0
        for j in range(nu):
            a2 = action[i, j] * action[i, j]
            ctrl = a2 if j == 0 else ctrl + a2
        ctrl = ctrl / nu
        p0 = k.w_tracking * track
        p1 = k.w_zmp_margin * -math.expm1(-maximum(margin, 0.0) / k.margin_scale)
        p2 = k.w_zmp_outside * maximum(-margin, 0.0)
        p3 = k.w_control * ctrl
        p4 = k.w_alive * 1.0
        o.reward_tracking, o.reward_zmp_margin, o.reward_zmp_outside = p0, p1, p2
        o.reward_control, o.reward_alive = p3, p4
        o.reward = p0 + p1 + p2 + p3 + p4
