"""Swing-foot trajectories (Kajita et al. 2003, §4: smooth foot motion, sole parallel to the floor).

During a swing of duration ``D`` with phase ``tau = (t - t_lift) / D`` in ``[0, 1]``:

* horizontal position and yaw follow the minimum-jerk transition ``s(tau)`` (zero velocity and
  acceleration at lift-off and touch-down); the yaw takes the shorter way round;
* height ``z = h 64 (tau (1 - tau))^3``: peak ``h`` at mid-swing, zero height, velocity and
  acceleration at both ends;
* roll = pitch = 0: the sole stays parallel to the (flat) floor.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_envs.gait.footsteps import LEFT, RIGHT, FootstepPlan
from biped_envs.gait.profiles import min_jerk

__all__ = ["FEET", "swing_trajectory", "foot_poses"]

#: Order of the feet along the foot axis of every array: right, then left.
FEET: tuple[int, int] = (RIGHT, LEFT)

FloatArray = NDArray[np.float64]


def swing_trajectory(start: ArrayLike, end: ArrayLike, yaw_start: ArrayLike, yaw_end: ArrayLike,
                     tau: ArrayLike, duration: float, height: float
                     ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Swing-foot pose at phase ``tau`` (module docstring), broadcast over leading axes.

    Args:
        start, end: ``(..., 2)`` sole-centre positions at lift-off / touch-down (m).
        yaw_start, yaw_end: ``(...)`` yaw (rad). tau: ``(...)`` swing phase (clipped to [0, 1]).
        duration: swing time ``D`` (s), scales the time derivatives. height: peak height (m).

    Returns:
        ``(pos (..., 3), vel (..., 3), acc (..., 3), yaw (...), yaw_rate (...))``.
    """
    p0 = np.asarray(start, dtype=np.float64)
    d = np.asarray(end, dtype=np.float64) - p0
    y0 = np.asarray(yaw_start, dtype=np.float64)
    dy = np.asarray(yaw_end, dtype=np.float64) - y0
    dy = np.arctan2(np.sin(dy), np.cos(dy))
    t = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    s, ds, dds = min_jerk(t)
    w = t * (1.0 - t)
    w1 = 1.0 - 2.0 * t
    z = 64.0 * height * w ** 3
    dz = 64.0 * height * 3.0 * w * w * w1
    ddz = 64.0 * height * (6.0 * w * w1 * w1 - 6.0 * w * w)
    inv = 1.0 / duration
    shape = np.broadcast_shapes(p0.shape[:-1], t.shape)
    pos = np.empty(shape + (3,))
    vel = np.empty(shape + (3,))
    acc = np.empty(shape + (3,))
    pos[..., :2] = p0 + s[..., None] * d
    pos[..., 2] = z
    vel[..., :2] = (ds * inv)[..., None] * d
    vel[..., 2] = dz * inv
    acc[..., :2] = (dds * inv * inv)[..., None] * d
    acc[..., 2] = ddz * inv * inv
    return pos, vel, acc, y0 + s * dy, ds * inv * dy


def foot_poses(plan: FootstepPlan, t: ArrayLike, height: float
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Both feet's sole poses at times ``t`` (any shape), feet in :data:`FEET` order.

    A foot rests on its latest footstep and swings (:func:`swing_trajectory`) between
    ``lift_off`` and ``touch_down`` of its next one.

    Returns:
        ``(pos (..., 2, 3), vel (..., 2, 3), yaw (..., 2))``.
    """
    tt = np.asarray(t, dtype=np.float64)
    pos = np.empty(tt.shape + (2, 3))
    vel = np.empty(tt.shape + (2, 3))
    yaw = np.empty(tt.shape + (2,))
    for f, sd in enumerate(FEET):
        ids = np.flatnonzero(plan.side == sd)
        lifts = plan.lift_off[ids[1:]]
        n = np.searchsorted(lifts, tt + 1e-9, side="right")       # swings begun by this foot
        to = ids[n]
        frm = ids[np.maximum(n - 1, 0)]
        tau = np.where(n > 0, (tt - plan.lift_off[to]) / plan.single_support, 1.0)
        p, v, _, y, _ = swing_trajectory(plan.positions[frm], plan.positions[to], plan.yaw[frm],
                                         plan.yaw[to], tau, plan.single_support, height)
        pos[..., f, :] = p
        vel[..., f, :] = v
        yaw[..., f] = y
    return pos, vel, yaw
