"""Footstep plans as data: sole-centre positions, yaw, side and timing of every footstep.

Timing (Kajita et al. 2003, §4: the ZMP rests on the stance foot during single support and moves
to the next foot during double support): footsteps 0 and 1 are the initial stance (right, left).
Swing step ``i >= 2`` moves the foot of footstep ``i - 2`` (same side) to footstep ``i`` while
footstep ``i - 1`` supports. Each swing step is a double-support phase of ``double_support`` s
followed by a single-support (swing) phase of ``single_support`` s; the first double support
starts after ``initial_hold`` s. The walk starts and ends with half steps: the feet start side by
side, each advancing step places the swing foot ``step_length`` ahead of the stance foot (the
first moves the foot by one step length, the middle ones by a stride of two), and a closing step
brings the trailing foot beside the leading one.

Validation (:func:`validate_plan`) rejects empty plans, swing soles that overlap the stance sole
rectangle, and steps longer than the leg's reach.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_envs.physics import sole_corners
from biped_envs.validation import check_bool, check_int, check_positive, check_real

__all__ = ["LEFT", "RIGHT", "FootstepPlan", "place_footstep", "plan_footsteps", "plan_from_velocity",
           "validate_plan", "max_step_length"]

#: ``side`` codes of a footstep.
LEFT: int = 1
RIGHT: int = -1

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FootstepPlan:
    """A footstep plan (arrays are read-only).

    Attributes:
        positions: ``(K, 2)`` sole-centre positions on the ground (m, world).
        yaw: ``(K,)`` sole yaw (rad).
        side: ``(K,)`` int8, :data:`LEFT` or :data:`RIGHT`.
        lift_off: ``(K,)`` time the swing foot leaves footstep ``i - 2`` (s); 0 for the stance pair.
        touch_down: ``(K,)`` time it lands on footstep ``i`` (s); 0 for the stance pair.
        double_support: duration of each double-support phase (s).
        single_support: duration of each swing (s).
        initial_hold: time before the first double support (s).
        final_hold: time the final stance is held after the last double support (s).
    """

    positions: FloatArray
    yaw: FloatArray
    side: NDArray[np.int8]
    lift_off: FloatArray
    touch_down: FloatArray
    double_support: float
    single_support: float
    initial_hold: float
    final_hold: float

    def __post_init__(self) -> None:
        k = np.asarray(self.positions).shape[0] if np.ndim(self.positions) == 2 else 0
        if k < 2:
            raise ValueError(f"FootstepPlan: positions has {k} footsteps; a plan needs at least the "
                             "initial stance pair (2 footsteps, shape (K, 2))")
        for name in ("positions", "yaw", "side", "lift_off", "touch_down"):
            a = np.array(getattr(self, name), copy=True)
            if a.shape[0] != k:
                raise ValueError(f"FootstepPlan: {name} has {a.shape[0]} entries, expected {k}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def n_steps(self) -> int:
        """Number of swing steps (``K - 2``)."""
        return int(self.positions.shape[0]) - 2

    @property
    def walk_end(self) -> float:
        """Touch-down time of the last swing step (the initial hold if there is none)."""
        return float(self.touch_down[-1]) if self.n_steps else self.initial_hold

    @property
    def duration(self) -> float:
        """End of the plan: last touch-down, final double support, final hold."""
        return self.walk_end + self.double_support + self.final_hold


def place_footstep(center: FloatArray, heading: float, side: int, width: float) -> FloatArray:
    """The sole position of a footstep on ``side`` (:data:`LEFT` / :data:`RIGHT`) ``width / 2`` to the side of the
    walking path's centre ``center`` at ``heading``."""
    off = 0.5 * width * side
    return center + np.array([-math.sin(heading) * off, math.cos(heading) * off])


def plan_footsteps(steps: int, step_length: float, step_width: float, turn_deg: float = 0.0,
                   lateral: float = 0.0, *, single_support: float = 0.7,
                   double_support: float = 0.3, initial_hold: float = 1.5, final_hold: float = 1.5,
                   first_side: int | None = None, close: bool = True,
                   start: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> FootstepPlan:
    """Plan ``steps`` advancing steps (and a closing step) from a side-by-side stance.

    The walking path is a sequence of centre poses ``(c_k, theta_k)``: ``theta_k = theta_0 + k
    turn``, ``c_k = c_{k-1} + R(theta_k) [step_length, lateral]``; footstep ``k`` sits at
    ``c_k + R(theta_k) [0, +-step_width/2]`` with yaw ``theta_k``. ``steps = 0`` is a standing
    (stop) plan: the stance pair only.

    Args:
        steps: number of advancing steps (>= 0). step_length: forward advance per step (m, may be
            negative). step_width: distance between the sole centres across (m, > 0).
        turn_deg: heading change per step (deg). lateral: sideways advance per step (m, left +).
        single_support, double_support: phase durations (s, > 0). initial_hold: >= 0 s before
            the first double support (hold at least one preview time). final_hold: >= 0 s.
        first_side: side of the first swing foot; default: the side the walk moves to (sign of
            ``lateral``, else of ``turn_deg``), else RIGHT. close: add the closing half step.
        start: initial centre pose ``(x, y, yaw)`` (m, m, rad).
    """
    steps = check_int("steps", steps, low=0)
    step_length = check_real("step_length", step_length)
    step_width = check_positive("step_width", step_width)
    turn = math.radians(check_real("turn_deg", turn_deg, low=-90.0, high=90.0))
    lateral = check_real("lateral", lateral)
    single_support = check_positive("single_support", single_support)
    double_support = check_positive("double_support", double_support)
    initial_hold = check_real("initial_hold", initial_hold, low=0.0)
    final_hold = check_real("final_hold", final_hold, low=0.0)
    close = check_bool("close", close)
    if first_side is None:
        lead = lateral if lateral != 0.0 else turn
        first_side = LEFT if lead > 0.0 else RIGHT
    if first_side not in (LEFT, RIGHT):
        raise ValueError(f"first_side={first_side!r} must be LEFT ({LEFT}) or RIGHT ({RIGHT})")
    x0, y0, th0 = (check_real(f"start[{i}]", v) for i, v in enumerate(start))

    center = np.array([x0, y0])
    heading = th0
    pos = [place_footstep(center, heading, first_side, step_width),
           place_footstep(center, heading, -first_side, step_width)]
    yaw = [heading, heading]
    side = [first_side, -first_side]
    for k in range(steps):
        heading += turn
        c, s = math.cos(heading), math.sin(heading)
        center = center + np.array([c * step_length - s * lateral, s * step_length + c * lateral])
        sd = first_side if k % 2 == 0 else -first_side
        pos.append(place_footstep(center, heading, sd, step_width))
        yaw.append(heading)
        side.append(sd)
    if close and steps > 0:
        sd = -side[-1]
        pos.append(place_footstep(center, heading, sd, step_width))
        yaw.append(heading)
        side.append(sd)
    k_total = len(pos)
    lift = np.zeros(k_total)
    land = np.zeros(k_total)
    period = double_support + single_support
    for i in range(2, k_total):
        lift[i] = initial_hold + (i - 2) * period + double_support
        land[i] = lift[i] + single_support
    return FootstepPlan(np.array(pos), np.array(yaw), np.array(side, dtype=np.int8), lift, land,
                        double_support, single_support, initial_hold, final_hold)


def plan_from_velocity(vx: float, steps: int, step_width: float, vy: float = 0.0,
                       yaw_rate: float = 0.0, *, single_support: float = 0.7,
                       double_support: float = 0.3, **kwargs: object) -> FootstepPlan:
    """Plan from a commanded walking velocity: per step (period ``T_s = single + double support``)
    the centre advances ``vx T_s`` forward, ``vy T_s`` sideways and turns ``yaw_rate T_s``.

    Args:
        vx, vy: commanded velocity (m/s). yaw_rate: rad/s. Other arguments as :func:`plan_footsteps`.
    """
    vx = check_real("vx", vx)
    vy = check_real("vy", vy)
    yaw_rate = check_real("yaw_rate", yaw_rate)
    period = check_positive("single_support", single_support) + check_positive("double_support",
                                                                                double_support)
    return plan_footsteps(steps, vx * period, step_width, math.degrees(yaw_rate * period),
                          vy * period, single_support=single_support,
                          double_support=double_support, **kwargs)  # type: ignore[arg-type]


def max_step_length(leg_length: float, hip_height: float) -> float:
    """Largest horizontal foot-to-foot distance with both legs (hip-to-ankle length ``l``) at full
    reach under a hip at height ``h`` above the ankles: ``2 sqrt(l^2 - h^2)`` (m).

    For HOAP-3 ``l`` = thigh + shank = 0.105 + 0.105 m (HOAP-3 instruction manual, Table 6.1-2).
    """
    leg_length = check_positive("leg_length", leg_length)
    hip_height = check_positive("hip_height", hip_height)
    if hip_height >= leg_length:
        raise ValueError(f"hip_height={hip_height!r} must be < leg_length={leg_length!r}")
    return 2.0 * math.sqrt(leg_length ** 2 - hip_height ** 2)


def _rectangles_overlap(a: FloatArray, b: FloatArray) -> bool:
    """Separating-axis test of two convex quadrilaterals ``(4, 2)`` (touching counts as apart)."""
    for poly in (a, b):
        for i in range(4):
            e = poly[(i + 1) % 4] - poly[i]
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + 1e-12 or pb.max() <= pa.min() + 1e-12:
                return False
    return True


def validate_plan(plan: FootstepPlan, sole_length: float, sole_width: float,
                  reach: float | None = None, min_steps: int = 0) -> FootstepPlan:
    """Check a plan against the feet and legs; return it unchanged or raise ``ValueError``.

    * empty: fewer than ``min_steps`` swing steps (``min_steps = 0`` accepts a standing plan; a
      plan without the stance pair cannot even be built, see :class:`FootstepPlan`);
    * self-intersection: the sole rectangle of each footstep must not overlap the stance sole of
      the previous footstep (the foot it is placed beside), nor the initial pair each other;
    * reach: the distance from each footstep to the stance footstep must not exceed ``reach``
      (e.g. :func:`max_step_length`).
    """
    sole_length = check_positive("sole_length", sole_length)
    sole_width = check_positive("sole_width", sole_width)
    if reach is not None:
        reach = check_positive("reach", reach)
    min_steps = check_int("min_steps", min_steps, low=0)
    if plan.n_steps < min_steps:
        raise ValueError(f"empty plan: {plan.n_steps} swing steps, min_steps={min_steps} required")
    if not np.all(np.isfinite(plan.positions)) or not np.all(np.isfinite(plan.yaw)):
        raise ValueError("FootstepPlan: positions and yaw must be finite")
    corners = sole_corners(plan.positions, plan.yaw, sole_length, sole_width)
    for i in range(1, plan.positions.shape[0]):
        if plan.side[i] == plan.side[i - 1]:
            raise ValueError(f"footstep {i}: side {int(plan.side[i])} repeats the stance side; "
                             "footsteps must alternate")
        if _rectangles_overlap(corners[i], corners[i - 1]):
            raise ValueError(
                f"footstep {i} at {plan.positions[i].round(4).tolist()} (yaw "
                f"{math.degrees(plan.yaw[i]):.1f} deg): its {sole_length} x {sole_width} m sole "
                f"overlaps the stance sole of footstep {i - 1} at "
                f"{plan.positions[i - 1].round(4).tolist()}; widen step_width or reduce lateral/turn")
        if reach is not None:
            d = float(np.linalg.norm(plan.positions[i] - plan.positions[i - 1]))
            if d > reach:
                raise ValueError(f"footstep {i}: distance {d:.4f} m to the stance foot exceeds the "
                                 f"leg's reach={reach:.4f} m; shorten step_length/lateral")
    return plan
