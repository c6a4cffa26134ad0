"""Batched, MuJoCo-free read-outs of ZMP / CoP, support polygons and stability margins.

Every function is pure numpy and works on a leading batch axis ``N`` (one row per
environment); callers pass arrays they copied out of ``MjData`` (``sensordata``,
``site_xpos``, ``site_xmat``, ``subtree_com`` ...). Nothing here touches a MuJoCo object.

Conventions (docs/sources.md#zmp):

* World frame, z up, x forward, y left; the ground is the plane z = 0.
* A *ground wrench* ``(f, tau_O)`` is the force the ground applies **to the robot**
  (world frame) and its moment about a reference point ``O`` (world coordinates).
* ZMP / CoP: the point ``P`` on z = 0 about which the horizontal moment of the ground
  wrench vanishes (Vukobratović & Borovac 2004; Kajita et al. 2003).
* Where a ZMP is undefined (vertical force below a threshold) the functions return a
  finite fallback and a ``valid`` flag -- never NaN, never a numpy warning.

MuJoCo sign conventions (checked experimentally with MuJoCo 4.0.1, see
``tests/test_physics.py``):

* ``contact`` sensor with ``reduce="netforce" data="force torque pos"``: world-frame net
  force and torque (about ``pos``, the force-weighted mean contact point) exerted **by
  match 1 on match 2**. ``geom1="floor" body2="foot"`` (or only ``body2="foot"``) gives
  the ground wrench on the foot directly, ready for :func:`zmp_from_wrench`;
  ``body1="foot"`` (foot first) gives the foot's push on the floor: negate force and
  torque (``pos`` is the same).
* ``mj_contactForce``: contact-frame wrench on ``geom2`` from ``geom1``; world force is
  ``frame.reshape(3, 3).T @ f6[:3]``; negate it when the foot is ``geom1``.
* ``force`` / ``torque`` sensors on a site: the force and the torque (about the site)
  exerted **on the site's body by its parent body**, in the site frame (MuJoCo's
  ``cfrc_int`` of that body).
  - Site on the foot, foot a child of the shin (the usual humanoid tree): the reading
    is the shin's push on the foot, so the wrench *the foot exerts on the leg* is
    ``-R @ reading``; the mass below the sensor is ``body_subtreemass[foot]`` with CoM
    ``subtree_com[foot]``.
  - Site on a body whose parent is the foot: the wrench the foot exerts on the leg is
    ``+R @ reading``; the mass below is the foot's own ``body_mass`` at ``xipos``.
  Rotate with :func:`ft_sensor_wrench_to_world` (``R = site_xmat``), remove the foot's
  weight (and optionally inertia) with :func:`compensate_foot_mass`, then
  :func:`cop_from_ft`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "NO_SUPPORT_MARGIN",
    "zmp_from_wrench",
    "ft_sensor_wrench_to_world",
    "cop_from_ft",
    "compensate_foot_mass",
    "combine_cops",
    "sole_corners",
    "support_polygon",
    "signed_distance_to_polygon",
    "rectangle_margin",
    "capture_point",
    "model_zmp",
    "cart_table_zmp",
    "zmp_kernel",
    "outside_penalty",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Margin (m) returned by :func:`signed_distance_to_polygon` when nothing is in contact
#: (``count == 0``). Finite on purpose so rewards stay finite; callers should flag it.
NO_SUPPORT_MARGIN: float = -1.0

_HULL_TOL = 1e-9  # m: points closer than this are merged; collinearity tolerance (distance)
_TINY = 1e-300


def _f64(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def _batch_scalar(x: ArrayLike, n: int) -> FloatArray:
    """A float or an ``(N,)`` array -> ``(N,)`` float64 array."""
    a = _f64(x)
    if a.ndim == 0:
        return np.full(n, float(a))
    return np.broadcast_to(a.reshape(-1), (n,))


def _per_row(x: ArrayLike, n: int) -> float | FloatArray:
    """A float stays a float (it broadcasts, at no allocation cost); an array becomes ``(N,)``."""
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        return float(x)
    return _batch_scalar(x, n)


# --------------------------------------------------------------------------------------
# ZMP / CoP from wrenches
# --------------------------------------------------------------------------------------


def zmp_from_wrench(
    point: ArrayLike,
    force: ArrayLike,
    torque: ArrayLike,
    min_normal_force: float | ArrayLike,
) -> tuple[FloatArray, BoolArray]:
    """ZMP on the ground plane z = 0 of a ground wrench given about ``point``.

    The ground applies ``f`` (world frame) to the robot and the moment ``tau_O`` about
    ``O = point``. The moment about ``P = (p_x, p_y, 0)`` is ``tau_P = tau_O + (O - P) x f``;
    requiring ``tau_P,x = tau_P,y = 0`` gives (docs/sources.md#zmp; Vukobratović & Borovac 2004;
    Kajita et al. 2003)::

        p_x = O_x - (tau_y + O_z f_x) / f_z
        p_y = O_y + (tau_x - O_z f_y) / f_z

    ``O`` may sit slightly off the plane (e.g. MuJoCo contact points at half the
    penetration depth); the ``O_z`` terms move the result onto z = 0. With ``O`` on the
    ground this is the flat-ground formula (docs/sources.md#zmp) ``p_x = -tau_y / f_z, p_y = tau_x / f_z``
    relative to ``O``.

    Args:
        point: ``(N, 3)`` reference point ``O`` (world).
        force: ``(N, 3)`` ground force on the robot (world).
        torque: ``(N, 3)`` ground moment about ``O`` (world).
        min_normal_force: float or ``(N,)``; below it (or for ``f_z <= 0``) the ZMP is
            undefined.

    Returns:
        ``zmp`` ``(N, 2)`` and ``valid`` ``(N,)`` bool. Invalid rows hold ``point[:, :2]``
        (finite fallback; no NaN, no warnings).
    """
    o = _f64(point)
    f = _f64(force)
    t = _f64(torque)
    n = f.shape[0]
    fz = f[:, 2]
    valid = (fz >= _per_row(min_normal_force, n)) & (fz > 0.0)
    inv = np.divide(1.0, fz, out=np.zeros(n), where=valid)
    zmp = np.empty((n, 2))
    np.multiply(t[:, 1] + o[:, 2] * f[:, 0], inv, out=zmp[:, 0])
    np.multiply(t[:, 0] - o[:, 2] * f[:, 1], inv, out=zmp[:, 1])
    zmp[:, 0] = o[:, 0] - zmp[:, 0]
    zmp[:, 1] += o[:, 1]
    return zmp, valid


def ft_sensor_wrench_to_world(
    rot: ArrayLike, force_local: ArrayLike, torque_local: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Rotate a sensor-frame force/torque reading into the world frame.

    ``f_w = R f_s``, ``tau_w = R tau_s`` with ``R`` the sensor(site)-to-world rotation
    (MuJoCo ``site_xmat``, row-major). The moment point does not change (the site origin).

    Args:
        rot: ``(N, 3, 3)`` or ``(N, 9)`` (flattened ``site_xmat``) rotations.
        force_local, torque_local: ``(N, 3)`` readings in the sensor frame.

    Returns:
        ``(force_world, torque_world)``, each ``(N, 3)``.
    """
    r = _f64(rot)
    r = r.reshape(r.shape[0], 3, 3)
    fw = np.einsum("nij,nj->ni", r, _f64(force_local))
    tw = np.einsum("nij,nj->ni", r, _f64(torque_local))
    return fw, tw


def compensate_foot_mass(
    force: ArrayLike,
    torque: ArrayLike,
    sensor_pos: ArrayLike,
    foot_com: ArrayLike,
    foot_mass: float | ArrayLike,
    foot_acc: ArrayLike | None = None,
    g: float = 9.81,
) -> tuple[FloatArray, FloatArray]:
    """Ground wrench on the foot, about the sensor point, from an ankle F/T reading.

    Input: the wrench ``(f_s, tau_s)`` that the **foot exerts on the leg** at the sensor
    point ``S`` (world frame; see the module docstring for how to get it from MuJoCo's
    ``force``/``torque`` sensors). Newton-Euler for the foot (mass ``m_f``, CoM ``c_f``,
    CoM acceleration ``a_f``; the leg pushes on the foot with ``-f_s``)::

        f_g     = f_s + m_f (a_f - g_vec),                 g_vec = (0, 0, -g)
        tau_g,S = tau_s + (c_f - S) x m_f (a_f - g_vec)

    Quasi-static by default (``a_f = 0``: only the foot weight is removed). The foot's
    rotational inertia term ``d(I_f w_f)/dt`` is neglected (small for a foot on the floor).

    Args:
        force, torque: ``(N, 3)`` wrench of the foot on the leg about ``S`` (world).
        sensor_pos: ``(N, 3)`` sensor point ``S`` (world).
        foot_com: ``(N, 3)`` CoM of the part below the sensor (world).
        foot_mass: float or ``(N,)`` mass below the sensor (kg).
        foot_acc: optional ``(N, 3)`` CoM acceleration of the foot (world).
        g: gravity magnitude.

    Returns:
        ``(f_ground, tau_ground_about_S)``, each ``(N, 3)``; feed them to :func:`cop_from_ft`.
    """
    f = _f64(force)
    t = _f64(torque)
    n = f.shape[0]
    m = _batch_scalar(foot_mass, n)
    w = np.zeros((n, 3)) if foot_acc is None else np.array(foot_acc, dtype=np.float64)
    w[:, 2] += g
    w *= m[:, None]  # m_f (a_f - g_vec)
    r = _f64(foot_com) - _f64(sensor_pos)
    return f + w, t + np.cross(r, w)


def cop_from_ft(
    sensor_pos: ArrayLike,
    force: ArrayLike,
    torque: ArrayLike,
    min_normal_force: float | ArrayLike,
) -> tuple[FloatArray, BoolArray]:
    """CoP of one foot from the ground wrench transferred to an ankle F/T sensor point.

    ``force``/``torque`` must be the **ground reaction on the foot**, about the sensor
    point (world frame) -- i.e. the output of :func:`compensate_foot_mass`. This is
    :func:`zmp_from_wrench` with ``O = sensor_pos``; for a sensor at height ``d`` above
    the sole it reads (docs/sources.md#zmp; Kajita et al., *Introduction to Humanoid Robotics*)::

        p_x = O_x + (-tau_y - f_x d) / f_z
        p_y = O_y + ( tau_x - f_y d) / f_z

    Returns:
        ``(cop (N, 2), valid (N,))``; see :func:`zmp_from_wrench`.
    """
    return zmp_from_wrench(sensor_pos, force, torque, min_normal_force)


def combine_cops(
    cops: ArrayLike,
    fz: ArrayLike,
    valid: ArrayLike,
    min_normal_force: float | ArrayLike,
) -> tuple[FloatArray, BoolArray]:
    """Net ZMP of several feet (docs/sources.md#zmp, double support).

    ``p = sum_i p_i f_iz / sum_i f_iz`` over the valid feet (exact for flat ground: the
    moments of the foot wrenches about the net ZMP cancel).

    Args:
        cops: ``(N, F, 2)`` per-foot CoPs.
        fz: ``(N, F)`` per-foot vertical ground forces.
        valid: ``(N, F)`` per-foot validity.
        min_normal_force: float or ``(N,)``; the summed valid ``f_z`` must reach it.

    Returns:
        ``(zmp (N, 2), valid (N,))``. Invalid rows hold the plain mean of ``cops``.
    """
    c = _f64(cops)
    n = c.shape[0]
    w = np.where(np.asarray(valid, dtype=bool), np.maximum(_f64(fz), 0.0), 0.0)
    total = w.sum(axis=1)
    ok = (total >= _per_row(min_normal_force, n)) & (total > 0.0)
    inv = np.divide(1.0, total, out=np.zeros(n), where=ok)
    zmp = np.einsum("nf,nfk->nk", w, c) * inv[:, None]
    if not ok.all():
        zmp[~ok] = c[~ok].mean(axis=1)
    return zmp, ok


# --------------------------------------------------------------------------------------
# Support polygon and margins
# --------------------------------------------------------------------------------------


def sole_corners(
    center: ArrayLike, yaw: ArrayLike, length: float, width: float
) -> FloatArray:
    """Corners of a ``length x width`` sole rectangle, centred at ``center``, rotated by yaw.

    Local corners, counter-clockwise: ``(-L/2, -W/2), (L/2, -W/2), (L/2, W/2), (-L/2, W/2)``;
    world corner ``= center + R(yaw) @ local``.

    Args:
        center: ``(..., 2)``. yaw: ``(...)`` (rad). length, width: sole size (m).

    Returns:
        ``(..., 4, 2)`` corners in counter-clockwise order.
    """
    c = _f64(center)
    y = _f64(yaw)
    hl, hw = 0.5 * float(length), 0.5 * float(width)
    lx = np.array([-hl, hl, hl, -hl])
    ly = np.array([-hw, -hw, hw, hw])
    cs, sn = np.cos(y)[..., None], np.sin(y)[..., None]
    out = np.empty(c.shape[:-1] + (4, 2))
    out[..., 0] = c[..., 0, None] + cs * lx - sn * ly
    out[..., 1] = c[..., 1, None] + sn * lx + cs * ly
    return out


def support_polygon(
    corners: ArrayLike, loaded: ArrayLike
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Convex hull of the sole corners of the loaded feet (docs/sources.md#support-polygon), batched.

    Vectorised over ``N`` (batch axis kept innermost; the only Python loop walks the at
    most ``M = 4F`` hull vertices). Unloaded corners are replaced by the start vertex (so
    they cannot change the hull) and ``g`` is the mean of the ``M`` points, which lies in
    the relative interior of the hull. Seen from an extreme vertex ``p_i`` every other
    point lies in a cone of opening < pi containing ``g - p_i``; with the relative angle
    ``theta_ij = arg((p_j - p_i) / (g - p_i))`` in ``(-pi, pi]`` the counter-clockwise
    successor of ``p_i`` is ``argmin_j theta_ij`` (the most clockwise direction: all
    points lie left of the edge), ties within 1e-9 rad broken by the largest
    ``|p_j - p_i|`` so that collinear points and duplicates (within 1e-9 m) never become
    vertices (Jarvis 1973 gift wrapping, with all successors computed at once). The walk
    starts at the lowest-x (then lowest-y) loaded corner and stops on returning to it.

    Args:
        corners: ``(N, F, 4, 2)`` sole corners (e.g. from :func:`sole_corners`), any order.
        loaded: ``(N, F)`` bool, feet in contact.

    Returns:
        ``vertices (N, 4F, 2)``: hull vertices, counter-clockwise, rows padded by repeating
        the last vertex (all zeros when ``count == 0``); ``count (N,)`` int: number of hull
        vertices (0 when no foot is loaded, 1 or 2 for degenerate point/segment sets).
    """
    c = _f64(corners)
    n, nf = c.shape[0], c.shape[1]
    mpts = 4 * nf
    cr = c.reshape(n, mpts, 2)
    # complex points, batch axis last: z[k, n] = x + i y
    z = np.empty((mpts, n), dtype=np.complex128)
    z.real = cr[..., 0].T
    z.imag = cr[..., 1].T
    mask = np.repeat(np.asarray(loaded, dtype=bool).reshape(n, nf), 4, axis=1).T  # (M, N)
    cols = np.arange(n)

    x = np.where(mask, z.real, np.inf)
    y = np.where(mask & (x <= x.min(axis=0) + _HULL_TOL), z.imag, np.inf)
    start = np.argmin(y, axis=0)
    zs = z[start, cols]
    z = np.where(mask, z, zs)
    g = z.mean(axis=0)

    # pairwise, layout [j, i, n]: v = z_j - z_i
    v = np.empty((mpts, mpts, n), dtype=np.complex128)
    np.subtract(z[:, None, :], z[None, :, :], out=v)
    r = np.abs(v)
    np.multiply(v, np.conj(g - z)[None, :, :], out=v)
    theta = np.angle(v)
    theta[r <= _HULL_TOL] = np.inf
    tmin = theta.min(axis=0)
    cand = theta <= tmin + 1e-9
    rr = np.where(cand, r, -1.0)
    sel = rr == rr.max(axis=0)
    nxt = (sel * np.arange(mpts)[:, None, None]).max(axis=0)  # (M_i, N) successor index

    # walk the successors with flat indices k * N + n
    count = mask.any(axis=0).astype(np.int64)
    nxt_flat = (nxt * n + cols).ravel()
    at_start = (np.abs(z - zs) <= _HULL_TOL).ravel()  # the start and its duplicates
    idx = np.empty((mpts, n), dtype=np.intp)
    idx[0] = start * n + cols
    open_ = np.isfinite(tmin[start, cols]) & (count > 0)
    cur = idx[0]
    for s in range(1, mpts):
        cur = nxt_flat[cur]
        open_ &= ~at_start[cur]
        if not open_.any():
            idx[s:] = idx[s - 1]
            break
        count += open_
        idx[s] = np.where(open_, cur, idx[s - 1])
    zv = z.ravel()[idx]  # (M, N), padded with the last vertex
    verts = np.empty((n, mpts, 2))
    verts[..., 0] = zv.real.T
    verts[..., 1] = zv.imag.T
    verts[count == 0] = 0.0
    return verts, count


def signed_distance_to_polygon(
    point: ArrayLike, vertices: ArrayLike, count: ArrayLike
) -> FloatArray:
    """Signed distance from ``point`` to the boundary of a convex CCW polygon.

    Positive inside: ``min_i n_i . (x - a_i)`` over the edges (for a convex polygon the
    nearest boundary point of an interior point is a foot of perpendicular on an edge).
    Negative outside: minus the true Euclidean distance, ``-min_i dist(x, [a_i, b_i])``
    (so corner regions measure to the corner, not to an edge line). Degenerate hulls:
    ``count == 1`` -> minus the distance to the point; ``count == 2`` -> minus the distance
    to the segment (never positive); ``count == 0`` -> :data:`NO_SUPPORT_MARGIN`.

    Args:
        point: ``(N, 2)``.
        vertices: ``(N, K, 2)``, first ``count`` rows are the CCW vertices
            (e.g. from :func:`support_polygon`).
        count: ``(N,)`` number of vertices.

    Returns:
        ``(N,)`` signed margin (m).
    """
    x = _f64(point)
    v = _f64(vertices)
    cnt = np.asarray(count, dtype=np.int64).reshape(-1)
    n, k = v.shape[0], v.shape[1]
    # batch axis last (K, N) for long inner loops
    ax = np.ascontiguousarray(v[..., 0].T)
    ay = np.ascontiguousarray(v[..., 1].T)
    ar = np.arange(k)[:, None]
    ev = ar < cnt[None, :]  # valid edges a_i -> b_i
    nxt = np.where(ar + 1 < cnt[None, :], ar + 1, 0) * n + np.arange(n)[None, :]
    ex = ax.ravel()[nxt] - ax
    ey = ay.ravel()[nxt] - ay
    wx = x[:, 0] - ax
    wy = x[:, 1] - ay
    e2 = ex * ex + ey * ey
    t = (wx * ex + wy * ey) / np.maximum(e2, _TINY)
    np.clip(t, 0.0, 1.0, out=t)
    rx = wx - t * ex
    ry = wy - t * ey
    seg2 = rx * rx + ry * ry
    seg2[~ev] = np.inf
    seg_min = np.sqrt(seg2.min(axis=0))

    cr = ex * wy - ey * wx  # >= 0: left of the edge (inside side)
    real = ev & (e2 > 0.0)
    line = np.full((k, n), np.inf)
    np.divide(cr, np.sqrt(e2), out=line, where=real)
    line = line.min(axis=0)
    inside = (cnt >= 3) & (line >= 0.0)
    out = np.where(inside, line, -seg_min)
    out[cnt <= 0] = NO_SUPPORT_MARGIN
    return out


def rectangle_margin(
    point_local: ArrayLike,
    length: float | ArrayLike,
    width: float | ArrayLike,
    x_offset: float | ArrayLike = 0.0,
) -> FloatArray:
    """Signed margin to an axis-aligned ``length x width`` rectangle in its own frame.

    Rectangle centred at ``(x_offset, 0)``; with ``q = |x - c| - h`` (``h`` the half
    sizes) the signed distance function is ``sdf = |max(q, 0)| + min(max(q_x, q_y), 0)``
    and the margin is ``-sdf``: positive inside (distance to the nearest edge), negative
    outside (Euclidean distance, to the corner in corner regions). Same sign rule and
    values as :func:`signed_distance_to_polygon` on the rectangle's corners.

    Args:
        point_local: ``(N, 2)`` point in the rectangle (sole) frame.
        length, width: float or ``(N,)``. x_offset: float or ``(N,)``.

    Returns:
        ``(N,)`` margin (m).
    """
    p = _f64(point_local)
    n = p.shape[0]
    qx = np.abs(p[:, 0] - _per_row(x_offset, n)) - 0.5 * _per_row(length, n)
    qy = np.abs(p[:, 1]) - 0.5 * _per_row(width, n)
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return -(outside + np.minimum(np.maximum(qx, qy), 0.0))


# --------------------------------------------------------------------------------------
# Model-based quantities
# --------------------------------------------------------------------------------------


def capture_point(
    com: ArrayLike,
    com_vel: ArrayLike,
    z_c: float | ArrayLike | None = None,
    g: float = 9.81,
) -> FloatArray:
    """Instantaneous capture point (divergent component of motion) of the LIPM.

    ``xi = c + c_dot / omega``, ``omega = sqrt(g / z_c)`` (Pratt et al. 2006;
    Englsberger et al. 2011; docs/sources.md#capture-point), evaluated as ``c + c_dot sqrt(z_c / g)`` so that
    ``z_c -> 0`` is finite (``z_c`` is clipped at 0).

    Args:
        com, com_vel: ``(N, 3)`` or ``(N, 2)``; only x, y are used for the result.
        z_c: float or ``(N,)`` pendulum height; default ``com[:, 2]`` (needs ``(N, 3)``).
        g: gravity magnitude.

    Returns:
        ``(N, 2)`` capture point.
    """
    c = _f64(com)
    v = _f64(com_vel)
    n = c.shape[0]
    if z_c is None:
        if c.shape[1] < 3:
            raise ValueError("capture_point: z_c is required when com is (N, 2)")
        z = c[:, 2]
    else:
        z = _batch_scalar(z_c, n)
    s = np.sqrt(np.maximum(z, 0.0) / g)
    return c[:, :2] + v[:, :2] * s[:, None]


def model_zmp(
    com: ArrayLike,
    com_acc: ArrayLike,
    angmom_dot: ArrayLike,
    mass: float,
    g: float = 9.81,
) -> FloatArray:
    """Multibody ZMP from CoM motion and the rate of centroidal angular momentum.

    Newton: ``f = m (c_ddot + g e_z)``. Euler about the CoM: ``L_dot = (P - c) x f + tau_P``
    with ``tau_P`` vertical at the ZMP ``P`` on z = 0. Its x and y rows give (docs/sources.md#zmp;
    Kajita et al. 2003 §3.4, Vukobratović)::

        p_x = x_G - z_G x_G'' / (z_G'' + g) - L_y' / (m (z_G'' + g))
        p_y = y_G - z_G y_G'' / (z_G'' + g) + L_x' / (m (z_G'' + g))

    (the ``+L_x'`` sign follows from the x row ``L_x' = (p_y - y_G) f_z + z_G f_y``).
    ``z_G`` is the CoM height above the ground. Where ``z_G'' + g <= 1e-6`` (free fall,
    no ZMP) the CoM ground projection is returned.

    Args:
        com, com_acc, angmom_dot: ``(N, 3)`` (world; ``L`` about the CoM).
        mass: total mass. g: gravity magnitude.

    Returns:
        ``(N, 2)`` ZMP.
    """
    c = _f64(com)
    a = _f64(com_acc)
    ld = _f64(angmom_dot)
    den = a[:, 2] + g
    ok = den > 1e-6
    inv = np.divide(1.0, den, out=np.zeros_like(den), where=ok)
    out = np.empty((c.shape[0], 2))
    out[:, 0] = c[:, 0] - (c[:, 2] * a[:, 0] + ld[:, 1] / mass) * inv
    out[:, 1] = c[:, 1] - (c[:, 2] * a[:, 1] - ld[:, 0] / mass) * inv
    return out


def cart_table_zmp(
    com_xy: ArrayLike, com_acc_xy: ArrayLike, z_c: float | ArrayLike, g: float = 9.81
) -> FloatArray:
    """Cart-table ZMP (docs/sources.md#cart-table, thesis eq. 2.29-2.31; Kajita et al. 2003).

    ``p = c - (z_c / g) c_ddot`` per horizontal axis.

    Args:
        com_xy, com_acc_xy: ``(N, 2)``. z_c: float or ``(N,)``. g: gravity magnitude.

    Returns:
        ``(N, 2)`` ZMP.
    """
    c = _f64(com_xy)
    k = _batch_scalar(z_c, c.shape[0]) / g
    return c - k[:, None] * _f64(com_acc_xy)


# --------------------------------------------------------------------------------------
# Reward kernels
# --------------------------------------------------------------------------------------


def zmp_kernel(margin: ArrayLike, scale: float) -> FloatArray:
    """Bounded margin reward ``k(m) = 1 - exp(-max(m, 0) / scale)`` in ``[0, 1)``.

    0 on or outside the boundary (including :data:`NO_SUPPORT_MARGIN`), rising with slope
    ``1/scale`` at the boundary and saturating deep inside; ``scale`` (m) is about the
    margin that earns 63 %.
    """
    m = _f64(margin)
    return -np.expm1(-np.maximum(m, 0.0) / float(scale))


def outside_penalty(margin: ArrayLike) -> FloatArray:
    """Penalty ``max(-margin, 0)`` (m): distance outside the polygon, 0 inside.

    :data:`NO_SUPPORT_MARGIN` gives 1.0; callers should flag no-support rows separately.
    """
    return np.maximum(-_f64(margin), 0.0)
