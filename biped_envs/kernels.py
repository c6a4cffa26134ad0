"""Compiled per-step kernels (optional): one fused pass over the rows of a batch instead of dozens of
NumPy calls, for the tasks whose per-step work is a few arithmetic operations per row.

The kernels compute exactly what the tasks' NumPy implementations compute (which stay in place as the
reference and the fallback), with the same operations in the same order on IEEE doubles, so every
result matches bit for bit except where a transcendental function is involved: LLVM's ``exp``,
``expm1``, ``atan2`` and ``acos`` (numba) and NumPy's SIMD versions differ by at most one unit in the
last place on a few percent of arguments (measured, x86-64 AVX-512, numba 0.68 / NumPy 2.4); in the leg
IK (:func:`leg_ik`) such a difference passes through a few more operations (up to 4 ulp on walking poses,
more where the knee's ``acos`` is ill-conditioned near full stretch). Single env and vector env rows
always go through the same implementation, so they stay bit-identical to each other either way.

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


#: the TEO kernel's reward terms, in summation order (:data:`biped_envs.tasks.teo_balance.REWARD_TERMS`)
TEO_TERMS = ("zmp_margin", "zmp_outside", "capture_margin", "posture", "upright", "control", "alive")
#: columns of the TEO kernel's float block
TEO_ZMP, TEO_MARGIN, TEO_COM, TEO_CP, TEO_CP_MARGIN, TEO_VERTS = 0, 2, 3, 6, 8, 9


@_jit
def _zmp_of_wrench(o0: float, o1: float, o2: float, f0: float, f1: float, fz: float, t0: float, t1: float,
                   min_fz: float) -> tuple[float, float, bool]:
    """:func:`biped_envs.physics.zmp_from_wrench` of one wrench: p_x = O_x - (tau_y + O_z f_x) / f_z,
    p_y = O_y + (tau_x - O_z f_y) / f_z (Vukobratovic & Borovac 2004); O itself where f_z < min_fz."""
    valid = (fz >= min_fz) and (fz > 0.0)
    inv = 1.0 / fz if valid else 0.0
    return o0 - (t1 + o2 * f0) * inv, (t0 - o2 * f1) * inv + o1, valid


@_jit
def _combine_two(c: np.ndarray, fz0: float, fz1: float, v0: bool, v1: bool, min_fz: float) -> tuple[
        float, float, bool]:
    """:func:`biped_envs.physics.combine_cops` of two feet (CoPs ``c`` (2, 2)): p = sum p_i f_iz / sum f_iz."""
    w0 = _maximum(fz0, 0.0) if v0 else 0.0
    w1 = _maximum(fz1, 0.0) if v1 else 0.0
    total = w0 + w1
    ok = (total >= min_fz) and (total > 0.0)
    if ok:
        inv = 1.0 / total
        return (0.0 + w0 * c[0, 0] + w1 * c[1, 0]) * inv, (0.0 + w0 * c[0, 1] + w1 * c[1, 1]) * inv, True
    return (c[0, 0] + c[1, 0]) / 2.0, (c[0, 1] + c[1, 1]) / 2.0, False


@_jit
def _hull(zr: np.ndarray, zi: np.ndarray, mask: np.ndarray, tol: float, verts: np.ndarray) -> int:
    """:func:`biped_envs.physics.support_polygon` of one row (M points ``zr + i zi``, ``mask``: loaded):
    Jarvis's gift wrapping with all successors at once, same tie rules; writes ``verts`` (M, 2), returns
    the vertex count."""
    m = zr.shape[0]
    any_loaded = False
    xmin = np.inf
    for k in range(m):
        if mask[k]:
            any_loaded = True
            xmin = _minimum(xmin, zr[k])
    start, ybest = 0, np.inf
    for k in range(m):
        y = zi[k] if (mask[k] and zr[k] <= xmin + tol) else np.inf
        if y < ybest:
            start, ybest = k, y
    sr, si = zr[start], zi[start]
    pr = np.empty(m)
    pi = np.empty(m)
    gr, gi = 0.0, 0.0
    for k in range(m):
        pr[k] = zr[k] if mask[k] else sr
        pi[k] = zi[k] if mask[k] else si
        gr += pr[k]
        gi += pi[k]
    gr, gi = gr / m, gi / m
    nxt = np.empty(m, dtype=np.int64)
    tmins = np.empty(m)
    for i in range(m):
        br, bi = gr - pr[i], -(gi - pi[i])
        tmin = np.inf
        theta = np.empty(m)
        rad = np.empty(m)
        for j in range(m):
            vr, vi = pr[j] - pr[i], pi[j] - pi[i]
            rad[j] = math.hypot(vr, vi)
            th = math.atan2(vr * bi + vi * br, vr * br - vi * bi)
            theta[j] = np.inf if rad[j] <= tol else th
            tmin = _minimum(tmin, theta[j])
        tmins[i] = tmin
        rmax = -np.inf
        for j in range(m):
            rr = rad[j] if theta[j] <= tmin + 1e-9 else -1.0
            rmax = _maximum(rmax, rr)
        best = 0
        for j in range(m):
            rr = rad[j] if theta[j] <= tmin + 1e-9 else -1.0
            if rr == rmax:
                best = j
        nxt[i] = best
    count = 1 if any_loaded else 0
    is_open = math.isfinite(tmins[start]) and count > 0
    cur = start
    last = start
    verts[0, 0], verts[0, 1] = pr[start], pi[start]
    for s in range(1, m):
        cur = nxt[cur]
        if math.hypot(pr[cur] - sr, pi[cur] - si) <= tol:
            is_open = False
        if is_open:
            count += 1
            last = cur
        verts[s, 0], verts[s, 1] = pr[last], pi[last]
    if count == 0:
        for s in range(m):
            verts[s, 0], verts[s, 1] = 0.0, 0.0
    return count


@_jit
def _signed_distance(x0: float, x1: float, verts: np.ndarray, cnt: int, tiny: float, no_support: float) -> float:
    """:func:`biped_envs.physics.signed_distance_to_polygon` of one point: min over the edges of the
    distance to the edge line inside, minus the distance to the nearest edge segment outside."""
    k = verts.shape[0]
    seg = np.inf
    line = np.inf
    for a in range(k):
        b = a + 1 if a + 1 < cnt else 0
        ex, ey = verts[b, 0] - verts[a, 0], verts[b, 1] - verts[a, 1]
        wx, wy = x0 - verts[a, 0], x1 - verts[a, 1]
        e2 = ex * ex + ey * ey
        t = _minimum(_maximum((wx * ex + wy * ey) / _maximum(e2, tiny), 0.0), 1.0)
        rx, ry = wx - t * ex, wy - t * ey
        if a < cnt:
            seg = _minimum(seg, rx * rx + ry * ry)
            if e2 > 0.0:
                line = _minimum(line, (ex * wy - ey * wx) / math.sqrt(e2))
    if cnt <= 0:
        return no_support
    if cnt >= 3 and line >= 0.0:
        return line
    return -math.sqrt(seg)


@_jit
def teo_step(sd: np.ndarray, action: np.ndarray, prev_action: np.ndarray, ix: np.ndarray, q_idx: np.ndarray,
             qd_idx: np.ndarray, fall_cols: np.ndarray, nominal_q: np.ndarray, k: np.ndarray,
             weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Observation and evaluation of :class:`~biped_envs.tasks.teo_balance.TEOBalanceTask` (two feet) for
    all rows, the NumPy implementation's quantities in its order of operations: per-foot CoPs from the
    contact wrenches combined by normal force, the support polygon of the loaded soles, the signed margins
    of the ZMP and of the capture point (Pratt et al. 2006), the ankle-F/T ZMP, the fall flags and the
    reward terms (see the task's docstrings).

    ``ix``: sensordata columns (contact 2 x 10, F/T force, torque, position 2 x 3 each, F/T quaternion
    2 x 4, sole position and x axis 2 x 3 each, then the starts of pelvis position, pelvis quaternion, IMU
    quaternion, gyro, CoM, CoM velocity); ``k``: min normal force, sole half length, half width, gravity,
    weight, the scales (zmp margin, capture margin, posture rad, upright rad), fall height, cos of the fall
    tilt, hull tolerance, tiny, no-support margin, fall on contact (1/0).
    Returns (obs (n, 2J + 15), float block (n, 38): zmp 2, margin, com 3, capture point 2, its margin,
    polygon 8 x 2, normal forces 2, F/T zmp 2, tilt, the 7 weighted reward parts, reward; bool block
    (n, 6): zmp valid, F/T zmp valid, fallen, fall contact, fall height, fall tilt; vertex counts (n,)).
    """
    n = sd.shape[0]
    nj = q_idx.shape[0]
    nu = action.shape[1]
    obs = np.empty((n, 2 * nj + 15))
    f = np.empty((n, 38))
    b = np.zeros((n, 6), dtype=np.bool_)
    counts = np.empty(n, dtype=np.int64)
    min_fz, hl, hw, g, weight = k[0], k[1], k[2], k[3], k[4]
    tol, tiny, no_support = k[11], k[12], k[13]
    lx = np.array([-hl, hl, hl, -hl])
    ly = np.array([-hw, -hw, hw, hw])
    cops = np.empty((2, 2))
    zr = np.empty(8)
    zi = np.empty(8)
    mask = np.empty(8, dtype=np.bool_)
    verts = np.empty((8, 2))
    fzs = np.empty(2)
    valid = np.empty(2, dtype=np.bool_)
    found = np.empty(2, dtype=np.bool_)
    cx = np.empty(2)
    cy = np.empty(2)
    cz = np.empty(2)
    rot = np.empty((3, 3))
    pp, pq, iq, gy, cm, cv = ix[58], ix[59], ix[60], ix[61], ix[62], ix[63]
    for i in range(n):
        # contact wrenches -> per-foot CoPs -> net ZMP
        for ft in range(2):
            c = 10 * ft
            found[ft] = sd[i, ix[c]] > 0
            fzs[ft] = sd[i, ix[c + 3]]
            cops[ft, 0], cops[ft, 1], valid[ft] = _zmp_of_wrench(
                sd[i, ix[c + 7]], sd[i, ix[c + 8]], sd[i, ix[c + 9]], sd[i, ix[c + 1]], sd[i, ix[c + 2]], fzs[ft],
                sd[i, ix[c + 4]], sd[i, ix[c + 5]], min_fz)
        zx, zy, zvalid = _combine_two(cops, fzs[0], fzs[1], valid[0], valid[1], min_fz)
        # sole frames and corners (counter-clockwise), loaded feet
        for ft in range(2):
            cx[ft] = sd[i, ix[46 + 3 * ft]]
            cy[ft] = sd[i, ix[47 + 3 * ft]]
            cz[ft] = sd[i, ix[48 + 3 * ft]]
            yaw = math.atan2(sd[i, ix[53 + 3 * ft]], sd[i, ix[52 + 3 * ft]])
            cs, sn = math.cos(yaw), math.sin(yaw)
            loaded = found[ft] and fzs[ft] >= min_fz
            for corner in range(4):
                p = 4 * ft + corner
                zr[p] = cx[ft] + cs * lx[corner] - sn * ly[corner]
                zi[p] = cy[ft] + sn * lx[corner] + cs * ly[corner]
                mask[p] = loaded
        count = _hull(zr, zi, mask, tol, verts)
        counts[i] = count
        com0, com1, com2 = sd[i, cm], sd[i, cm + 1], sd[i, cm + 2]
        s = math.sqrt(_maximum(com2, 0.0) / g)
        cp0, cp1 = com0 + sd[i, cv] * s, com1 + sd[i, cv + 1] * s
        margin = _signed_distance(zx, zy, verts, count, tiny, no_support) if zvalid else no_support
        cp_margin = _signed_distance(cp0, cp1, verts, count, tiny, no_support)
        f[i, 0], f[i, 1], f[i, 2] = zx, zy, margin
        f[i, 3], f[i, 4], f[i, 5] = com0, com1, com2
        f[i, 6], f[i, 7], f[i, 8] = cp0, cp1, cp_margin
        for p in range(8):
            f[i, 9 + 2 * p], f[i, 10 + 2 * p] = verts[p, 0], verts[p, 1]
        f[i, 25], f[i, 26] = fzs[0], fzs[1]
        b[i, 0] = zvalid
        # ankle F/T sensors: the ground wrench on the sole plate is minus the reading, rotated to the world
        # (R f summed as NumPy's einsum sums a length-3 product: (r0 f0 + r2 f2) + r1 f1, measured)
        for ft in range(2):
            qb = 38 + 4 * ft
            w, x, y, z = sd[i, ix[qb]], sd[i, ix[qb + 1]], sd[i, ix[qb + 2]], sd[i, ix[qb + 3]]
            rot[0, 0] = 1 - 2 * (y * y + z * z)
            rot[0, 1] = 2 * (x * y - w * z)
            rot[0, 2] = 2 * (x * z + w * y)
            rot[1, 0] = 2 * (x * y + w * z)
            rot[1, 1] = 1 - 2 * (x * x + z * z)
            rot[1, 2] = 2 * (y * z - w * x)
            rot[2, 0] = 2 * (x * z - w * y)
            rot[2, 1] = 2 * (y * z + w * x)
            rot[2, 2] = 1 - 2 * (x * x + y * y)
            fb, tb, pb = 20 + 3 * ft, 26 + 3 * ft, 32 + 3 * ft
            fw0 = (rot[0, 0] * sd[i, ix[fb]] + rot[0, 2] * sd[i, ix[fb + 2]]) + rot[0, 1] * sd[i, ix[fb + 1]]
            fw1 = (rot[1, 0] * sd[i, ix[fb]] + rot[1, 2] * sd[i, ix[fb + 2]]) + rot[1, 1] * sd[i, ix[fb + 1]]
            fw2 = (rot[2, 0] * sd[i, ix[fb]] + rot[2, 2] * sd[i, ix[fb + 2]]) + rot[2, 1] * sd[i, ix[fb + 1]]
            tw0 = (rot[0, 0] * sd[i, ix[tb]] + rot[0, 2] * sd[i, ix[tb + 2]]) + rot[0, 1] * sd[i, ix[tb + 1]]
            tw1 = (rot[1, 0] * sd[i, ix[tb]] + rot[1, 2] * sd[i, ix[tb + 2]]) + rot[1, 1] * sd[i, ix[tb + 1]]
            cops[ft, 0], cops[ft, 1], valid[ft] = _zmp_of_wrench(
                sd[i, ix[pb]], sd[i, ix[pb + 1]], sd[i, ix[pb + 2]], -fw0, -fw1, -fw2, -tw0, -tw1, min_fz)
            fzs[ft] = -fw2
        f[i, 27], f[i, 28], b[i, 1] = _combine_two(cops, fzs[0], fzs[1], valid[0], valid[1], min_fz)
        # observation
        for j in range(nj):
            obs[i, j] = sd[i, q_idx[j]]
            obs[i, nj + j] = sd[i, qd_idx[j]]
        o = 2 * nj
        obs[i, o] = sd[i, pp + 2]
        w, x, y, z = sd[i, iq], sd[i, iq + 1], sd[i, iq + 2], sd[i, iq + 3]
        obs[i, o + 1] = -(2 * (x * z - w * y))
        obs[i, o + 2] = -(2 * (y * z + w * x))
        obs[i, o + 3] = -(1 - 2 * (x * x + y * y))
        obs[i, o + 4], obs[i, o + 5], obs[i, o + 6] = sd[i, gy], sd[i, gy + 1], sd[i, gy + 2]
        obs[i, o + 7] = com0 - (cx[0] + cx[1]) / 2
        obs[i, o + 8] = com1 - (cy[0] + cy[1]) / 2
        obs[i, o + 9] = com2 - (cz[0] + cz[1]) / 2
        obs[i, o + 10], obs[i, o + 11], obs[i, o + 12] = sd[i, cv], sd[i, cv + 1], sd[i, cv + 2]
        obs[i, o + 13] = sd[i, ix[3]] / weight
        obs[i, o + 14] = sd[i, ix[13]] / weight
        # falls
        contact = False
        if k[14] > 0.0:
            for col in fall_cols:
                if sd[i, col] > 0:
                    contact = True
        low = sd[i, pp + 2] < k[9]
        q1, q2 = sd[i, pq + 1], sd[i, pq + 2]
        cos_tilt = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        tipped = cos_tilt < k[10]
        b[i, 2], b[i, 3], b[i, 4], b[i, 5] = contact or low or tipped, contact, low, tipped
        tilt = math.acos(_minimum(_maximum(cos_tilt, -1.0), 1.0))
        f[i, 29] = tilt
        # reward terms (kernels as in biped_envs.rewards / physics), weighted, summed in order
        dev = 0.0
        for j in range(nj):
            d = obs[i, j] - nominal_q[j]
            dev = d * d if j == 0 else dev + d * d
        e = math.sqrt(dev / nj) / k[7]
        posture = math.exp(-(e * e))
        e = tilt / k[8]
        upright = math.exp(-(e * e))
        ctrl = 0.0
        for j in range(nu):
            d = action[i, j] - prev_action[i, j]
            ctrl = d * d if j == 0 else ctrl + d * d
        ctrl = ctrl / nu
        p0 = weights[0] * -math.expm1(-_maximum(margin, 0.0) / k[5])
        p1 = weights[1] * _maximum(-margin, 0.0)
        p2 = weights[2] * -math.expm1(-_maximum(cp_margin, 0.0) / k[6])
        p3 = weights[3] * posture
        p4 = weights[4] * upright
        p5 = weights[5] * ctrl
        p6 = weights[6] * 1.0
        f[i, 30], f[i, 31], f[i, 32], f[i, 33], f[i, 34], f[i, 35], f[i, 36] = p0, p1, p2, p3, p4, p5, p6
        f[i, 37] = p0 + p1 + p2 + p3 + p4 + p5 + p6
    return obs, f, b, counts


@_jit
def servo_controls(action: np.ndarray, nominal: np.ndarray, gain: np.ndarray, prev: np.ndarray,
                   max_step: np.ndarray, offset: bool, limit: bool) -> tuple[np.ndarray, np.ndarray]:
    """Rate-limited servo targets of :meth:`TEOBalanceTask.controls`: ctrl = clip(nominal + gain * a, -1, 1)
    (``offset``; else the action itself), then clipped to prev -/+ max_step (``limit``); returns (ctrl,
    per-row flag: the rate limit changed an entry)."""
    n, m = action.shape
    out = np.empty((n, m))
    cut = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        for j in range(m):
            c = _minimum(_maximum(nominal[j] + gain[j] * action[i, j], -1.0), 1.0) if offset else action[i, j]
            if limit:
                lim = _minimum(_maximum(c, prev[i, j] - max_step[j]), prev[i, j] + max_step[j])
                if lim != c:
                    cut[i] = True
                c = lim
            out[i, j] = c
    return out, cut


@_jit
def tick(step: np.ndarray, dt: float) -> np.ndarray:
    """Advance every row's step counter by one (in place); return the rows' times step * dt."""
    t = np.empty(step.shape[0])
    for i in range(step.shape[0]):
        step[i] += 1
        t[i] = step[i] * dt
    return t


@_jit
def finish_step(step: np.ndarray, max_steps: int, terminated: np.ndarray, prev_action: np.ndarray,
                action: np.ndarray, prev_ctrl: np.ndarray, ctrl: np.ndarray, obs_store: np.ndarray,
                obs: np.ndarray) -> np.ndarray:
    """The end of :meth:`BatchCore.step`: record ``prev_action`` / ``prev_ctrl`` and the observation,
    return ``truncated`` = (step >= max_steps) and not terminated."""
    n = step.shape[0]
    truncated = np.empty(n, dtype=np.bool_)
    for i in range(n):
        for j in range(action.shape[1]):
            prev_action[i, j] = action[i, j]
        for j in range(ctrl.shape[1]):
            prev_ctrl[i, j] = ctrl[i, j]
        for j in range(obs.shape[1]):
            obs_store[i, j] = obs[i, j]
        truncated[i] = step[i] >= max_steps and not terminated[i]
    return truncated


@_jit
def knee_bend_reference(t: np.ndarray, h0: float, depth: float, times: np.ndarray, transition: float) -> tuple[
        np.ndarray, np.ndarray, np.ndarray]:
    """:func:`biped_envs.tasks.teo_squat.knee_bend_reference` row by row: minimum-jerk transitions
    (Flash & Hogan 1985) summed transition by transition in the same order."""
    n = t.shape[0]
    inv = 1.0 / transition
    h = np.empty(n)
    hd = np.empty(n)
    hdd = np.empty(n)
    for i in range(n):
        a, b, c = h0, 0.0, 0.0
        for k in range(times.shape[0]):
            delta = -depth if k % 2 == 0 else depth
            tau = _minimum(_maximum((t[i] - times[k]) * inv, 0.0), 1.0)
            tau2 = tau * tau
            inside = tau > 0.0 and tau < 1.0
            om = 1.0 - tau
            a = a + delta * (tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2))
            b = b + (delta * 30.0 * tau2 * (om * om) * inv if inside else 0.0)
            c = c + (delta * 60.0 * tau * om * (1.0 - 2.0 * tau) * inv * inv if inside else 0.0)
        h[i], hd[i], hdd[i] = a, b, c
    return h, hd, hdd


@_jit
def leg_ik(p0: np.ndarray, r0: np.ndarray, p7: np.ndarray, r7: np.ndarray, hip: np.ndarray, sole: np.ndarray,
           jog: float, thigh: float, shank: float, reach_tol: float) -> tuple[np.ndarray, int, float]:
    """:func:`biped_envs.robots.leg_ik.leg_ik_batch` row by row (the closed form of that module's docstring:
    S. Kajita et al., *Introduction to Humanoid Robotics*, Springer 2014, sec. 2.5, with the exact shank jog).

    ``p0, r0``: pelvis positions (n, 3) and rotations (n, 3, 3); ``p7, r7``: sole poses (n, 3), (n, 3, 3);
    ``hip``: the hip centre (3,); ``sole``: ankle centre to sole (3,). Every product and sum is the NumPy
    path's, in its order (the 3x3 products in full, zeros included). Returns (q (n, 6), the first row whose
    target is out of reach or -1, that row's hip-to-ankle distance)."""
    n = p0.shape[0]
    q = np.empty((n, 6))
    lo = (thigh - shank) ** 2 - reach_tol
    hi = (thigh + shank) ** 2 + reach_tol
    rf = np.empty((3, 3))
    a = np.empty((3, 3))
    x = np.empty((3, 3))
    for i in range(n):
        # foot pose in the pelvis frame: rf = r0^T r7, pf = r0^T (p7 - p0)
        for u in range(3):
            for v in range(3):
                rf[u, v] = r0[i, 0, u] * r7[i, 0, v] + r0[i, 1, u] * r7[i, 1, v] + r0[i, 2, u] * r7[i, 2, v]
        d0, d1, d2 = p7[i, 0] - p0[i, 0], p7[i, 1] - p0[i, 1], p7[i, 2] - p0[i, 2]
        h0 = hip[0] - (r0[i, 0, 0] * d0 + r0[i, 1, 0] * d1 + r0[i, 2, 0] * d2)
        h1 = hip[1] - (r0[i, 0, 1] * d0 + r0[i, 1, 1] * d1 + r0[i, 2, 1] * d2)
        h2 = hip[2] - (r0[i, 0, 2] * d0 + r0[i, 1, 2] * d1 + r0[i, 2, 2] * d2)
        # the hip centre seen from the ankle centre, in the foot frame: r = rf^T (h - pf) + s
        rx = rf[0, 0] * h0 + rf[1, 0] * h1 + rf[2, 0] * h2 + sole[0]
        ry = rf[0, 1] * h0 + rf[1, 1] * h1 + rf[2, 1] * h2 + sole[1]
        rz = rf[0, 2] * h0 + rf[1, 2] * h1 + rf[2, 2] * h2 + sole[2]
        rho2 = ry * ry + rz * rz
        vz2 = rho2 - jog * jog
        v2 = rx * rx + vz2
        if vz2 <= 0.0 or v2 > hi or v2 < lo:
            return q, i, math.sqrt(rx * rx + rho2)
        vz = math.sqrt(vz2)
        q6 = math.atan2(ry, rz) + math.atan2(jog, vz)
        c4 = _minimum(_maximum((v2 - thigh * thigh - shank * shank) / (2.0 * thigh * shank), -1.0), 1.0)
        q4 = math.acos(c4)
        q5 = math.atan2(-thigh * math.sin(q4), thigh * math.cos(q4) + shank) - math.atan2(rx, vz)
        # m = rf Rx(-q6) Ry(-(q4 + q5))
        c, s = math.cos(-q6), math.sin(-q6)
        for u in range(3):
            a[u, 0] = rf[u, 0] * 1.0 + rf[u, 1] * 0.0 + rf[u, 2] * 0.0
            a[u, 1] = rf[u, 0] * 0.0 + rf[u, 1] * c + rf[u, 2] * s
            a[u, 2] = rf[u, 0] * 0.0 + rf[u, 1] * -s + rf[u, 2] * c
        b = -(q4 + q5)
        c, s = math.cos(b), math.sin(b)
        for u in range(3):
            x[u, 0] = a[u, 0] * c + a[u, 1] * 0.0 + a[u, 2] * -s
            x[u, 1] = a[u, 0] * 0.0 + a[u, 1] * 1.0 + a[u, 2] * 0.0
            x[u, 2] = a[u, 0] * s + a[u, 1] * 0.0 + a[u, 2] * c
        q1 = math.atan2(-x[0, 1], x[1, 1])
        q2 = math.atan2(x[2, 1], -x[0, 1] * math.sin(q1) + x[1, 1] * math.cos(q1))
        q3 = math.atan2(-x[2, 0], x[2, 2])
        q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i, 4], q[i, 5] = q1, q2, q3, q4, q5, q6
    return q, -1, 0.0
