"""Capture-point stepping for standing TEO (policy ``capture-step``, env ``biped_envs/TEOBalance-v0``).

Per control step, on a batch of observations (blocks read through the task's ``obs_layout`` only), each row is in
one of four modes:

``STAND``
    the ``balance`` law (:class:`agents.controllers.balance.BalancePolicy`, composed: its targets are this mode's
    action; the config's ``balance`` mapping overrides ``balance.yaml``, and the roll joints take their targets from
    a second ``BalancePolicy`` with ``balance_frontal`` on top: ``balance``'s law is separable by axis, so this is
    ``balance`` with frontal-plane gains of its own, the hip strategy sideways only) while the capture point
    xi = c + c_dot / omega (relative to the mid-feet point) stays inside the *safe region*, the support rectangle
    shrunk by ``safe_margin`` (x) and ``lateral_margin`` (y). When xi leaves it a recovery step starts, with the
    foot chosen by :func:`agents.controllers.step_planner.swing_foot` (the foot on the side xi leaves to for a side
    step, else the foot trailing along xi's direction).
``SWING``
    single support on the other foot, re-planned every tick from the measured state
    (:mod:`agents.controllers.stance_frame`, the frame of the support sole). With the stance CoP ``p`` at the point
    of the support sole nearest to xi (the ankle strategy at its limit) and ``remaining`` the time left of the
    swing, the capture point at touch-down is xi_td = p + (xi - p) e^{omega remaining} (Pratt et al. 2006;
    Englsberger et al. 2015) and the target is ``xi_td + capture_offset`` along the step (``side_offset`` for a
    side step; :func:`~agents.controllers.step_planner.capture_step_target`, the legs never cross), moved in until
    both legs reach it from the pelvis predicted at the touch-down (:func:`~agents.controllers.step_reach.
    reachable_target`: the leg IK inside the commandable joint range). The target freezes after ``freeze_phase``
    of the swing; the sole follows the pattern generator's swing trajectory (:func:`biped_envs.gait.swing.
    swing_trajectory`) from its lift-off position, ``step_time`` s long, ``step_height`` high. The touch-down time
    follows contact: the swing ends when the swing foot's normal force reaches ``touchdown_force`` m g after
    ``touchdown_phase`` of the swing (an early touch-down), or ``touchdown_timeout`` s after the planned end (the
    sole pressed down meanwhile).
``DOUBLE``
    double support on the landed soles: the DCM law p_d = xi + k_xi (xi - c_ref) (Englsberger et al. 2015), c_ref
    the CoM reference moving from where the touch-down left the CoM to ``balance``'s reference of the soles'
    midpoint (as measured: an unloaded foot may slide, and the reference follows it) as a first-order lag of
    ``rest_time``; p_d is shared between the feet by the lever rule (:func:`agents.controllers.leg_statics.
    distribute_cop`) and the pelvis target follows c_ref. If xi leaves this stance's safe region (the landed soles'
    bounding box shrunk by the same margins) after ``double_min`` s, another recovery step follows (several steps
    where one is not enough: N-step capturability, Koolen et al. 2012). A stance within ``close_tol`` of the
    nominal one goes back to ``STAND`` (the ``balance`` law itself); with ``close_step`` a settled stance (xi
    within ``settle_tol`` of ``balance``'s reference, the CoM slower than ``settle_speed``, ``settle_time`` s after
    the touch-down) shifts its weight for a closing step.
``SHIFT``
    the weight shift of a closing step: the same DCM law with c_ref moving over the centre of the foot that stays
    (the one nearer to xi) with ``shift_time``; within ``shift_tol`` of it, and the other foot carrying under a
    quarter of the weight, that foot takes a closing step (a ``SWING`` to the nominal stance beside the staying
    one; a push during it, xi_td leaving the support sole, turns it into a recovery step).

Joint targets outside ``STAND`` (:meth:`CaptureStepPolicy.leg_targets`): the analytic leg IK of both legs
(:func:`biped_envs.robots.leg_ik.leg_ik_batch`) for the pelvis at its measured horizontal position (in single
support the CoM falls freely over the stance foot, as the LIPM does) or at c_ref's (double support), at the highest
height at which both soles are reachable (:func:`~agents.controllers.step_reach.best_height`); the swing leg for
the measured pelvis orientation (its sole lands where planned however the trunk leans), a supporting leg for the
measured tilt scaled by ``1 - upright_gain``; plus each loaded leg's static feed-forward ``tau / kp``
(:func:`agents.controllers.leg_statics.static_leg_torques`: its share of the ground reaction at its CoP carried
through the leg, ``zmp-preview``'s deflection compensation, scaled by ``feedforward_gain``) and the swing leg's
servo-lag lead ``velocity_lead (kv / kp) dq/dt``.

Gains: ``configs/controllers/capture_step.yaml``, read like ``balance.yaml`` (:func:`agents.controllers.common.
policy_settings`); policy kwargs override them (unknown keys are rejected).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Mapping

import numpy as np

from biped_envs.gait.swing import swing_trajectory
from biped_envs.robots.leg_ik import leg_ik_batch
from biped_envs.robots.teo import teo_leg_geometry
from biped_envs.validation import check_bool, check_real

from ..policy import BatchPolicy
from .capture_region import predicted_com
from .balance import BalancePolicy
from .common import policy_settings
from .leg_statics import distribute_cop, static_leg_torques
from .stance_frame import LEFT, RIGHT, StanceState, heading, rotation, stance_state
from .step_planner import capture_step_target, side_step, sole_clip, swing_foot, touchdown_capture_point
from .step_reach import LEG_KINDS, best_height, commandable_limits, reachable_target

#: the modes of a row (module docstring)
STAND, SWING, DOUBLE, SHIFT = 0, 1, 2, 3
MODE_NAMES = ("stand", "swing", "double", "shift")
#: kinds of a step
RECOVERY, CLOSING = 0, 1

_PHASES = ("freeze_phase", "touchdown_phase", "upright_gain")
_POSITIVE = ("step_time", "rest_time", "shift_time")


@dataclass(frozen=True)
class CaptureStepGains:
    """The stepping gains (module docstring; ``configs/controllers/capture_step.yaml`` documents each)."""

    safe_margin: float
    lateral_margin: float
    step_time: float
    step_height: float
    capture_offset: float
    side_offset: float
    min_width: float
    cop_margin: float
    freeze_phase: float
    touchdown_phase: float
    touchdown_force: float
    touchdown_timeout: float
    upright_gain: float
    ankle_slack_deg: float
    feedforward_gain: float
    ankle_max_deg: float
    velocity_lead: float
    pelvis_drop: float
    rest_time: float
    double_min: float
    close_step: bool
    close_tol: float
    settle_tol: float
    settle_speed: float
    settle_time: float
    shift_time: float
    shift_tol: float
    k_xi: float
    min_load: float
    balance: Mapping[str, Any] = field(default_factory=dict)
    balance_frontal: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("balance", "balance_frontal"):
                if not isinstance(value, Mapping):
                    raise TypeError(f"capture-step {f.name}={value!r} must be a mapping of balance gains")
                value = dict(value)
            elif f.name == "close_step":
                value = check_bool("capture-step close_step", value)
            else:
                value = check_real(f"capture-step {f.name}", value, low=None if f.name == "lateral_margin" else 0.0,
                                   low_open=f.name in _POSITIVE,
                                   high=1.0 if f.name in _PHASES else None)
            object.__setattr__(self, f.name, value)


class CaptureStepPolicy(BatchPolicy):
    """Capture-point stepping composed with ``balance`` (module docstring) on batches (N, obs_dim)."""

    def __init__(self, env: Any, **kwargs: Any):
        task = env.unwrapped.task
        feet = getattr(getattr(task, "spec", None), "feet", ())
        if len(feet) != 2 or not hasattr(task, "standing_qpos"):
            env_id = getattr(getattr(env.unwrapped, "spec", None), "id", None) or type(task).__name__
            raise ValueError(f"policy 'capture-step' needs a biped with two feet (biped_envs/TEOBalance-v0); "
                             f"env {env_id} has {len(feet)} foot")
        self.gains = gains = policy_settings(CaptureStepGains, "capture_step.yaml", kwargs, "capture-step")
        self.balance = balance = BalancePolicy(env, **gains.balance)
        #: ``balance`` with the frontal plane's gains (``balance`` updated by ``balance_frontal``), whose ankle- and
        #: hip-roll targets replace ``balance``'s: its law is separable by axis (p_d, the clip and the hip strategy
        #: act per axis; pitch joints take x, roll joints y), so this is ``balance`` with per-plane gains, e.g. the
        #: hip strategy sideways, which TEO's 126 N m hip roll drives, not forwards, where its 39 N m hip pitch
        #: does not (and costs the stepping its trunk)
        self.frontal = BalancePolicy(env, **{**gains.balance, **gains.balance_frontal}) \
            if gains.balance_frontal else None
        self.roll_cols = np.concatenate([balance.i_ankle_roll, balance.i_hip_roll])
        self.task = task
        self.dt = float(task.dt)
        joints = list(task.joints)
        self.legs = (teo_leg_geometry("right"), teo_leg_geometry("left"))
        #: the legs' commandable ranges (1 deg inside), the ankle pitch widened by ``ankle_slack_deg`` (a sole may
        #: land tilted on its toe or heel and flatten under load)
        self.limits = tuple(commandable_limits(task, side).shrunk(math.radians(1.0)).widened(
            LEG_KINDS.index("ankle_pitch"), math.radians(gains.ankle_slack_deg)) for side in ("right", "left"))
        names = [f"{side}_{k}" for side in ("right", "left") for k in LEG_KINDS]
        #: obs ``q`` columns / actuator columns of the 12 leg joints in leg-IK order (right leg, then left)
        self.leg_cols = np.array([joints.index(n) for n in names])
        self.leg_act = np.array([balance.act_joints.index(n) for n in names])
        self.kp_leg = balance.kp[self.leg_act]
        self.lag_leg = balance.kv[self.leg_act] / self.kp_leg
        self.weight = balance.mass * balance.g
        foot = feet[0]
        self.sole = (float(foot.length), float(foot.width))
        stance = balance._stance
        mid = stance.mid_feet
        self.nominal_height = float(task.standing_qpos[2] - stance.floor)
        self.nominal_width = float(stance.sole_centres[LEFT, 1] - stance.sole_centres[RIGHT, 1])
        self.nominal_soles = (stance.sole_centres - mid)[:, :2]
        self.heights = np.linspace(self.nominal_height - 0.10, self.nominal_height, 41)
        self.ankle_max = math.radians(gains.ankle_max_deg)
        self._n = 0

    # ------------------------------------------------------------------ per-row state
    def _ensure_state(self, n: int, episode_start: np.ndarray) -> None:
        if n != self._n:
            self._n = n
            self.mode = np.zeros(n, dtype=np.int64)
            self.swing = np.zeros(n, dtype=np.int64)
            self.kind = np.zeros(n, dtype=np.int64)
            self.side = np.zeros(n, dtype=bool)             # the current step is a side step
            self.stay = np.zeros(n, dtype=np.int64)
            self.t = np.zeros(n)
            self.start = np.zeros((n, 2))
            self.target = np.zeros((n, 2))
            self.steps = np.zeros(n, dtype=np.int64)
            self.prev_swing_q = np.zeros((n, 6))
            self.prev_valid = np.zeros(n, dtype=bool)
            self.stance_soles = np.repeat(self.nominal_soles[None], n, axis=0)   # relative to their midpoint
            self.stance_yaw = np.zeros((n, 2))
            self.com_rel = np.zeros((n, 2))
            episode_start = np.ones(n, dtype=bool)
        rows = np.flatnonzero(np.asarray(episode_start, dtype=bool))
        if rows.size:
            self.mode[rows] = STAND
            self.t[rows] = 0.0
            self.steps[rows] = 0
            self.prev_valid[rows] = False
            self.stance_soles[rows] = self.nominal_soles

    def support(self) -> np.ndarray:
        """(N,) the foot whose sole is each row's frame: the stance foot of a swing, the staying foot of a shift,
        else the right foot."""
        return np.where(self.mode == SWING, 1 - self.swing, np.where(self.mode == SHIFT, self.stay, RIGHT))

    def state(self, obs: np.ndarray, rows: np.ndarray | None = None) -> StanceState:
        """The measured :class:`StanceState` of ``rows`` (all if None; ``obs`` holds just those rows) in each row's
        :meth:`support` frame."""
        support = self.support() if rows is None else self.support()[rows]
        return stance_state(self.balance.split(obs), self.legs, self.leg_cols, support, self.weight, self.balance.g)

    # ------------------------------------------------------------------ act
    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        n = obs.shape[0]
        self._ensure_state(n, episode_start)
        g = self.gains
        balance = self.balance
        q_t = balance.targets(obs)
        if self.frontal is not None:            # the frontal plane's balance law (gains.balance_frontal)
            q_t[:, self.roll_cols] = self.frontal.targets(obs)[:, self.roll_cols]
        # recovery steps: xi (relative to the mid-feet point) leaving the stance's safe region
        calm = (self.mode == STAND) | (self.mode == DOUBLE)
        if calm.any():
            xi, _, _ = balance.capture_point(obs)
            half = 0.5 * np.array(self.sole)
            margin = np.array([g.safe_margin, g.lateral_margin])
            lo = self.stance_soles.min(axis=1) - half + margin
            hi = self.stance_soles.max(axis=1) + half - margin
            lo = np.where((self.mode == STAND)[:, None], balance.rect_lo + margin, lo)
            hi = np.where((self.mode == STAND)[:, None], balance.rect_hi - margin, hi)
            leaves = calm & ((xi < lo) | (xi > hi)).any(axis=1) & ((self.mode == STAND) | (self.t >= g.double_min))
            if leaves.any():
                foot = swing_foot(xi, self.stance_soles, 0.5 * self.nominal_width)
                self.side[leaves] = side_step(xi, self.stance_soles, 0.5 * self.nominal_width)[leaves]
                self._begin_swing(obs, leaves, foot, RECOVERY)
            self._settle(obs, xi, calm & ~leaves)
        moving = np.flatnonzero(self.mode != STAND)
        if moving.size:
            q_t[np.ix_(moving, self.leg_act)] = self.leg_targets(obs[moving], moving)
        self.t += self.dt
        return balance._action(obs, q_t), state

    def _begin_swing(self, obs: np.ndarray, rows: np.ndarray, foot: np.ndarray, kind: int) -> None:
        """Start a swing of ``foot`` (N,) on ``rows`` (bool (N,)) from the measured soles."""
        idx = np.flatnonzero(rows)
        est = stance_state(self.balance.split(obs[idx]), self.legs, self.leg_cols, np.full(idx.size, RIGHT),
                           self.weight, self.balance.g)
        r = np.arange(idx.size)
        f = foot[idx]
        rel = est.soles[r, f, :2] - est.soles[r, 1 - f, :2]        # the swing sole in the new support frame
        self.swing[idx] = f
        self.start[idx] = rel
        self.target[idx] = rel
        self.mode[idx] = SWING
        self.kind[idx] = kind
        self.t[idx] = 0.0
        self.prev_valid[idx] = False

    def _settle(self, obs: np.ndarray, xi: np.ndarray, rows: np.ndarray) -> None:
        """``DOUBLE`` rows whose stance is nominal go back to ``STAND``; with ``close_step``, settled ones start the
        weight shift of a closing step (``SHIFT``)."""
        g = self.gains
        dbl = rows & (self.mode == DOUBLE)
        if not dbl.any():
            return
        sep = self.stance_soles[:, LEFT] - self.stance_soles[:, RIGHT]
        nominal = (np.abs(sep[:, 0]) < g.close_tol) & (np.abs(sep[:, 1] - self.nominal_width) < g.close_tol)
        back = np.flatnonzero(dbl & nominal)
        if back.size:
            self.mode[back] = STAND
            self.stance_soles[back] = self.nominal_soles
        if not g.close_step:
            return
        near = np.linalg.norm(xi - self.balance.xi_ref, axis=1) < g.settle_tol
        slow = np.linalg.norm(obs[:, self.task.obs_layout["com_vel"]][:, :2], axis=1) < g.settle_speed
        shift = np.flatnonzero(dbl & ~nominal & near & slow & (self.t >= g.settle_time))
        if shift.size:
            est = stance_state(self.balance.split(obs[shift]), self.legs, self.leg_cols, np.full(shift.size, RIGHT),
                               self.weight, self.balance.g)
            stay = np.argmin(np.linalg.norm(est.soles[..., :2] - est.xi[:, None], axis=2), axis=1)
            r = np.arange(shift.size)
            self.stay[shift] = stay
            self.com_rel[shift] = est.com[:, :2] - est.soles[r, stay, :2]    # CoM reference relative to its goal
            self.mode[shift] = SHIFT
            self.t[shift] = 0.0

    # ------------------------------------------------------------------ SWING / SHIFT
    def leg_targets(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Leg joint targets (n, 12, leg-IK order) of the ``SWING`` / ``SHIFT`` ``rows`` (their observations
        ``obs``), in their support frames (module docstring)."""
        g = self.gains
        mode, swing = self.mode[rows], self.swing[rows]
        est = self.state(obs, rows)
        n = rows.size
        r = np.arange(n)
        soles = est.soles.copy()
        soles[..., 2] = 0.0
        yaws = est.sole_yaw.copy()
        cop = np.zeros((n, 2, 2))          # each foot's desired CoP relative to its sole centre
        load = np.zeros((n, 2))            # each foot's share of the weight
        pelvis_xy = est.pelvis[:, :2].copy()
        sw = mode == SWING
        if sw.any():
            self._swing(est, rows, sw, soles, yaws, cop, load)
        ds = (mode == DOUBLE) | (mode == SHIFT)
        if ds.any():
            sh = mode == SHIFT
            stay = self.stay[rows]
            mid = est.soles[..., :2].mean(axis=1)
            # the CoM reference relative to its goal: balance's reference of the soles' midpoint (DOUBLE), the
            # staying sole's centre (SHIFT); a first-order lag of rest_time / shift_time towards it
            goal = np.where(sh[:, None], est.soles[r, stay, :2], mid + self.balance.xi_ref)
            lag = np.where(sh, g.shift_time, g.rest_time)
            self.com_rel[rows] -= np.minimum(1.0, self.dt / lag)[:, None] * self.com_rel[rows]
            com_ref = goal + self.com_rel[rows]
            p_d = est.xi + g.k_xi * (est.xi - com_ref)
            frac, share = distribute_cop(p_d, est.soles[..., :2], *self.sole, g.cop_margin)
            frac = np.clip(frac, g.min_load, 1.0 - g.min_load)
            cop[ds], load[ds] = share[ds], frac[ds]
            pelvis_xy[ds] = (est.pelvis[:, :2] + com_ref - est.com[:, :2])[ds]
            near = np.maximum(np.linalg.norm(est.xi - goal, axis=1), np.linalg.norm(self.com_rel[rows], axis=1))
            go = np.zeros(self._n, dtype=bool)
            go[rows[sh & (near < g.shift_tol) & (load[r, 1 - stay] < 0.25)]] = True
            if go.any():
                foot = np.zeros(self._n, dtype=np.int64)
                foot[rows] = 1 - stay
                self.side[go] = False
                self._begin_swing_from(est, rows, go, foot, CLOSING)
        height, _ = best_height(self.legs, self.limits, pelvis_xy, soles, self.heights,
                                np.full(n, self.nominal_height - g.pelvis_drop))
        pelvis = np.concatenate([pelvis_xy, height[:, None]], axis=1)
        q = self._ik(pelvis, self.pelvis_rotations(est, sw, swing), soles, yaws)
        #: the last tick's plan of the rows it served (for plots and inspection): their batch indices, measured and
        #: commanded soles and pelvis, and capture point, in each row's support frame
        self.last_plan = {"rows": rows, "soles": est.soles, "soles_cmd": soles, "pelvis": est.pelvis,
                          "pelvis_cmd": pelvis, "xi": est.xi, "support": est.support}
        q = q + self.feedforward(est, self.balance.split(obs)["q"][:, self.leg_cols], cop, load)
        return self._swing_lead(q, rows, sw & (self.mode[rows] == SWING), swing)

    def _swing(self, est: StanceState, rows: np.ndarray, sw: np.ndarray, soles: np.ndarray, yaws: np.ndarray,
               cop: np.ndarray, load: np.ndarray) -> None:
        """The ``SWING`` part of :meth:`leg_targets`: re-plan the step, place the swing sole on its trajectory
        (``soles``, ``yaws`` updated in place), the stance CoP and load (``cop``, ``load``), and end the swing at the
        touch-down."""
        g = self.gains
        n = rows.size
        r = np.arange(n)
        swing = self.swing[rows]
        t = self.t[rows]
        tau = t / g.step_time
        remaining = np.maximum(g.step_time - t, 0.0)
        p = sole_clip(est.xi, *self.sole, g.cop_margin)
        xi_td = touchdown_capture_point(est.xi, p, est.omega, remaining)
        home = np.stack([np.zeros(n), np.where(swing == LEFT, self.nominal_width, -self.nominal_width)], axis=1)
        offset = np.where(self.side[rows], g.side_offset, g.capture_offset)
        target = capture_step_target(xi_td, p, swing, offset, g.min_width)
        pelvis_td = est.pelvis[:, :2] + predicted_com(est.com[:, :2], est.com_vel[:, :2], p, est.omega,
                                                      remaining) - est.com[:, :2]
        target = reachable_target(self.legs, self.limits, swing, pelvis_td, target, home, self.heights)
        # a closing step targets the nominal stance unless xi_td leaves the support sole's safe region
        safe = np.all(np.abs(xi_td) < 0.5 * np.array(self.sole) - g.safe_margin, axis=1)
        kind = self.kind[rows]
        closing = (kind == CLOSING) & safe
        pushed = sw & (kind == CLOSING) & ~safe
        self.kind[rows[pushed]] = RECOVERY
        target = np.where(closing[:, None], home, target)
        update = sw & ((tau < g.freeze_phase) | pushed)
        self.target[rows[update]] = target[update]
        pos, _, _, _, _ = swing_trajectory(self.start[rows], self.target[rows], 0.0, 0.0, tau, g.step_time,
                                           g.step_height)
        pos[:, 2] = np.where(tau >= 1.0, -0.01, pos[:, 2])              # late: press the sole down
        soles[r[sw], swing[sw]] = pos[sw]
        yaws[r[sw], swing[sw]] = 0.0
        # the stance CoP: the sole point nearest xi (recovery), the DCM law on the sole centre (closing)
        p_close = sole_clip(est.xi + g.k_xi * est.xi, *self.sole, g.cop_margin)
        cop[r[sw], 1 - swing[sw]] = np.where(closing[:, None], p_close, p)[sw]
        load[r[sw], 1 - swing[sw]] = 1.0
        force = est.force[r, swing] / self.weight
        down = sw & (((tau >= g.touchdown_phase) & (force >= g.touchdown_force)) |
                     (t >= g.step_time + g.touchdown_timeout))
        if down.any():
            self._touch_down(est, rows[down], down)

    def _touch_down(self, est: StanceState, idx: np.ndarray, sel: np.ndarray) -> None:
        """End the swings of batch rows ``idx`` (``sel`` selects them in ``est``): ``DOUBLE`` with the landed soles
        as the new stance, the posture's pelvis starting where it is."""
        soles = est.soles[sel][..., :2]
        mid = soles.mean(axis=1)
        self.mode[idx] = DOUBLE
        self.t[idx] = 0.0
        self.steps[idx] += 1
        self.stance_soles[idx] = soles - mid[:, None]
        self.stance_yaw[idx] = est.sole_yaw[sel]
        self.com_rel[idx] = est.com[sel][:, :2] - (mid + self.balance.xi_ref)
        self.prev_valid[idx] = False

    def _begin_swing_from(self, est: StanceState, rows: np.ndarray, go: np.ndarray, foot: np.ndarray,
                          kind: int) -> None:
        """:meth:`_begin_swing` from a :class:`StanceState` of ``rows`` (``go``, ``foot``: full-batch arrays)."""
        sel = go[rows]
        idx = rows[sel]
        r = np.arange(rows.size)[sel]
        f = foot[idx]
        self.swing[idx] = f
        self.start[idx] = est.soles[r, f, :2] - est.soles[r, 1 - f, :2]
        self.target[idx] = self.start[idx]
        self.mode[idx] = SWING
        self.kind[idx] = kind
        self.t[idx] = 0.0
        self.prev_valid[idx] = False

    # ------------------------------------------------------------------ actuation
    def pelvis_rotations(self, est: StanceState, swinging: np.ndarray, swing: np.ndarray) -> np.ndarray:
        """(n, 2, 3, 3) the pelvis rotation each leg's IK assumes: the measured one for a swinging leg (its sole
        lands flat where planned however the trunk leans), for a supporting leg the measured tilt scaled by
        ``1 - upright_gain`` (1: hold the pelvis upright; the hips' torque limits cap what that achieves)."""
        r = est.pelvis_rot
        yaw = heading(r)
        tilt = rotation(2, -yaw) @ r
        k = 1.0 - self.gains.upright_gain
        pitch = np.arctan2(-tilt[:, 2, 0], np.hypot(tilt[:, 2, 1], tilt[:, 2, 2]))
        roll = np.arctan2(tilt[:, 2, 1], tilt[:, 2, 2])
        out = np.repeat((rotation(2, yaw) @ rotation(1, k * pitch) @ rotation(0, k * roll))[:, None], 2, axis=1)
        out[np.flatnonzero(swinging), swing[swinging]] = r[swinging]
        return out

    def _ik(self, pelvis: np.ndarray, rots: np.ndarray, soles: np.ndarray, yaws: np.ndarray) -> np.ndarray:
        """Leg angles (n, 12) by the analytic leg IK of each leg ``f`` for the pelvis at ``pelvis`` (n, 3) with
        rotation ``rots[:, f]`` (n, 2, 3, 3) and the flat sole at ``soles[:, f]`` with heading ``yaws[:, f]``; an ankle
        beyond 99 % of its leg's reach is pulled onto that sphere about the hip centre (the stretched leg), as
        ``balance``'s foot placement does."""
        out = []
        for f, geom in enumerate(self.legs):
            rot = rots[:, f]
            hip = pelvis + np.einsum("nij,j->ni", rot, np.asarray(geom.hip_centre))
            sole_rot = rotation(2, yaws[:, f])
            offset = np.einsum("nij,j->ni", sole_rot, np.asarray(geom.ankle_to_sole))
            v = soles[:, f] - offset - hip
            scale = np.minimum(1.0, 0.99 * geom.max_reach / np.maximum(np.linalg.norm(v, axis=1), 1e-12))
            out.append(leg_ik_batch(geom, (pelvis, rot), (hip + v * scale[:, None] + offset, sole_rot)))
        return np.concatenate(out, axis=1)

    def feedforward(self, est: StanceState, q: np.ndarray, cop: np.ndarray, load: np.ndarray) -> np.ndarray:
        """Target offsets tau / kp (n, 12) of the static torques (:func:`~agents.controllers.leg_statics.
        static_leg_torques`) that carry each foot's share ``load`` (n, 2) of the ground reaction at its CoP ``cop``
        (n, 2, 2, relative to its sole centre): vertical ``load m g``, horizontal ``load m omega^2 (c - p)`` with p
        the net CoP (the LIPM's), at the measured leg angles ``q`` (n, 12); scaled by ``feedforward_gain`` and
        clipped to ``ankle_max_deg``."""
        n = q.shape[0]
        net = (load[..., None] * (est.soles[..., :2] + cop)).sum(axis=1)
        horizontal = self.balance.mass * est.omega[:, None] ** 2 * (est.com[:, :2] - net)
        to_pelvis = np.swapaxes(est.pelvis_rot, -1, -2)
        out = np.zeros((n, 12))
        for f, geom in enumerate(self.legs):
            force = np.concatenate([horizontal, np.full((n, 1), self.weight)], axis=1) * load[:, f:f + 1]
            point = np.concatenate([cop[:, f], np.zeros((n, 1))], axis=1)
            tau = static_leg_torques(geom, q[:, 6 * f:6 * f + 6], np.einsum("nij,nj->ni", to_pelvis, force),
                                     np.einsum("nij,nj->ni", to_pelvis, point))
            out[:, 6 * f:6 * f + 6] = tau / self.kp_leg[6 * f:6 * f + 6]
        return np.clip(self.gains.feedforward_gain * out, -self.ankle_max, self.ankle_max)

    def _swing_lead(self, q: np.ndarray, rows: np.ndarray, swinging: np.ndarray, swing: np.ndarray) -> np.ndarray:
        """The swing leg's targets plus the servo-lag lead ``velocity_lead (kv / kp) dq/dt`` (the backward
        difference of its targets over the control step, per row; ``zmp-preview``'s velocity feed-forward)."""
        n = rows.size
        cols = 6 * swing[:, None] + np.arange(6)[None]
        cur = q[np.arange(n)[:, None], cols]
        valid = (swinging & self.prev_valid[rows])[:, None]
        lead = np.where(valid, (cur - self.prev_swing_q[rows]) * self.lag_leg[cols] / self.dt, 0.0)
        out = q.copy()
        out[np.arange(n)[:, None], cols] = cur + self.gains.velocity_lead * lead
        self.prev_swing_q[rows] = cur
        self.prev_valid[rows] = swinging
        return out

