"""TEO's N-step capture regions, in N s of a pelvis push per direction (:func:`capture_regions`).

For each push direction u (+x, -x, +y, -y) and the stepping foot that catches it (for +-x the foot on the
mid-line's side, for a lateral push the foot on the side the capture point leaves to; the other foot stands):

* r_max: the stance foot's CoP range beyond its ankle along u (the sole's toe / heel / inner edge);
* l_max: the longest step along u, ankle to ankle, that both legs reach within their commandable joint ranges
  (:func:`agents.controllers.step_reach.feasible`; search over the pelvis height and its position between the
  soles at the touch-down), lateral steps never crossing (``min_width``);
* the step time dt_s: the shortest swing of that step under the joint speed limits
  (:func:`~agents.controllers.step_reach.min_swing_time`, the pattern generator's swing trajectory), and the one the
  hip pitch torque allows (the swing leg's inertia about the hip I, a minimum-jerk swing of the hip angle
  d_theta peaks at 5.77 d_theta / dt^2 rad/s^2, so dt >= sqrt(5.77 d_theta I / tau_max));
* d_N (Koolen et al. 2012; :func:`agents.controllers.capture_region.n_step_capture_distance`) from the stance
  ankle and the impulse J_N = m omega (d_N - e), e the capture point's start (the CoM of the nominal stance)
  measured from the same ankle; N = 0 is the ankle-only bound m omega d of the whole double-support polygon
  (:func:`agents.experiments.push_sweep.ankle_only_bounds`), a lateral push's 1-step region has the far foot as
  its stance.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from biped_envs.robots.teo import teo_leg_geometry
from biped_envs.robots.stance import gravity, nominal_stance

from agents.controllers.capture_region import capture_impulse, infinite_step_capture_distance, n_step_capture_distance
from agents.controllers.step_reach import below_hip, commandable_limits, feasible, min_swing_time, swing_angles

from .push_sweep import ankle_only_bounds

DIRECTIONS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}


@dataclass(frozen=True)
class CaptureRegion:
    """One direction's capture regions (m from the stance ankle, N s of impulse; module docstring)."""

    direction: str
    swing: str
    r_max: float
    start: float
    l_max: float
    step_time_speed: float
    step_time_torque: float
    d: tuple[float, float, float, float]         # d_0, d_1, d_2, d_inf with the torque-limited step time
    impulse: tuple[float, float, float, float]   # J_0 (the ankle-only bound), J_1, J_2, J_inf
    ankle_only_bound: float


def step_pose(task: Any, direction: tuple[float, float], swing: str, length: float,
              limits: dict[str, Any], heights: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(pelvis at the touch-down (3,), swing sole (3,)) of a step of ``swing`` ("right"/"left") by ``length`` along
    ``direction`` from its nominal place (stance sole at the origin): the pelvis nearest the midpoint of the
    step's displacement (the CoM travels with the step), at the highest height at which both legs are
    :func:`feasible` within ``limits`` (side -> LegLimits); None where there is none."""
    sides = ("right", "left")
    f_sw = sides.index(swing)
    legs = [teo_leg_geometry(s) for s in sides]
    stance = sides[1 - f_sw]
    home = below_hip(legs[f_sw]) - below_hip(legs[1 - f_sw])
    sole = home + length * np.asarray(direction, dtype=np.float64)
    for lam in sorted(np.linspace(0.0, 1.0, 21), key=lambda v: abs(v - 0.5)):
        pelvis_xy = -below_hip(legs[1 - f_sw]) + lam * (sole - home)
        pelvis = np.c_[np.repeat(pelvis_xy[None], heights.size, axis=0), heights]
        ok = feasible(legs[1 - f_sw], limits[stance], pelvis, np.zeros((heights.size, 3)))
        ok &= feasible(legs[f_sw], limits[swing], pelvis, np.r_[sole, 0.0][None].repeat(heights.size, axis=0))
        if ok.any():
            return pelvis[int(np.flatnonzero(ok)[-1])].copy(), np.r_[sole, 0.0]
    return None


def swing_leg_inertia(model: mujoco.MjModel, qpos: np.ndarray, side: str, axis: str = "pitch") -> float:
    """The ``side`` leg's moment of inertia (kg m^2) about its hip ``axis`` ("pitch": y, "roll": x) joint at
    ``qpos`` (the bodies below that joint: their masses at their CoMs' distances from the axis plus their own
    inertia about it, body frames taken as world-aligned, as in the nominal pose)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    joint = model.joint(f"{side}_hip_{axis}")
    k = 1 if axis == "pitch" else 0                         # the axis index; the distance uses the other two
    axis_point = data.xanchor[joint.id]
    root = int(model.jnt_bodyid[joint.id])
    inertia = 0.0
    for b in range(model.nbody):
        body, inside = b, False
        while body > 0:
            if body == root:
                inside = True
                break
            body = int(model.body_parentid[body])
        if inside:
            r = data.xipos[b] - axis_point
            inertia += float(model.body_mass[b]) * (r[1 - k] ** 2 + r[2] ** 2) + float(model.body_inertia[b][k])
    return inertia


def capture_regions(task: Any, min_width: float = 0.18, step_height: float = 0.025, margin_deg: float = 1.0,
                    ankle_slack_deg: float = 8.0) -> list[CaptureRegion]:
    """The :class:`CaptureRegion` of each direction for a TEO task (module docstring), with the joint ranges the
    ``capture-step`` controller plans with (``margin_deg`` inside the commandable range, the ankle pitch widened by
    ``ankle_slack_deg``). The step length is the one, up to the longest feasible, whose step time (the longer of
    the speed- and the torque-limited one) gives the largest 1-step region d_1 = l e^{-omega dt} + r_max."""
    model = task.model
    stance = nominal_stance(model, task.standing_qpos, task.spec.feet)
    omega = math.sqrt(gravity(model) / stance.com_height)
    mass = stance.mass
    foot = task.spec.feet[0]
    toe, heel, half = foot.length - foot.ankle_to_heel, foot.ankle_to_heel, 0.5 * foot.width
    sole_to_ankle = 0.5 * foot.length - foot.ankle_to_heel
    bounds = ankle_only_bounds(task)
    hip_torque = {k: float(model.actuator_forcerange[model.actuator(f"right_hip_{k}").id][1])
                  for k in ("pitch", "roll")}
    legs = {s: teo_leg_geometry(s) for s in ("right", "left")}
    limits = {s: commandable_limits(task, s).shrunk(math.radians(margin_deg)).widened(4, math.radians(ankle_slack_deg))
              for s in ("right", "left")}
    heights = np.arange(0.70, 0.846, 0.005)
    pelvis_height = float(task.standing_qpos[2] - stance.floor)
    out = []
    for name, u in DIRECTIONS.items():
        lateral = u[1] != 0.0
        swing = ("left" if u[1] > 0 else "right") if lateral else "left"
        stance_side = "right" if swing == "left" else "left"
        f_st = 0 if stance_side == "right" else 1
        ankle = stance.sole_centres[f_st, :2] - np.array([sole_to_ankle, 0.0])
        start = float(np.dot(stance.com[:2] - ankle, u))
        r_max = half if lateral else (toe if u[0] > 0 else heel)
        home = below_hip(legs[swing]) - below_hip(legs[stance_side])
        offset = float(np.dot(home, u)) if lateral else 0.0      # ankle to ankle along u before the step
        joint = 1 if lateral else 2                              # hip roll for lateral steps, else hip pitch
        inertia = swing_leg_inertia(model, task.standing_qpos, swing, "roll" if lateral else "pitch")
        torque = hip_torque["roll" if lateral else "pitch"]
        pelvis0 = np.r_[-below_hip(legs[stance_side]), pelvis_height]
        best = (-math.inf, 0.0, math.inf, math.inf)
        for length in np.arange(0.02, 0.8, 0.02):
            if lateral and abs(home[1] + length * u[1]) < min_width:
                continue
            pose = step_pose(task, u, swing, float(length), limits, heights)
            if pose is None:
                break
            pelvis, sole = pose
            q = swing_angles(legs[swing], limits[swing], pelvis0, pelvis, np.r_[home, 0.0], sole, step_height)
            if q is None:
                continue
            t_speed = min_swing_time(legs[swing], limits[swing], pelvis0, pelvis, np.r_[home, 0.0], sole, step_height)
            t_torque = max(t_speed, math.sqrt(5.77 * float(np.ptp(q[:, joint])) * inertia / torque))
            l_step = offset + float(length)
            d1 = n_step_capture_distance(1, r_max, l_step, t_torque, omega)
            if d1 > best[0]:
                best = (d1, l_step, t_speed, t_torque)
        _, l_max, t_speed, t_torque = best
        ds = [n_step_capture_distance(k, r_max, l_max, t_torque, omega) for k in (0, 1, 2)]
        ds.append(infinite_step_capture_distance(r_max, l_max, t_torque, omega))
        j0 = bounds[name]["j_max"]
        js = [j0] + [capture_impulse(d, start, mass, omega) for d in ds[1:]]
        out.append(CaptureRegion(name, swing, r_max, start, l_max, t_speed, t_torque, tuple(ds), tuple(js), j0))
    return out


def format_regions(regions: list[CaptureRegion]) -> str:
    """A text table of :func:`capture_regions`."""
    lines = [f"{'dir':<4}{'swing':>6}{'r_max':>7}{'e':>7}{'l_max':>7}{'dt_v':>6}{'dt_tau':>7}"
             f"{'J0':>7}{'J1':>7}{'J2':>7}{'Jinf':>7}   (m, s, N s)"]
    for r in regions:
        lines.append(f"{r.direction:<4}{r.swing:>6}{r.r_max:7.3f}{r.start:7.3f}{r.l_max:7.3f}{r.step_time_speed:6.2f}"
                     f"{r.step_time_torque:7.2f}" + "".join(f"{j:7.1f}" for j in r.impulse))
    return "\n".join(lines)


def as_dicts(regions: list[CaptureRegion]) -> list[dict[str, Any]]:
    """JSON-able rows of :func:`capture_regions`."""
    return [asdict(r) for r in regions]
