"""Where a leg can put its sole: reach from the leg geometry and the joint ranges a policy can command.

A step is feasible when the analytic leg IK (:func:`biped_envs.robots.leg_ik.leg_ik_batch`; upright pelvis, flat
sole, yaw 0) has a solution whose six angles lie inside the *commandable* joint range: the model's joint range
intersected, for servos with ``action_mode="nominal"``, with the action's span ``nominal +- action_scale`` (the env
clips the action to [-1, 1]; TEOBalance: +-0.5 rad, so e.g. TEO's knee reaches 48.6 deg, not its 82.4 deg range, and
its hip pitch 18.6 deg backwards, not 42.3 deg). :func:`feasible_heights` / :func:`best_height` give the pelvis
heights at which a stance is feasible, :func:`reachable_target` moves a step target in until it is.

:func:`min_swing_time` is the shortest swing that moves a sole between two positions under the joint speed limits
(the env's rate limit on the servo targets, TEO ``joint_speed_limit="motor"``): the swing trajectory of the pattern
generator (:func:`biped_envs.gait.swing.swing_trajectory`: minimum-jerk horizontally, ``64 h (tau (1 - tau))^3``
vertically) has peak joint rates proportional to 1 / duration, so one pass over the phase gives the duration at
which the fastest joint just reaches its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from biped_envs.gait.swing import swing_trajectory
from biped_envs.robots.leg_ik import LegGeometry, leg_ik_batch

#: leg joint kinds in the leg-IK order (hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll)
LEG_KINDS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")


@dataclass(frozen=True)
class LegLimits:
    """Commandable angle range (rad, (6,) each, leg-IK order) and speed limit (rad/s, (6,)) of one leg."""

    low: np.ndarray
    high: np.ndarray
    speed: np.ndarray

    def shrunk(self, margin: float) -> "LegLimits":
        """The range shrunk by ``margin`` rad on both sides (speeds unchanged)."""
        return LegLimits(self.low + margin, self.high - margin, self.speed)

    def widened(self, joint: int, margin: float) -> "LegLimits":
        """The range of joint ``joint`` (leg-IK index) widened by ``margin`` rad on both sides: a limit the sole may
        exceed by tilting (the ankle at its stop, the sole landing on its toe or heel and flattening under load)."""
        low, high = self.low.copy(), self.high.copy()
        low[joint] -= margin
        high[joint] += margin
        return LegLimits(low, high, self.speed)


def commandable_limits(task: Any, side: str) -> LegLimits:
    """The ``side`` leg's commandable range (module docstring) and speed limits of a TEO task.

    Reads the model's joint ranges, ``task.nominal_q`` / ``task.joints``, and for position servos with
    ``action_mode="nominal"`` the action span ``nominal +- action_scale``; speeds from
    :func:`biped_envs.robots.teo.joint_speed_limit` with the task's ``joint_speed_limit`` setting (``"off"``: inf).
    """
    from biped_envs.robots.teo import joint_speed_limit

    model = task.model
    joints = list(task.joints)
    names = [f"{side}_{k}" for k in LEG_KINDS]
    cols = [joints.index(n) for n in names]
    low = np.array([model.joint(n).range[0] for n in names], dtype=np.float64)
    high = np.array([model.joint(n).range[1] for n in names], dtype=np.float64)
    if getattr(task, "actuation", "position") == "position" and getattr(task, "action_mode", "nominal") == "nominal":
        nominal = np.asarray(task.nominal_q, dtype=np.float64)[cols]
        scale = float(task.action_scale)
        low, high = np.maximum(low, nominal - scale), np.minimum(high, nominal + scale)
    source = getattr(getattr(task, "settings", None), "joint_speed_limit", "motor")
    speed = np.array([math.inf if source == "off" else joint_speed_limit(n, source) for n in names])
    return LegLimits(low, high, speed)


def feasible(geom: LegGeometry, limits: LegLimits, pelvis: np.ndarray, sole: np.ndarray) -> np.ndarray:
    """(N,) bool: the flat, yaw-0 sole at ``sole`` (N, 3) is reachable from the upright, yaw-0 pelvis at ``pelvis``
    (N, 3) (same frame) with every IK angle inside ``limits``."""
    pelvis = np.atleast_2d(np.asarray(pelvis, dtype=np.float64))
    sole = np.atleast_2d(np.asarray(sole, dtype=np.float64))
    n = max(pelvis.shape[0], sole.shape[0])
    pelvis, sole = np.broadcast_to(pelvis, (n, 3)), np.broadcast_to(sole, (n, 3))
    hip = pelvis + np.asarray(geom.hip_centre)
    ankle = sole - np.asarray(geom.ankle_to_sole)
    dist = np.linalg.norm(ankle - hip, axis=1)
    ok = (dist < geom.max_reach - 1e-9) & (dist > geom.min_reach + 1e-9) & (ankle[:, 2] < hip[:, 2])
    out = np.zeros(n, dtype=bool)
    if ok.any():
        eye = np.broadcast_to(np.eye(3), (int(ok.sum()), 3, 3))
        q = leg_ik_batch(geom, (pelvis[ok], eye), (sole[ok], eye), use_kernel=False)
        out[ok] = ((q >= limits.low) & (q <= limits.high)).all(axis=1)
    return out


def below_hip(geom: LegGeometry) -> np.ndarray:
    """(2,) sole position, relative to the pelvis, of the leg hanging straight down (zero angles): the hip centre
    plus the shank jog and the ankle-to-sole offset (TEO right: (0.0525, -0.1285) m)."""
    return np.asarray(geom.hip_centre[:2]) + np.array([0.0, geom.shank_jog]) + np.asarray(geom.ankle_to_sole[:2])


def min_swing_time(geom: LegGeometry, limits: LegLimits, pelvis_start: np.ndarray, pelvis_end: np.ndarray,
                   start: np.ndarray, end: np.ndarray, height: float, samples: int = 41) -> float:
    """Shortest swing duration (s) from sole ``start`` to ``end`` ((3,) floor points) with the swing trajectory of
    the pattern generator and swing height ``height``, the upright pelvis moving from ``pelvis_start`` to
    ``pelvis_end`` ((3,)) along the same minimum-jerk profile, such that no joint of the leg exceeds its speed
    limit: joint rates scale as 1 / duration, so the duration is max |dq/dtau| / speed. Infinite where a phase
    sample is infeasible."""
    q = swing_angles(geom, limits, pelvis_start, pelvis_end, start, end, height, samples)
    if q is None:
        return math.inf
    tau = np.linspace(0.0, 1.0, samples)
    rate = np.abs(np.gradient(q, tau, axis=0))          # rad per unit phase
    return float((rate / limits.speed).max())


def swing_angles(geom: LegGeometry, limits: LegLimits, pelvis_start: np.ndarray, pelvis_end: np.ndarray,
                 start: np.ndarray, end: np.ndarray, height: float, samples: int = 41) -> np.ndarray | None:
    """The leg's IK angles (samples, 6) along the swing of :func:`min_swing_time`, None where a sample is not
    :func:`feasible`."""
    tau = np.linspace(0.0, 1.0, samples)
    pos, _, _, _, _ = swing_trajectory(np.asarray(start)[:2], np.asarray(end)[:2], 0.0, 0.0, tau, 1.0, height)
    s = swing_trajectory(np.zeros(2), np.ones(2), 0.0, 0.0, tau, 1.0, 0.0)[0][:, 0]
    pelvis = np.asarray(pelvis_start, dtype=np.float64) + s[:, None] * (np.asarray(pelvis_end) - pelvis_start)
    if not feasible(geom, limits, pelvis, pos).all():
        return None
    eye = np.broadcast_to(np.eye(3), (samples, 3, 3))
    return leg_ik_batch(geom, (pelvis, eye), (pos, eye), use_kernel=False)


def feasible_heights(legs: tuple[LegGeometry, LegGeometry], limits: tuple[LegLimits, LegLimits],
                     pelvis_xy: np.ndarray, soles: np.ndarray, heights: np.ndarray) -> np.ndarray:
    """(N, H) bool: with the upright pelvis at ``pelvis_xy`` (N, 2) and height ``heights[h]`` both soles ``soles``
    (N, 2, 3) (right, left; flat, yaw 0; same frame, z above the floor) are :func:`feasible`."""
    ok = feasible_heights_one(legs[0], limits[0], pelvis_xy, soles[:, 0], heights)
    return ok & feasible_heights_one(legs[1], limits[1], pelvis_xy, soles[:, 1], heights)


def best_height(legs: tuple[LegGeometry, LegGeometry], limits: tuple[LegLimits, LegLimits],
                pelvis_xy: np.ndarray, soles: np.ndarray, heights: np.ndarray,
                preferred: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(height (N,), found (N,)): the highest pelvis height in ``heights`` (ascending) not above ``preferred``
    (N,) at which both soles are :func:`feasible`, else the lowest feasible one above it. Where no height is
    feasible (``found`` False), the highest one at which both soles are merely within 99 % of the legs' reach
    (the joint ranges left to the servos' clip), else the lowest height."""
    ok = feasible_heights(legs, limits, pelvis_xy, soles, heights)
    found = ok.any(axis=1)
    reach = np.ones_like(ok)
    for f, geom in enumerate(legs):
        hip = np.asarray(geom.hip_centre)
        d_xy = soles[:, f, :2] - np.asarray(geom.ankle_to_sole[:2]) - (pelvis_xy + hip[:2])
        dz = (heights[None] + hip[2]) - (soles[:, f, 2:3] - geom.ankle_to_sole[2])
        reach &= (d_xy ** 2).sum(axis=1, keepdims=True) + dz ** 2 <= (0.99 * geom.max_reach) ** 2
    ok = np.where(found[:, None], ok, reach)
    below = ok & (heights[None] <= preferred[:, None])
    above = ok & (heights[None] > preferred[:, None])
    hb = np.where(below, heights[None], -np.inf).max(axis=1)
    ha = np.where(above, heights[None], np.inf).min(axis=1)
    height = np.where(np.isfinite(hb), hb, np.where(np.isfinite(ha), ha, heights[0]))
    return height, found


def reachable_target(legs: tuple[LegGeometry, LegGeometry], limits: tuple[LegLimits, LegLimits],
                     swing: np.ndarray, pelvis_xy: np.ndarray, target: np.ndarray, home: np.ndarray,
                     heights: np.ndarray, scales: Sequence[float] = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2,
                                                                   0.1, 0.0)) -> np.ndarray:
    """The swing sole's target (N, 2) moved towards ``home`` (N, 2) (e.g. the nominal stance beside the support
    sole) by the largest of ``scales`` at which the swing leg (foot ``swing`` (N,)) reaches the floor point
    ``home + s (target - home)`` from the upright pelvis at ``pelvis_xy`` (N, 2) (e.g. predicted for the
    touch-down), at a height at which the support leg (sole at the origin) is feasible too; where no height suits
    the support leg (the pelvis predicted beyond its reach), at any height. ``home`` where no scale is feasible."""
    n = target.shape[0]
    nh = heights.size
    stance = np.zeros((n, 2, 3))
    support_ok = np.zeros((n, nh), dtype=bool)
    for f in range(2):
        mine = (1 - swing) == f
        if mine.any():
            support_ok[mine] = feasible_heights_one(legs[f], limits[f], pelvis_xy[mine], stance[mine, f], heights)
    allowed = np.where(support_ok.any(axis=1)[:, None], support_ok, True)
    best = home.copy()
    done = np.zeros(n, dtype=bool)
    for s in scales:
        cand = home + s * (target - home)
        sole = np.concatenate([cand, np.zeros((n, 1))], axis=1)
        ok = np.zeros((n, nh), dtype=bool)
        for f in range(2):
            mine = swing == f
            if mine.any():
                ok[mine] = feasible_heights_one(legs[f], limits[f], pelvis_xy[mine], sole[mine], heights)
        good = (ok & allowed).any(axis=1) & ~done
        best[good] = cand[good]
        done |= good
        if done.all():
            break
    return best


def feasible_heights_one(geom: LegGeometry, limits: LegLimits, pelvis_xy: np.ndarray, sole: np.ndarray,
                         heights: np.ndarray) -> np.ndarray:
    """(N, H) bool: :func:`feasible` for one leg, sole ``sole`` (N, 3), pelvis at ``pelvis_xy`` (N, 2) and each of
    ``heights`` (H,)."""
    n, nh = pelvis_xy.shape[0], heights.size
    pelvis = np.concatenate([np.repeat(pelvis_xy, nh, axis=0), np.tile(heights, n)[:, None]], axis=1)
    return feasible(geom, limits, pelvis, np.repeat(sole, nh, axis=0)).reshape(n, nh)
