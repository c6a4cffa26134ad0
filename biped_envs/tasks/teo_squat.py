"""TEO knee bends (``biped_envs/TEOSquat-v0``): the thesis's TEO test (§6.4.1, Fig. 6.6).

"In the motion pattern simulated for the robot TEO, the robot bends its knees twice. The simulation
time, in this case, is 8 seconds." The thesis publishes the joint curves only as a figure, so the
motion here is defined by its centre of mass: the CoM height goes down by ``depth`` and back up,
twice, in minimum-jerk transitions (Flash & Hogan 1985), while its horizontal position is held over a
fixed point of the feet (``squat.com_over`` in the config: the mid-point of the two ankle axes by
default, or the mid-point of the sole centres). Everything else is :class:`TEOBalanceTask` (model,
sensors, ZMP, support polygon, capture point, fall detection, optional pushes — off by default).

Reference (config section ``squat``): h(t) = h0 - depth * sum_k sign_k s((t - t_k) / T), s the
minimum-jerk step 10 tau^3 - 15 tau^4 + 6 tau^5, transitions at t_k = start, start + T + hold, ...
(``2 * squats`` of them, alternately down and up), h0 = the CoM height above the mid-feet point in
the nominal standing pose. Default: 0.2 s still, four 1.6 s transitions with 0.3 s holds, done at
7.5 s of the 8 s episode.

Depth limit: the IK pose of the legs (both soles fixed at their standing poses, pelvis upright, the
CoM exactly at the reference) is solved by :class:`biped_envs.robots.squat_ik.SquatKinematics` (the
analytic leg IK of :mod:`biped_envs.robots.leg_ik` and the model's CoM); ``depth`` must keep every leg joint inside its soft range less
``squat.joint_limit_margin_deg``. On the default model the limiting joint is the ankle pitch (soft
limit -23.1 deg: the shank cannot lean further forward); with the default 1 deg margin that allows
31.0 mm of CoM travel with the CoM over the ankles and 14.4 mm with it over the sole centres (the
nominal stance's CoM is 45 mm behind the sole centres, so holding it there leans the shanks forward
from the start). Deeper values of ``depth`` are rejected at construction, naming the limit.

Observation: TEOBalance's (see :mod:`biped_envs.tasks.teo_balance`) followed by the reference
``[h_ref, dh_ref/dt, d2h_ref/dt2]`` (m, m/s, m/s^2; CoM height above the mid-feet point; block
``reference`` of :attr:`TEOSquatTask.obs_layout`), so a
controller and an RL agent see the same input. The horizontal target is a constant offset from the
mid-feet point (:attr:`TEOSquatTask.com_target_offset`), so the CoM error is
``obs[..., obs_layout["com"]] - (offset_x, offset_y, h_ref)``.

Reward terms: ``com_tracking`` (Gaussian kernel of the CoM height error, scale
``reward_scales.com_tracking`` m) after TEOBalance's ``zmp_margin``, ``zmp_outside``,
``capture_margin``, ``posture`` (weight 0 by default: the bend departs from the nominal pose on
purpose), ``upright``, ``control``, ``alive``; weights in ``configs/envs/teo_squat.yaml``.
``info`` adds ``com_reference`` (world, m) and ``com_error`` (CoM minus reference, world, m).
"""  # noqa: E501 - the env card docs/envs/teo-squat-v0.md copies these lines verbatim: rewrap both together

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from gymnasium import spaces

from .. import rewards
from ..kernels import jit, maximum, minimum
from ..config import number_table_field, section_field
from ..robots.squat_ik import COM_OVER_OPTIONS, LEG_KINDS, SIDES, SquatKinematics, squat_kinematics  # noqa: F401
from ..validation import check_choice, check_int, check_kwargs, check_positive, check_real
from .state import EpisodeState
from .teo_balance import REWARD_SCALES, REWARD_TERMS, TEOBalanceSettings, TEOBalanceTask

DEFAULT_CONFIG = "envs/teo_squat.yaml"
SQUAT_TERMS = ("com_tracking",)
OWN_KWARGS = frozenset({"depth"})
#: TEOBalanceTask's keyword arguments, passed through (keep in step with teo_balance.py)


class DepthError(ValueError):
    """A ``depth`` value outside (0, reachable depth]; a ``depth`` that is not a real number raises
    ``TypeError`` (the package's convention for wrong types)."""


@dataclass(frozen=True)
class SquatSettings:
    depth: float = 0.025
    com_over: str = "ankles"
    start: float = 0.2
    transition: float = 1.6
    hold: float = 0.3
    squats: int = 2
    joint_limit_margin_deg: float = 1.0

    def __post_init__(self) -> None:
        check_positive("squat.depth", self.depth)
        check_choice("squat.com_over", self.com_over, COM_OVER_OPTIONS)
        check_real("squat.start", self.start, low=0.0)
        check_positive("squat.transition", self.transition)
        check_real("squat.hold", self.hold, low=0.0)
        check_int("squat.squats", self.squats, low=1)
        check_real("squat.joint_limit_margin_deg", self.joint_limit_margin_deg, low=0.0)

    @property
    def times(self) -> np.ndarray:
        """Start times of the 2 * squats transitions (down, up, down, up, ...)."""
        return self.start + (self.transition + self.hold) * np.arange(2 * self.squats, dtype=float)

    @property
    def end(self) -> float:
        return float(self.times[-1] + self.transition)


@dataclass(frozen=True)
class TEOSquatSettings(TEOBalanceSettings):
    """TEOBalance's settings plus the ``squat`` section and the ``com_tracking`` reward entries."""

    episode_seconds: float = 8.0
    reward_weights: Mapping[str, float] = number_table_field(REWARD_TERMS + SQUAT_TERMS)
    reward_scales: Mapping[str, float] = number_table_field(REWARD_SCALES + SQUAT_TERMS)
    squat: SquatSettings = section_field(SquatSettings, required=True)


def knee_bend_reference(t: np.ndarray, h0: float, depth: float, times: np.ndarray, transition: float) -> tuple[
        np.ndarray, np.ndarray, np.ndarray]:
    """CoM height reference, rate and acceleration at times t (n,): down by ``depth`` at times[0],
    up at times[1], ...; minimum-jerk transitions of ``transition`` s. Summed transition by transition
    (elementwise, so every batch size gives the same bits)."""
    t = np.asarray(t, dtype=np.float64)
    inv = 1.0 / transition
    h = np.full(t.shape, h0)
    hd = np.zeros(t.shape)
    hdd = np.zeros(t.shape)
    for k, tk in enumerate(times):
        delta = -depth if k % 2 == 0 else depth
        tau = np.clip((t - tk) * inv, 0.0, 1.0)
        tau2 = tau * tau
        inside = (tau > 0.0) & (tau < 1.0)
        h = h + delta * (tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2))
        hd = hd + np.where(inside, delta * 30.0 * tau2 * (1.0 - tau) ** 2 * inv, 0.0)
        hdd = hdd + np.where(inside, delta * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) * inv * inv, 0.0)
    return h, hd, hdd


@jit
def knee_bend_reference_compiled(t: np.ndarray, h0: float, depth: float, times: np.ndarray,
                                 transition: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`knee_bend_reference` row by row, compiled: the minimum-jerk transitions (Flash & Hogan 1985)
    summed transition by transition in the same order (the same bits)."""
    n = t.shape[0]
    inv = 1.0 / transition
    h = np.empty(n)
    hd = np.empty(n)
    hdd = np.empty(n)
    for i in range(n):
        a, b, c = h0, 0.0, 0.0
        for k in range(times.shape[0]):
            delta = -depth if k % 2 == 0 else depth
            tau = minimum(maximum((t[i] - times[k]) * inv, 0.0), 1.0)
            tau2 = tau * tau
            inside = tau > 0.0 and tau < 1.0
            om = 1.0 - tau
            a = a + delta * (tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2))
            b = b + (delta * 30.0 * tau2 * (om * om) * inv if inside else 0.0)
            c = c + (delta * 60.0 * tau * om * (1.0 - 2.0 * tau) * inv * inv if inside else 0.0)
        h[i], hd[i], hdd[i] = a, b, c
    return h, hd, hdd


@functools.lru_cache(maxsize=32)
def reachable_depth(upper_body: str, com_over: str, margin_deg: float) -> tuple[float, str, float]:
    """Cached :meth:`SquatKinematics.reachable_depth` (m, limiting joint, its soft limit in rad)."""
    return squat_kinematics(upper_body, com_over).reachable_depth(math.radians(margin_deg))


def check_depth(value: Any, upper_body: str, com_over: str, margin_deg: float) -> float:
    """``depth`` as a float in (0, reachable]; TypeError for a non-number, DepthError (a ValueError)
    for a value out of range, both naming the limit."""
    limit, joint, soft = reachable_depth(upper_body, com_over, float(margin_deg))
    allowed = (f"allowed: 0 < depth <= {limit:.4f} m, where {joint} reaches its soft limit "
               f"{math.degrees(soft):.1f} deg less the {margin_deg:g} deg margin "
               f"(CoM held over the {com_over.replace('_', ' ')}, upper_body={upper_body!r})")
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"depth={value!r} must be a real number (m); {allowed}")
    depth = float(value)
    if not math.isfinite(depth) or depth <= 0.0:
        raise DepthError(f"depth={value!r} must be finite and > 0 (m); {allowed}")
    if depth > limit:
        raise DepthError(f"depth={depth!r} m is deeper than the joint limits allow; {allowed}")
    return depth


# ------------------------------------------------------------------------------------------------ task
class TEOSquatTask(TEOBalanceTask):
    """TEO bending its knees twice in 8 s along a CoM-height reference (see the module docstring)."""

    SETTINGS = TEOSquatSettings
    DEFAULT_CONFIG = DEFAULT_CONFIG

    def __init__(self, **kwargs: Any):
        check_kwargs("biped_envs/TEOSquat-v0", kwargs, OWN_KWARGS | TEOBalanceTask.KWARGS)
        depth = kwargs.pop("depth", None)
        super().__init__(**kwargs)
        squat = self.settings.squat
        self.squat = squat
        self.squat_weights = {t: self.settings.reward_weights[t] for t in SQUAT_TERMS}
        self.squat_scales = {t: self.settings.reward_scales[t] for t in SQUAT_TERMS}
        kin = squat_kinematics(self.upper_body, squat.com_over)
        margin = squat.joint_limit_margin_deg
        self.depth = check_depth(squat.depth if depth is None else depth, self.upper_body, squat.com_over, margin)
        self.max_depth = reachable_depth(self.upper_body, squat.com_over, margin)[0]
        self.com_height0 = kin.h0
        #: CoM target relative to the mid-feet point (world axes; the standing feet face +x), m
        self.com_target_offset = kin.offset.copy()
        self._times = squat.times
        base_shape = self.observation_space.shape[0]
        self.obs_layout = {**self.obs_layout, "reference": slice(base_shape, base_shape + 3)}
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(base_shape + 3,), dtype=np.float64)

    # ------------------------------------------------------------------------------ reference
    def reference(self, state: EpisodeState | None, t: np.ndarray, rows: np.ndarray | slice = slice(None)) -> tuple[
            np.ndarray, np.ndarray, np.ndarray]:
        """CoM height reference above the mid-feet point, its rate and acceleration at times t (n,)
        (the same for every row: ``state`` is not read); with ``use_kernel`` through
        :func:`knee_bend_reference_compiled` (the same bits)."""
        if self.use_kernel:
            return knee_bend_reference_compiled(np.asarray(t, dtype=np.float64), self.com_height0, self.depth,
                                                self._times, self.squat.transition)
        return knee_bend_reference(t, self.com_height0, self.depth, self._times, self.squat.transition)

    def com_reference(self, sensordata: np.ndarray, height: np.ndarray,
                      frames: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """World CoM reference (n, 3): the mid-feet point of the current soles plus the target offset
        (world-aligned, as the observation's CoM block; the feet stay at their standing headings) and
        the reference ``height`` (n,) above it (``frames``: the rows' :meth:`sole_frames`, if computed)."""
        centres = (self.sole_frames(sensordata) if frames is None else frames)[0]
        mid = 0.5 * (centres[:, 0] + centres[:, 1])
        ox, oy = self.com_target_offset
        return np.stack([mid[:, 0] + ox, mid[:, 1] + oy, mid[:, 2] + height], axis=1)

    # ------------------------------------------------------------------------------ task hooks
    def observe(self, sensordata: np.ndarray, ref: tuple[np.ndarray, np.ndarray, np.ndarray],
                frames: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        obs = super().observe(sensordata, ref, frames)
        h, hd, hdd = ref
        return np.concatenate([obs, h[:, None], hd[:, None], hdd[:, None]], axis=1)

    def evaluate(self, sensordata: np.ndarray, action: np.ndarray, ref: tuple[np.ndarray, ...],
                 state: EpisodeState, frames: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[
            np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        if frames is None:
            frames = self.sole_frames(sensordata)
        reward, terminated, info = super().evaluate(sensordata, action, ref, state, frames)
        return self._add_tracking(sensordata, ref, frames, reward, info), terminated, info

    def _add_tracking(self, sensordata: np.ndarray, ref: tuple[np.ndarray, ...], frames: tuple[np.ndarray, ...],
                      reward: np.ndarray, info: dict[str, np.ndarray]) -> np.ndarray:
        """TEOBalance's ``reward`` plus the CoM-tracking term; adds ``com_reference``, ``com_error`` and
        ``reward/com_tracking`` to ``info``."""
        ref = self.com_reference(sensordata, ref[0], frames)
        error = info["com"] - ref
        terms = {"com_tracking": rewards.gaussian_kernel(error[:, 2], self.squat_scales["com_tracking"])}
        extra, parts = rewards.compose(terms, self.squat_weights)
        info["com_reference"] = ref
        info["com_error"] = error
        info.update(parts)  # after TEOBalance's reward/<term>: the info order is the summation order
        return reward + extra

    def outputs(self, sensordata: np.ndarray, action: np.ndarray, state: EpisodeState, t: np.ndarray) -> tuple[
            np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """TEOBalance's outputs (its compiled kernel with ``use_kernel``) plus the reference block and the
        CoM-tracking term."""
        if not self.use_kernel:
            return super().outputs(sensordata, action, state, t)
        ref = self.reference(state, t)
        obs, reward, terminated, info = self._kernel_outputs(sensordata, action, state)
        h, hd, hdd = ref
        obs = np.concatenate([obs, h[:, None], hd[:, None], hdd[:, None]], axis=1)
        frames = (sensordata[:, self._sole_pos_idx], None)  # com_reference reads the sole centres only
        reward = self._add_tracking(sensordata, ref, frames, reward, info)
        self.count_steps(obs, state, info)
        return obs, reward, terminated, info
