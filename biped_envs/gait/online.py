"""Walking on velocity commands: a batched, online walking pattern generator.

Each row walks its own command ``(v_x, v_y, yaw rate)`` (m/s, m/s, rad/s; in the walking path's frame). Its
footsteps come from the command held over the preview window: every step period ``T_s = double_support +
single_support`` the walking path's centre turns by ``yaw_rate T_s`` and advances by ``R(theta) [v_x T_s,
v_y T_s]``, and the swing foot lands at the new centre, ``step_width / 2`` to its side, at the new heading (the
rule of :func:`biped_envs.gait.footsteps.plan_footsteps`). The rest of the pattern is the fixed-plan generator's,
from the same code (Kajita et al. 2003): the ZMP reference (:func:`~biped_envs.gait.zmp_reference.zmp_reference`),
cart-table preview control of the CoM (:class:`~biped_envs.gait.preview.PreviewController`, one state per row and
axis), the swing trajectories (:func:`~biped_envs.gait.swing.foot_poses`) and the support phases
(:func:`~biped_envs.gait.phases.support_phase`).

Each row holds a short plan (:class:`~biped_envs.gait.footsteps.FootstepPlan`): footstep 0 is where the ZMP rests
and the foot that swings next, footstep 1 the other foot, then the steps ahead. Its time 0 is the start of a double
support, and its tables are sampled on the tick grid. The plan is re-planned:

* at every touch-down (the next plan starts from the two planted feet, the ZMP where it is);
* when the command changes: the step in progress keeps its landing point and timing (the support phase in progress
  is not broken), and the footsteps after it follow the new command;
* from standing, when a non-zero command arrives: the first swing foot is the one on the side the command moves to
  (the sign of ``v_y``, else of the yaw rate), else the right one.

A zero command ends the walk with a closing step that brings the swing foot beside the stance foot. The ZMP then
moves to the midpoint of the soles in double support, and the row stands in ``FINAL_STANCE`` until the next non-zero
command. The preview controller runs in coordinates relative to a per-row origin (the stance footstep of the current
plan), so its truncated preview sum (Kajita's law is not translation invariant: ``Gx[0] + sum Gp != 0``) never sees
large coordinates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped_envs.gait.footsteps import LEFT, RIGHT, FootstepPlan, place_footstep
from biped_envs.gait.pattern_generator import GaitParameters
from biped_envs.gait.phases import support_phase
from biped_envs.gait.preview import PreviewController
from biped_envs.gait.swing import foot_poses
from biped_envs.gait.zmp_reference import zmp_reference
from biped_envs.validation import check_int, check_positive

__all__ = ["CommandGait", "CommandPatternGenerator", "STOP_SPEED"]

FloatArray = NDArray[np.float64]

#: commands whose every component is below this (m/s, rad/s) are a stop
STOP_SPEED = 1e-6


@dataclass(frozen=True)
class CommandGait:
    """The gait of a command-driven walk: the pattern generator's parameters (``T``, ``z_c``, preview, swing
    height), the phase durations (s) and the lateral distance between the ZMP rest points of the feet (m)."""

    params: GaitParameters
    single_support: float
    double_support: float
    step_width: float

    def __post_init__(self) -> None:
        check_positive("single_support", self.single_support)
        check_positive("double_support", self.double_support)
        check_positive("step_width", self.step_width)

    @property
    def step_period(self) -> float:
        return self.single_support + self.double_support


class CommandPatternGenerator:
    """Per-row walking patterns from velocity commands (module docstring).

    Args:
        gait: :class:`CommandGait`. start_feet: ``(2, 2)`` ZMP rest points of the right and left foot at reset.
        start_yaw: the walking path's heading at reset (rad). n_rows: rows.

    Per tick: :meth:`sample` reads the rows' current targets; :meth:`advance` takes the commands of the next
    tick, steps every row's CoM by one period and re-plans where needed.
    """

    def __init__(self, gait: CommandGait, start_feet: FloatArray, start_yaw: float, n_rows: int):
        self.gait = gait
        p = gait.params
        self.T = p.T
        self.n_rows = check_int("n_rows", n_rows, low=1)
        self.start_feet = np.asarray(start_feet, dtype=np.float64).reshape(2, 2)
        self.start_yaw = float(start_yaw)
        gains = p.gains()
        self.n_preview = n = gains.n_preview
        self.period_ticks = int(round(gait.step_period / p.T))
        self._ds_ticks = int(round(gait.double_support / p.T))
        # steps ahead in a plan: the window of the last tick of its first step reaches its end
        self.steps_ahead = int(math.ceil((n + 1) * p.T / gait.step_period)) + 2
        # a walk from standing holds the ZMP one preview time before its first transition (the CoM starts at rest,
        # as a fixed plan's initial hold makes it: without it the cart-table ZMP swings 0.1 m off the reference)
        self.start_hold = self.n_preview * p.T
        self.length = self.period_ticks * (self.steps_ahead + 1) + 2 * n + 2
        b, L = self.n_rows, self.length
        self.zref = np.zeros((b, L, 2))
        self.feet_pos = np.zeros((b, L, 2, 3))
        self.feet_yaw = np.zeros((b, L, 2))
        self.phase = np.zeros((b, L), dtype=np.int8)
        self.time_in_phase = np.zeros((b, L))
        self.next_steps = np.zeros((b, L, 2, 3))      # the next two footsteps to land: x, y, yaw
        self.next_side = np.zeros((b, L, 2), dtype=np.int8)
        self.landed = np.zeros((b, L), dtype=np.int64)
        self.j = np.zeros(b, dtype=np.int64)
        self.command = np.zeros((b, 3))
        self.walking = np.zeros(b, dtype=bool)          # the row's plan has steps
        self.touch_down_tick = np.zeros(b, dtype=np.int64)   # the tick of the plan's first touch-down
        self.steps_before = np.zeros(b, dtype=np.int64)
        self.origin = np.zeros((b, 2))
        self.plans: list[FootstepPlan | None] = [None] * b
        self._start: list[FloatArray] = [np.zeros(2)] * b
        self._centres: list[FloatArray] = [np.zeros((2, 2))] * b
        self.controller = PreviewController(gains, (2, b))
        self._shift_gain = (float(gains.Gx[0]) + float(np.sum(gains.Gp))) / float(gains.Gi)
        self.reset()

    # ------------------------------------------------------------------ plans
    def _footsteps_after(self, centre: FloatArray, heading: float, side: int, command: FloatArray,
                         closing: bool) -> tuple[list[FloatArray], list[float], list[int], list[FloatArray]]:
        """The footsteps that follow one at ``centre``, ``heading`` on ``side`` under ``command`` held:
        ``steps_ahead`` advancing steps, or for a stop one closing step (none if the last one already closed)."""
        g = self.gait
        ts = g.step_period
        pos, yaw, sides, centres = [], [], [], []
        stop = bool(np.all(np.abs(command) < STOP_SPEED))
        if stop:
            if not closing:
                sd = -side
                pos.append(place_footstep(centre, heading, sd, g.step_width))
                yaw.append(heading)
                sides.append(sd)
                centres.append(centre.copy())
            return pos, yaw, sides, centres
        vx, vy, wz = (float(v) for v in command)
        c, th, sd = centre.copy(), heading, side
        for _ in range(self.steps_ahead):
            th += wz * ts
            c = c + np.array([math.cos(th) * vx * ts - math.sin(th) * vy * ts,
                              math.sin(th) * vx * ts + math.cos(th) * vy * ts])
            sd = -sd
            pos.append(place_footstep(c, th, sd, g.step_width))
            yaw.append(th)
            sides.append(sd)
            centres.append(c.copy())
        return pos, yaw, sides, centres

    def _set_plan(self, r: int, positions: list[FloatArray], yaw: list[float], sides: list[int],
                  centres: list[FloatArray], start: FloatArray, first_lift: float | None = None) -> None:
        """Row ``r``'s plan (footsteps, their walking-path centres) and its tables from tick 0 of the plan."""
        g = self.gait
        k = len(positions)
        lift = np.zeros(k)
        land = np.zeros(k)
        first = g.double_support if first_lift is None else first_lift
        for i in range(2, k):
            lift[i] = first + (i - 2) * g.step_period
            land[i] = lift[i] + g.single_support
        plan = FootstepPlan(np.array(positions), np.array(yaw), np.array(sides, dtype=np.int8), lift, land,
                            g.double_support, g.single_support, 0.0, self.length * self.T)
        t = np.arange(self.length) * self.T
        self.zref[r], _ = zmp_reference(plan, t, start)
        self.feet_pos[r], _, self.feet_yaw[r] = foot_poses(plan, t, g.params.step_height)
        ph, _, tip = support_phase(plan, t)
        self.phase[r] = ph
        self.time_in_phase[r] = tip
        done = np.searchsorted(plan.touch_down[2:], t + 1e-9, side="right")
        idx = np.stack([np.minimum(done + 2, k - 1), np.minimum(done + 3, k - 1)], axis=1)
        self.next_steps[r, :, :, :2] = plan.positions[idx]
        self.next_steps[r, :, :, 2] = plan.yaw[idx]
        self.next_side[r] = plan.side[idx]
        self.landed[r] = done
        self.plans[r] = plan
        self._start[r] = np.asarray(start, dtype=np.float64).copy()
        self._centres[r] = np.array(centres)
        self.walking[r] = plan.n_steps > 0
        self.touch_down_tick[r] = int(round(land[2] / self.T)) if k > 2 else 0

    def _recentre(self, r: int, origin: FloatArray) -> None:
        """Move row ``r``'s preview coordinates to ``origin``. The CoM and its ZMP shift by ``-d``; the law
        ``u = -Gi E - Gx x - sum_j Gp(j) w_j`` would then change by ``(Gx[0] + sum Gp) d`` (it is not
        translation invariant), so the error sum ``E`` takes ``+(Gx[0] + sum Gp) d / Gi``: every later ``u``, and
        so the pattern, is the one the unshifted controller would give."""
        d = origin - self.origin[r]
        c = self.controller
        c.state[:, r, 0] -= d
        c.zmp[:, r] -= d
        c.error_sum[:, r] += self._shift_gain * d
        self.origin[r] = origin

    def _stand(self, r: int, feet: FloatArray, yaw: float, start: FloatArray) -> None:
        """Row ``r`` standing on ``feet`` (right, left rest points): the ZMP from ``start`` to their midpoint."""
        mid = 0.5 * (feet[0] + feet[1])
        self._set_plan(r, [feet[0], feet[1]], [yaw, yaw], [RIGHT, LEFT], [mid, mid], start)
        # a standing plan has no transition of its own: blend start -> midpoint over one double support
        if np.any(start != mid):
            from biped_envs.gait.profiles import min_jerk
            s, _, _ = min_jerk(np.arange(self.length) * self.T / self.gait.double_support)
            self.zref[r] = start + s[:, None] * (mid - start)

    def _walk_from(self, r: int, stance: tuple[FloatArray, FloatArray], sides: tuple[int, int],
                   yaws: tuple[float, float], centres: tuple[FloatArray, FloatArray], start: FloatArray,
                   closing: bool, hold: float = 0.0) -> None:
        """A new plan for row ``r`` from two planted feet: footstep 0 (the next swing foot), footstep 1."""
        last_c, last_yaw = centres[1], yaws[1]
        pos, yaw, sd, cen = self._footsteps_after(last_c, last_yaw, sides[1], self.command[r], closing)
        if not pos:                                     # a stop after a closing step: stand
            feet = np.array([stance[0], stance[1]]) if sides[0] == RIGHT else np.array([stance[1], stance[0]])
            self._stand(r, feet, last_yaw, start)
            return
        self._set_plan(r, [stance[0], stance[1], *pos], [yaws[0], yaws[1], *yaw], [sides[0], sides[1], *sd],
                       [centres[0], centres[1], *cen], start, first_lift=hold + self.gait.double_support)

    # ------------------------------------------------------------------ rows
    def reset(self, rows: NDArray[np.int64] | slice | None = None, commands: FloatArray | None = None) -> None:
        """Rows back to standing on the start feet, CoM at rest above their midpoint; with ``commands`` (n, 3)
        they start walking them at once."""
        sel = np.arange(self.n_rows)[slice(None) if rows is None else rows]
        mid = 0.5 * (self.start_feet[0] + self.start_feet[1])
        for i, r in enumerate(sel):
            self.j[r] = 0
            self.steps_before[r] = 0
            self.origin[r] = mid
            self.command[r] = 0.0
            self._stand(int(r), self.start_feet, self.start_yaw, mid)
            self.controller.reset((slice(None), int(r)), 0.0)
            if commands is not None:
                self._command_changed(int(r), np.asarray(commands, dtype=np.float64)[i])

    def _command_changed(self, r: int, command: FloatArray) -> None:
        self.command[r] = command
        plan = self.plans[r]
        j = self.j[r]
        t = j * self.T
        here = self.zref[r, j].copy()
        moving = bool(np.any(np.abs(command) >= STOP_SPEED))
        if not self.walking[r] or t + 1e-9 >= plan.walk_end:    # standing (or a finished closing step)
            if not moving:
                return
            self._restart(r, here, command)
            return
        # walking: keep the step in progress (footsteps 0-2 and their timing), re-plan the ones after it
        k0 = 3
        pos, yaw, sd, cen = self._footsteps_after(self._centres[r][2], float(plan.yaw[2]), int(plan.side[2]),
                                                  command, closing=self._is_closing(r, 2))
        shift = j                                        # keep the plan's clock: tables restart at its tick 0
        self._set_plan(r, [*plan.positions[:k0], *pos], [*plan.yaw[:k0], *yaw], [*plan.side[:k0], *sd],
                       [*self._centres[r][:k0], *cen], self._start[r], first_lift=float(plan.lift_off[2]))
        self.j[r] = shift

    def _is_closing(self, r: int, i: int) -> bool:
        """Whether footstep ``i`` of row ``r``'s plan closed the stance (its centre is its predecessor's)."""
        c = self._centres[r]
        return i >= 1 and bool(np.all(c[i] == c[i - 1]))

    def _restart(self, r: int, here: FloatArray, command: FloatArray) -> None:
        """Start row ``r`` walking from standing: the first swing foot leads towards the command's side."""
        plan = self.plans[r]
        lead = LEFT if (command[1] > 0.0 or (command[1] == 0.0 and command[2] > 0.0)) else RIGHT
        feet = {int(s): plan.positions[i] for i, s in enumerate(plan.side[-2:], start=plan.positions.shape[0] - 2)}
        yaw = float(plan.yaw[-1])
        centre = 0.5 * (feet[RIGHT] + feet[LEFT])
        self.steps_before[r] += int(self.landed[r, self.j[r]])
        self._recentre(r, feet[-lead])
        self.j[r] = 0
        self._walk_from(r, (feet[lead], feet[-lead]), (lead, -lead), (yaw, yaw), (centre, centre), here, False,
                        self.start_hold)

    def _touch_down(self, r: int) -> None:
        """Row ``r``'s first step landed: a new plan from the two planted feet (footsteps 1 and 2)."""
        plan = self.plans[r]
        here = self.zref[r, self.j[r]].copy()
        self.steps_before[r] += int(self.landed[r, self.j[r]])
        self._recentre(r, plan.positions[2])
        self.j[r] = 0
        c = self._centres[r]
        self._walk_from(r, (plan.positions[1], plan.positions[2]), (int(plan.side[1]), int(plan.side[2])),
                        (float(plan.yaw[1]), float(plan.yaw[2])), (c[1], c[2]), here, self._is_closing(r, 2))

    # ------------------------------------------------------------------ ticks
    def sample(self) -> dict[str, FloatArray]:
        """The rows' targets at their current tick (world frame, fresh arrays): ``com``, ``com_vel``, ``com_acc``
        (n, 3; z = z_c), ``zmp_ref`` and the cart-table ``zmp`` (n, 2), ``feet_pos`` (n, 2, 3), ``feet_yaw``
        (n, 2) (ZMP rest points of the right and left foot), ``phase`` (n,), ``time_in_phase`` (n,),
        ``next_steps`` (n, 2, 3), ``steps_completed`` (n,) (touch-downs since reset)."""
        rows = np.arange(self.n_rows)
        j = self.j
        st = self.controller.state                       # (2, n, 3)
        kin = np.zeros((3, self.n_rows, 3))
        kin[:, :, :2] = st.transpose(2, 1, 0)
        kin[0, :, :2] += self.origin
        kin[0, :, 2] = self.gait.params.z_c
        return {"com": kin[0], "com_vel": kin[1], "com_acc": kin[2], "zmp_ref": self.zref[rows, j].copy(),
                "zmp": self.controller.zmp.T + self.origin, "feet_pos": self.feet_pos[rows, j].copy(),
                "feet_yaw": self.feet_yaw[rows, j].copy(), "phase": self.phase[rows, j].copy(),
                "time_in_phase": self.time_in_phase[rows, j].copy(), "next_steps": self.next_steps[rows, j].copy(),
                "steps_completed": self.steps_before + self.landed[rows, j]}

    def advance(self, commands: FloatArray) -> None:
        """One period for every row: the CoM steps on the current window, then the clock, then the re-plans
        (touch-downs, changed commands (n, 3), starts from standing)."""
        n = self.n_preview
        rows = np.arange(self.n_rows)
        idx = self.j[:, None] + np.arange(n + 1)[None, :]
        window = self.zref[rows[:, None], idx] - self.origin[:, None, :]      # (n, N+1, 2)
        self.controller.step(np.ascontiguousarray(window.transpose(2, 0, 1)))
        self.j += 1
        commands = np.asarray(commands, dtype=np.float64).reshape(self.n_rows, 3)
        for r in range(self.n_rows):
            plan = self.plans[r]
            if self.walking[r] and plan.n_steps > 1 and self.j[r] >= self.touch_down_tick[r]:
                self._touch_down(r)
            if np.any(commands[r] != self.command[r]):
                self._command_changed(r, commands[r])
            elif self.j[r] >= self.length - n - 2:            # standing for long: restart the tables' clock
                self.steps_before[r] += int(self.landed[r, self.j[r]])
                self._stand(r, self._planted(r), float(plan.yaw[-1]), self.zref[r, self.j[r]].copy())
                self.j[r] = 0

    def _planted(self, r: int) -> FloatArray:
        """Row ``r``'s feet (right, left rest points) at the end of its plan."""
        plan = self.plans[r]
        out = np.zeros((2, 2))
        for i in range(plan.positions.shape[0]):
            out[0 if plan.side[i] == RIGHT else 1] = plan.positions[i]
        return out
