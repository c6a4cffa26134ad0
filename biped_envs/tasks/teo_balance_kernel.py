"""The compiled step of :class:`~biped_envs.tasks.teo_balance.TEOBalanceTask` (two feet): observation and
evaluation of every row in one pass, and the rate-limited servo targets (the task's NumPy methods are the
reference; :mod:`biped_envs.kernels` says how the two agree).

Named inputs: :data:`COLUMNS` (each sensor's sensordata columns), :data:`CONSTANTS` (thresholds, scales,
weights); named outputs: the observation and one :data:`OUTPUTS` record per row, whose fields are the
step's info entries (:data:`READOUTS`) and the weighted reward terms ``reward_<term>``.

Per row, in the NumPy implementation's order of operations: per-foot CoPs from the contact wrenches
(p_x = O_x - (tau_y + O_z f_x) / f_z, p_y = O_y + (tau_x - O_z f_y) / f_z; Vukobratovic & Borovac 2004)
combined by normal force; the support polygon of the loaded soles (Jarvis's gift wrapping, the tie rules of
:func:`biped_envs.physics.support_polygon`); the signed margins of the ZMP and of the capture point
xi = c + c_dot sqrt(z_c / g) (Pratt et al. 2006); the ankle-F/T ZMP; the fall flags; the reward terms of
:data:`TERMS` (see :mod:`biped_envs.tasks.teo_balance`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..kernels import jit, maximum, minimum, record

#: the reward terms, in summation order (:data:`biped_envs.tasks.teo_balance.REWARD_TERMS`)
TERMS = ("zmp_margin", "zmp_outside", "capture_margin", "posture", "upright", "control", "alive")

#: sensordata columns: per foot (right, left) the contact sensor's 10 (found, force 3, torque 3, point 3), the
#: ankle F/T sensors' force, torque, site position and site quaternion, the sole positions and x axes; then
#: the start columns of the pelvis position and quaternion, IMU quaternion, gyro, CoM and CoM velocity
COLUMNS = np.dtype([("contact", np.int64, (2, 10)), ("ft_force", np.int64, (2, 3)), ("ft_torque", np.int64, (2, 3)),
                    ("ft_pos", np.int64, (2, 3)), ("ft_quat", np.int64, (2, 4)), ("sole_pos", np.int64, (2, 3)),
                    ("sole_x", np.int64, (2, 3)), ("pelvis_pos", np.int64), ("pelvis_quat", np.int64),
                    ("imu_quat", np.int64), ("gyro", np.int64), ("com", np.int64), ("com_vel", np.int64)],
                   align=True)

#: the step's constants: contact threshold (N), sole half length and width (m), gravity (m/s^2), weight (N),
#: the reward scales (ZMP margin and capture margin m, posture and upright rad), the fall height (m) and cos of
#: the fall tilt, the support polygon's tolerance, the distance's division guard, the margin without support,
#: whether a non-foot floor contact is a fall, and the weight of each of :data:`TERMS` (``w_<term>``)
CONSTANTS = np.dtype([("min_fz", np.float64), ("half_length", np.float64), ("half_width", np.float64),
                      ("gravity", np.float64), ("weight", np.float64), ("zmp_margin_scale", np.float64),
                      ("capture_margin_scale", np.float64), ("posture_scale", np.float64),
                      ("upright_scale", np.float64), ("fall_height", np.float64), ("cos_fall", np.float64),
                      ("hull_tol", np.float64), ("tiny", np.float64), ("no_support", np.float64),
                      ("fall_on_contact", np.bool_)] + [(f"w_{term}", np.float64) for term in TERMS], align=True)

#: the per-row outputs: the info entries (:data:`READOUTS`, in the info's order), the reward and its terms
OUTPUTS = np.dtype([("zmp", np.float64, (2,)), ("zmp_valid", np.bool_), ("zmp_margin", np.float64),
                    ("com", np.float64, (3,)), ("capture_point", np.float64, (2,)),
                    ("capture_point_margin", np.float64), ("support_polygon", np.float64, (8, 2)),
                    ("support_count", np.int64), ("normal_force", np.float64, (2,)), ("zmp_ft", np.float64, (2,)),
                    ("zmp_ft_valid", np.bool_), ("pelvis_tilt", np.float64), ("fallen", np.bool_),
                    ("fall_contact", np.bool_), ("fall_height", np.bool_), ("fall_tilt", np.bool_),
                    ("reward", np.float64)] + [(f"reward_{term}", np.float64) for term in TERMS], align=True)

#: the fields of :data:`OUTPUTS` that are info entries under their own name
READOUTS = tuple(name for name in OUTPUTS.names if not name.startswith("reward"))


def constants(**values: Any) -> np.ndarray:
    """The :data:`CONSTANTS` record (every field by name)."""
    return record(CONSTANTS, **values)


def columns(**values: Any) -> np.ndarray:
    """The :data:`COLUMNS` record (every field by name)."""
    return record(COLUMNS, **values)


@jit
def zmp_of_wrench(o0: float, o1: float, o2: float, f0: float, f1: float, fz: float, t0: float, t1: float,
                  min_fz: float) -> tuple[float, float, bool]:
    """:func:`biped_envs.physics.zmp_from_wrench` of one wrench: p_x = O_x - (tau_y + O_z f_x) / f_z,
    p_y = O_y + (tau_x - O_z f_y) / f_z (Vukobratovic & Borovac 2004); O itself where f_z < min_fz."""
    valid = (fz >= min_fz) and (fz > 0.0)
    inv = 1.0 / fz if valid else 0.0
    return o0 - (t1 + o2 * f0) * inv, (t0 - o2 * f1) * inv + o1, valid


@jit
def combine_two_cops(c: np.ndarray, fz0: float, fz1: float, v0: bool, v1: bool, min_fz: float) -> tuple[
        float, float, bool]:
    """:func:`biped_envs.physics.combine_cops` of two feet (CoPs ``c`` (2, 2)): p = sum p_i f_iz / sum f_iz."""
    w0 = maximum(fz0, 0.0) if v0 else 0.0
    w1 = maximum(fz1, 0.0) if v1 else 0.0
    total = w0 + w1
    ok = (total >= min_fz) and (total > 0.0)
    if ok:
        inv = 1.0 / total
        return (0.0 + w0 * c[0, 0] + w1 * c[1, 0]) * inv, (0.0 + w0 * c[0, 1] + w1 * c[1, 1]) * inv, True
    return (c[0, 0] + c[1, 0]) / 2.0, (c[0, 1] + c[1, 1]) / 2.0, False


@jit
def support_hull(zr: np.ndarray, zi: np.ndarray, mask: np.ndarray, tol: float, verts: np.ndarray) -> int:
    """:func:`biped_envs.physics.support_polygon` of one row (M points ``zr + i zi``, ``mask``: loaded):
    Jarvis's gift wrapping with all successors at once, same tie rules; writes ``verts`` (M, 2), returns
    the vertex count."""
    m = zr.shape[0]
    any_loaded = False
    xmin = np.inf
    for k in range(m):
        if mask[k]:
            any_loaded = True
            xmin = minimum(xmin, zr[k])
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
            tmin = minimum(tmin, theta[j])
        tmins[i] = tmin
        rmax = -np.inf
        for j in range(m):
            rr = rad[j] if theta[j] <= tmin + 1e-9 else -1.0
            rmax = maximum(rmax, rr)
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


@jit
def signed_distance(x0: float, x1: float, verts: np.ndarray, cnt: int, tiny: float, no_support: float) -> float:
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
        t = minimum(maximum((wx * ex + wy * ey) / maximum(e2, tiny), 0.0), 1.0)
        rx, ry = wx - t * ex, wy - t * ey
        if a < cnt:
            seg = minimum(seg, rx * rx + ry * ry)
            if e2 > 0.0:
                line = minimum(line, (ex * wy - ey * wx) / math.sqrt(e2))
    if cnt <= 0:
        return no_support
    if cnt >= 3 and line >= 0.0:
        return line
    return -math.sqrt(seg)


@jit
def teo_step(sd: np.ndarray, action: np.ndarray, prev_action: np.ndarray, q_idx: np.ndarray, qd_idx: np.ndarray,
             fall_cols: np.ndarray, nominal_q: np.ndarray, cols: np.ndarray, consts: np.ndarray, obs: np.ndarray,
             out: np.ndarray) -> None:
    """Write every row's observation ``obs`` (n, 2J + 15; :mod:`biped_envs.tasks.teo_balance`) and outputs
    ``out`` (n, :data:`OUTPUTS`) after a step ending with sensordata ``sd`` (the module docstring's quantities).

    ``q_idx``, ``qd_idx``: the J joint angle and velocity columns; ``fall_cols``: the non-foot floor-contact
    sensors' columns; ``nominal_q``: the nominal joint angles (posture term); ``cols``, ``consts``: the
    :data:`COLUMNS` and :data:`CONSTANTS` records.
    """
    c = cols[0]
    k = consts[0]
    n = sd.shape[0]
    nj = q_idx.shape[0]
    nu = action.shape[1]
    min_fz = k.min_fz
    lx = np.array([-k.half_length, k.half_length, k.half_length, -k.half_length])
    ly = np.array([-k.half_width, -k.half_width, k.half_width, k.half_width])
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
    pp, pq, iq, gy, cm, cv = c.pelvis_pos, c.pelvis_quat, c.imu_quat, c.gyro, c.com, c.com_vel
    for i in range(n):
        o = out[i]
        # contact wrenches -> per-foot CoPs -> net ZMP
        for ft in range(2):
            wc = c.contact[ft]
            found[ft] = sd[i, wc[0]] > 0
            fzs[ft] = sd[i, wc[3]]
            cops[ft, 0], cops[ft, 1], valid[ft] = zmp_of_wrench(
                sd[i, wc[7]], sd[i, wc[8]], sd[i, wc[9]], sd[i, wc[1]], sd[i, wc[2]], fzs[ft], sd[i, wc[4]],
                sd[i, wc[5]], min_fz)
        zx, zy, zvalid = combine_two_cops(cops, fzs[0], fzs[1], valid[0], valid[1], min_fz)
        # sole frames and corners (counter-clockwise), loaded feet
        for ft in range(2):
            cx[ft] = sd[i, c.sole_pos[ft, 0]]
            cy[ft] = sd[i, c.sole_pos[ft, 1]]
            cz[ft] = sd[i, c.sole_pos[ft, 2]]
            yaw = math.atan2(sd[i, c.sole_x[ft, 1]], sd[i, c.sole_x[ft, 0]])
            cs, sn = math.cos(yaw), math.sin(yaw)
            loaded = found[ft] and fzs[ft] >= min_fz
            for corner in range(4):
                p = 4 * ft + corner
                zr[p] = cx[ft] + cs * lx[corner] - sn * ly[corner]
                zi[p] = cy[ft] + sn * lx[corner] + cs * ly[corner]
                mask[p] = loaded
        count = support_hull(zr, zi, mask, k.hull_tol, verts)
        o.support_count = count
        com0, com1, com2 = sd[i, cm], sd[i, cm + 1], sd[i, cm + 2]
        s = math.sqrt(maximum(com2, 0.0) / k.gravity)
        cp0, cp1 = com0 + sd[i, cv] * s, com1 + sd[i, cv + 1] * s
        margin = signed_distance(zx, zy, verts, count, k.tiny, k.no_support) if zvalid else k.no_support
        cp_margin = signed_distance(cp0, cp1, verts, count, k.tiny, k.no_support)
        o.zmp[0], o.zmp[1], o.zmp_margin = zx, zy, margin
        o.com[0], o.com[1], o.com[2] = com0, com1, com2
        o.capture_point[0], o.capture_point[1], o.capture_point_margin = cp0, cp1, cp_margin
        for p in range(8):
            o.support_polygon[p, 0], o.support_polygon[p, 1] = verts[p, 0], verts[p, 1]
        o.normal_force[0], o.normal_force[1] = fzs[0], fzs[1]
        o.zmp_valid = zvalid
        # ankle F/T sensors: the ground wrench on the sole plate is minus the reading, rotated to the world
        # (R f summed as NumPy's einsum sums a length-3 product: (r0 f0 + r2 f2) + r1 f1, measured)
        for ft in range(2):
            qc = c.ft_quat[ft]
            w, x, y, z = sd[i, qc[0]], sd[i, qc[1]], sd[i, qc[2]], sd[i, qc[3]]
            rot[0, 0] = 1 - 2 * (y * y + z * z)
            rot[0, 1] = 2 * (x * y - w * z)
            rot[0, 2] = 2 * (x * z + w * y)
            rot[1, 0] = 2 * (x * y + w * z)
            rot[1, 1] = 1 - 2 * (x * x + z * z)
            rot[1, 2] = 2 * (y * z - w * x)
            rot[2, 0] = 2 * (x * z - w * y)
            rot[2, 1] = 2 * (y * z + w * x)
            rot[2, 2] = 1 - 2 * (x * x + y * y)
            f0, f1, f2 = sd[i, c.ft_force[ft, 0]], sd[i, c.ft_force[ft, 1]], sd[i, c.ft_force[ft, 2]]
            t0, t1, t2 = sd[i, c.ft_torque[ft, 0]], sd[i, c.ft_torque[ft, 1]], sd[i, c.ft_torque[ft, 2]]
            fw0 = (rot[0, 0] * f0 + rot[0, 2] * f2) + rot[0, 1] * f1
            fw1 = (rot[1, 0] * f0 + rot[1, 2] * f2) + rot[1, 1] * f1
            fw2 = (rot[2, 0] * f0 + rot[2, 2] * f2) + rot[2, 1] * f1
            tw0 = (rot[0, 0] * t0 + rot[0, 2] * t2) + rot[0, 1] * t1
            tw1 = (rot[1, 0] * t0 + rot[1, 2] * t2) + rot[1, 1] * t1
            pos = c.ft_pos[ft]
            cops[ft, 0], cops[ft, 1], valid[ft] = zmp_of_wrench(
                sd[i, pos[0]], sd[i, pos[1]], sd[i, pos[2]], -fw0, -fw1, -fw2, -tw0, -tw1, min_fz)
            fzs[ft] = -fw2
        o.zmp_ft[0], o.zmp_ft[1], o.zmp_ft_valid = combine_two_cops(cops, fzs[0], fzs[1], valid[0], valid[1], min_fz)
        # observation
        for j in range(nj):
            obs[i, j] = sd[i, q_idx[j]]
            obs[i, nj + j] = sd[i, qd_idx[j]]
        b = 2 * nj
        obs[i, b] = sd[i, pp + 2]
        w, x, y, z = sd[i, iq], sd[i, iq + 1], sd[i, iq + 2], sd[i, iq + 3]
        obs[i, b + 1] = -(2 * (x * z - w * y))
        obs[i, b + 2] = -(2 * (y * z + w * x))
        obs[i, b + 3] = -(1 - 2 * (x * x + y * y))
        obs[i, b + 4], obs[i, b + 5], obs[i, b + 6] = sd[i, gy], sd[i, gy + 1], sd[i, gy + 2]
        obs[i, b + 7] = com0 - (cx[0] + cx[1]) / 2
        obs[i, b + 8] = com1 - (cy[0] + cy[1]) / 2
        obs[i, b + 9] = com2 - (cz[0] + cz[1]) / 2
        obs[i, b + 10], obs[i, b + 11], obs[i, b + 12] = sd[i, cv], sd[i, cv + 1], sd[i, cv + 2]
        obs[i, b + 13] = sd[i, c.contact[0, 3]] / k.weight
        obs[i, b + 14] = sd[i, c.contact[1, 3]] / k.weight
        # falls
        contact = False
        if k.fall_on_contact:
            for col in fall_cols:
                if sd[i, col] > 0:
                    contact = True
        low = sd[i, pp + 2] < k.fall_height
        q1, q2 = sd[i, pq + 1], sd[i, pq + 2]
        cos_tilt = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        tipped = cos_tilt < k.cos_fall
        o.fallen, o.fall_contact, o.fall_height, o.fall_tilt = contact or low or tipped, contact, low, tipped
        tilt = math.acos(minimum(maximum(cos_tilt, -1.0), 1.0))
        o.pelvis_tilt = tilt
        # reward terms (kernels as in biped_envs.rewards / physics), weighted, summed in order
        dev = 0.0
        for j in range(nj):
            d = obs[i, j] - nominal_q[j]
            dev = d * d if j == 0 else dev + d * d
        e = math.sqrt(dev / nj) / k.posture_scale
        posture = math.exp(-(e * e))
        e = tilt / k.upright_scale
        upright = math.exp(-(e * e))
        ctrl = 0.0
        for j in range(nu):
            d = action[i, j] - prev_action[i, j]
            ctrl = d * d if j == 0 else ctrl + d * d
        ctrl = ctrl / nu
        p0 = k.w_zmp_margin * -math.expm1(-maximum(margin, 0.0) / k.zmp_margin_scale)
        p1 = k.w_zmp_outside * maximum(-margin, 0.0)
        p2 = k.w_capture_margin * -math.expm1(-maximum(cp_margin, 0.0) / k.capture_margin_scale)
        p3 = k.w_posture * posture
        p4 = k.w_upright * upright
        p5 = k.w_control * ctrl
        p6 = k.w_alive * 1.0
        o.reward_zmp_margin, o.reward_zmp_outside, o.reward_capture_margin = p0, p1, p2
        o.reward_posture, o.reward_upright, o.reward_control, o.reward_alive = p3, p4, p5, p6
        o.reward = p0 + p1 + p2 + p3 + p4 + p5 + p6


@jit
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
            c = minimum(maximum(nominal[j] + gain[j] * action[i, j], -1.0), 1.0) if offset else action[i, j]
            if limit:
                lim = minimum(maximum(c, prev[i, j] - max_step[j]), prev[i, j] + max_step[j])
                if lim != c:
                    cut[i] = True
                c = lim
            out[i, j] = c
    return out, cut
