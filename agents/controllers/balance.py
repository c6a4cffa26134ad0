"""Standing balance for TEO: posture servos + capture-point (DCM) feedback with the ankle strategy.

Law (per control step, on a batch of observations; docs/sources.md#capture-point):

1. Posture: the position servos hold the nominal pose (``task.nominal_q``; the servo itself is the PD,
   tau = kp (q* - q) - kv qdot), and the balance terms below are offsets on the servo targets q*.
2. Capture point (Pratt et al. 2006, "Capture point: a step toward humanoid push recovery"; the
   divergent component of motion of Englsberger et al. 2011): from the observed CoM c relative to the
   mid-feet point and its velocity cdot, with the measured pendulum height z_c,

       omega = sqrt(g / z_c),   xi = c + cdot / omega.

   The LIPM gives xi_dot = omega (xi - p): the CoP p pushes the capture point away from itself.
3. DCM / ZMP feedback (Englsberger et al. 2011, "Bipedal walking control based on capture point
   dynamics", IROS; Kajita et al. 2014, "Introduction to Humanoid Robotics", §3 and §4 ZMP feedback):

       p_d = xi + k_xi (xi - xi_ref)            =>  (xi - xi_ref)' = -k_xi omega (xi - xi_ref)

   with xi_ref the nominal CoM projection (the static capture point of the nominal stance), and p_d
   clipped to the support rectangle of the nominal stance shrunk by ``support_margin``.
4. Ankle strategy: the CoP moves by ankle torque. Quasi-statically the extra total ankle torque that
   moves the CoP from under the CoM (where it sits in static balance) to p_d is m g (p_d - c); each of
   the n feet's servos gives kp * (target offset), so

       ankle pitch offset = + ankle_gain m g (p_d - c)_x / (n kp_pitch)   (pitch + = toes down, CoP forward)
       ankle roll offset  = - ankle_gain m g (p_d - c)_y / (n kp_roll)    (roll + lifts the foot's +y edge)

   clipped to ``ankle_max_deg``.
5. Optional hip strategy (``hip_gain`` > 0): the part of p_d that the clip cut off (the push the ankles
   cannot absorb) bends the hips towards the fall (hip pitch + leans the trunk forward), a centroidal-
   moment (CMP) contribution beyond the support polygon; optional trunk-upright term
   ``trunk_kp * tilt + trunk_kd * rate`` on the hips from the IMU gravity direction and gyro.

Task-space corrections (:meth:`BalancePolicy.act_corrected`, a residual policy's inputs with ``residual_space:
task``): a shift of p_d (ankle strategy), a trunk lean through the hips (hip strategy) and a placement of each sole
relative to the pelvis by the analytic leg IK (stepping); a zero correction is the law above bit for bit.

With ``actuation="torque"`` the same targets are tracked by a PD computed here with the model's
servo gains (``TEO_SERVO_GAINS``), normalized by the torque limits.

Gains: ``configs/controllers/balance.yaml``; policy kwargs override them (unknown keys are rejected).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from biped_envs.robots import LEG_JOINTS
from biped_envs.robots.stance import gravity, nominal_stance
from biped_envs.robots.teo import TEO_SERVO_GAINS, actuator_force_range, teo_leg_geometry
from biped_envs.validation import check_real

from ..policy import BatchPolicy
from .common import check_correction, policy_settings

_NONNEGATIVE = ("k_xi", "support_margin", "ankle_gain", "ankle_max_deg", "hip_gain", "hip_max_deg")


@dataclass(frozen=True)
class BalanceGains:
    """The balance law's gains (module docstring; ``configs/controllers/balance.yaml`` documents each)."""

    k_xi: float
    support_margin: float
    ankle_gain: float
    ankle_max_deg: float
    hip_gain: float
    hip_max_deg: float
    trunk_kp: float
    trunk_kd: float

    def __post_init__(self) -> None:
        for f in fields(self):
            low = 0.0 if f.name in _NONNEGATIVE else None
            object.__setattr__(self, f.name, check_real(f"balance {f.name}", getattr(self, f.name), low=low))


def _kind(joint: str) -> str:
    for side in ("right_", "left_"):
        if joint.startswith(side):
            return joint[len(side):]
    return joint


class BalancePolicy(BatchPolicy):
    """Capture-point ankle-strategy balance (see the module docstring) on batches (N, obs_dim)."""

    def __init__(self, env: Any, **kwargs: Any):
        task = env.unwrapped.task
        for attr in ("nominal_q", "nominal_action", "njoints", "standing_qpos", "total_mass"):
            if not hasattr(task, attr):
                raise ValueError("policy 'balance' supports the TEO envs (biped_envs/TEOBalance-v0, TEOSquat-v0)")
        self.gains = g = asdict(policy_settings(BalanceGains, "balance.yaml", kwargs, "balance"))
        self.task = task
        model = task.model
        self.nj = int(task.njoints)
        self.actuation = getattr(task, "actuation", "position")
        self.mass = float(task.total_mass)
        jids = model.actuator_trnid[:, 0]
        self.act_joints = [model.joint(int(j)).name for j in jids]
        self.kp = np.array([TEO_SERVO_GAINS[_kind(j)][0] for j in self.act_joints])
        self.kv = np.array([TEO_SERVO_GAINS[_kind(j)][1] for j in self.act_joints])
        self.limit = np.array([actuator_force_range(j) for j in self.act_joints])
        # actuator -> observed joint column (obs q = task.joints order)
        joints = list(task.joints)
        self.obs_col = np.array([joints.index(j) for j in self.act_joints])
        self.nominal_target = np.asarray(task.nominal_q, float)[self.obs_col]

        def idx(names):
            return np.array([self.act_joints.index(n) for n in names if n in self.act_joints], dtype=np.int64)

        self.i_ankle_pitch = idx(("right_ankle_pitch", "left_ankle_pitch"))
        self.i_ankle_roll = idx(("right_ankle_roll", "left_ankle_roll"))
        self.i_hip_pitch = idx(("right_hip_pitch", "left_hip_pitch"))
        self.i_hip_roll = idx(("right_hip_roll", "left_hip_roll"))
        nfeet = max(1, len(self.i_ankle_pitch))
        self.g = gravity(model)
        weight = self.mass * self.g
        self.pitch_per_m = g["ankle_gain"] * weight / (nfeet * self.kp[self.i_ankle_pitch])
        self.roll_per_m = g["ankle_gain"] * weight / (nfeet * self.kp[self.i_ankle_roll])
        self.ankle_max = math.radians(g["ankle_max_deg"])
        self.hip_max = math.radians(g["hip_max_deg"])

        # nominal stance: support rectangle and reference capture point, relative to the mid-feet point
        stance = nominal_stance(model, task.standing_qpos, task.spec.feet)
        mid = stance.mid_feet
        lo, hi = stance.support_rectangle()
        self.rect_lo, self.rect_hi = lo - mid[:2], hi - mid[:2]
        self.xi_ref = (stance.com - mid)[:2].copy()
        self.z_nominal = float(stance.com[2] - mid[2])
        m = g["support_margin"]
        self.clip_lo = np.minimum(self.rect_lo + m, self.xi_ref)
        self.clip_hi = np.maximum(self.rect_hi - m, self.xi_ref)
        self._stance = stance
        self._feet_ik: tuple[Any, ...] | None = None   # built on the first foot-placement correction

    # ------------------------------------------------------------------ readouts
    def split(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """The observation's named blocks (the task's ``obs_layout``), each (N, size)."""
        return {name: obs[:, sl] for name, sl in self.task.obs_layout.items()}

    def capture_point(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(xi (N, 2), c (N, 2), omega (N,)) relative to the mid-feet point."""
        o = self.split(obs)
        z = np.maximum(o["com"][:, 2], 0.1 * self.z_nominal)
        omega = np.sqrt(self.g / z)
        c = o["com"][:, :2]
        return c + o["com_vel"][:, :2] / omega[:, None], c, omega

    def base_targets(self, obs: np.ndarray) -> np.ndarray:
        """Posture servo targets (N, nu) before the balance offsets: the nominal pose (subclasses may move it)."""
        return np.broadcast_to(self.nominal_target, (obs.shape[0], self.nominal_target.size)).copy()

    def targets(self, obs: np.ndarray, correction: np.ndarray | None = None) -> np.ndarray:
        """Servo targets (N, nu) of the law in the module docstring; ``correction`` (N, 10) =
        :data:`CORRECTIONS` (see :meth:`act_corrected`) or None (the law alone)."""
        g = self.gains
        xi, c, _ = self.capture_point(obs)
        p_free = xi + g["k_xi"] * (xi - self.xi_ref)
        p_d = p_law = np.clip(p_free, self.clip_lo, self.clip_hi)
        if correction is not None:
            p_d = np.clip(p_law + correction[:, :2], self.rect_lo, self.rect_hi)
        dp = p_d - c
        q_t = self.base_targets(obs)
        pitch = np.clip(dp[:, :1] * self.pitch_per_m, -self.ankle_max, self.ankle_max)
        roll = np.clip(-dp[:, 1:2] * self.roll_per_m, -self.ankle_max, self.ankle_max)
        q_t[:, self.i_ankle_pitch] += pitch
        q_t[:, self.i_ankle_roll] += roll
        if g["hip_gain"] > 0.0 or g["trunk_kp"] != 0.0 or g["trunk_kd"] != 0.0:
            o = self.split(obs)
            excess = p_free - p_law
            # pelvis tilt from the IMU gravity direction (gravity = -z_world in the IMU frame)
            grav = o["gravity"]
            tilt_pitch = np.arctan2(grav[:, 0], -grav[:, 2])    # pelvis rotation about +y (leaning forward)
            tilt_roll = np.arctan2(-grav[:, 1], -grav[:, 2])    # pelvis rotation about +x (leaning to -y)
            # hip pitch + rotates the pelvis forward over the legs, hip roll + rotates it about -x
            hp = g["hip_gain"] * excess[:, 0] - g["trunk_kp"] * tilt_pitch - g["trunk_kd"] * o["gyro"][:, 1]
            hr = g["hip_gain"] * excess[:, 1] + g["trunk_kp"] * tilt_roll + g["trunk_kd"] * o["gyro"][:, 0]
            q_t[:, self.i_hip_pitch] += np.clip(hp, -self.hip_max, self.hip_max)[:, None]
            q_t[:, self.i_hip_roll] += np.clip(hr, -self.hip_max, self.hip_max)[:, None]
        if correction is not None:
            q_t[:, self.i_hip_pitch] += correction[:, 2:3]
            q_t[:, self.i_hip_roll] += correction[:, 3:4]
            q_t[:, self._feet_columns()[0]] += self.foot_placement(correction[:, 4:10].reshape(-1, 2, 3))
        return q_t

    def _feet_columns(self) -> tuple[np.ndarray, Any, Any]:
        """(actuator columns of the 12 leg joints in leg-IK order, the two TEO leg geometries, the nominal
        (pelvis position, sole centres (2, 3), sole yaws (2,), leg angles (1, 12) by the IK))."""
        if self._feet_ik is None:
            from biped_envs.tasks.walk import legs_ik

            cols = np.array([self.act_joints.index(name) for name in LEG_JOINTS])
            geoms = (teo_leg_geometry("right"), teo_leg_geometry("left"))
            pelvis = np.asarray(self.task.standing_qpos, float)[None, :3].copy()
            feet = self._stance.sole_centres[None].copy()
            yaws = np.asarray(self._stance.sole_yaws, float)[None].copy()
            q0 = legs_ik(geoms, pelvis, np.zeros(1), feet, yaws)
            self._feet_ik = (cols, geoms, (pelvis, feet, yaws, q0))
        return self._feet_ik

    def foot_placement(self, offset: np.ndarray) -> np.ndarray:
        """Leg-joint target changes (N, 12, leg-IK order) that move each sole by ``offset`` (N, 2, 3) (right, left;
        m, world axes of the nominal stance) relative to the pelvis, by the analytic leg IK of the upright pelvis
        (:func:`biped_envs.tasks.walk.legs_ik`): ``q_ik(nominal soles + offset) - q_ik(nominal soles)``. A sole
        is never lowered below its nominal height (``offset_z`` clipped at 0: the floor), and a target beyond
        99 % of the leg's reach is lifted onto that sphere about the hip centre (the stretched leg)."""
        from biped_envs.tasks.walk import legs_ik

        _, geoms, (pelvis, feet0, yaws, q0) = self._feet_columns()
        n = offset.shape[0]
        off = offset.copy()
        off[:, :, 2] = np.maximum(off[:, :, 2], 0.0)
        feet = feet0 + off
        for f, geom in enumerate(geoms):
            hip = pelvis[0] + np.asarray(geom.hip_centre)
            ankle0 = feet0[0, f] - np.asarray(geom.ankle_to_sole)   # flat soles, yaw 0 in the nominal stance
            v = ankle0 + off[:, f] - hip
            r2 = (0.99 * geom.max_reach) ** 2
            h2 = np.minimum(v[:, 0] ** 2 + v[:, 1] ** 2, 0.9 * r2)
            vz = -np.minimum(-v[:, 2], np.sqrt(r2 - h2))
            feet[:, f, 2] += vz - v[:, 2]
        q = legs_ik(geoms, np.repeat(pelvis, n, axis=0), np.zeros(n), feet, np.repeat(yaws, n, axis=0))
        return q - q0

    #: the task-space corrections of :meth:`act_corrected` (a residual policy's inputs, ``residual_space='task'``):
    #: a shift of the desired CoP p_d (m, x / y relative to the mid-feet point; the ankle strategy) and a trunk lean
    #: through both hips (rad, hip pitch + leans the trunk forward, hip roll + rotates the pelvis about -x; the hip
    #: strategy: a fast trunk rotation moves the centroidal moment pivot beyond the sole, Horak & Nashner 1986,
    #: J. Neurophysiol. 55(6); Popovic, Goswami & Herr 2005, IJRR 24(12), CMP; Stephens 2007, Humanoids, "Humanoid
    #: push recovery", ankle / hip / stepping strategies)
    #: and a placement of each sole relative to the pelvis (m; lifting and moving a foot: the stepping strategy)
    CORRECTIONS = ("cop_shift_x", "cop_shift_y", "hip_pitch_lean", "hip_roll_lean",
                   "right_foot_x", "right_foot_y", "right_foot_lift", "left_foot_x", "left_foot_y", "left_foot_lift")
    #: units per unit of each correction for a residual policy (its action in [-1, 1] times this). EST, chosen here:
    #: CoP shifts up to 5 cm (the support rectangle of the nominal stance reaches 16.8 cm forward, 7.7 cm back and
    #: 20 cm sideways of the CoM projection, and ``balance`` keeps p_d 2 cm inside it; the shifted p_d is clipped
    #: to the rectangle itself), trunk leans up to 15 deg pitch / 6 deg roll (roll smaller: both hips rolling by
    #: 6 deg already move the pelvis ~8 cm sideways over TEO's 0.8 m legs and unload one foot). White noise of std
    #: 0.1 / 0.22 on all ten takes ``balance``'s falls under 10-30 N s pushes from 8 to 9 / 10 of 25
    #: (configs/rl/ppo.yaml).
    #: Foot placement up to 10 cm forward/back and 6 cm sideways, lift up to 5 cm (TEO's gait experiments step
    #: 5-15 cm with a 3-5 cm swing height; EST).
    correction_scale = (0.05, 0.05, math.radians(15.0), math.radians(6.0), 0.10, 0.06, 0.05, 0.10, 0.06, 0.05)

    def act_corrected(self, obs: np.ndarray, state: Any, episode_start: np.ndarray,
                      correction: np.ndarray | None) -> tuple[np.ndarray, Any]:
        """:meth:`act` with task-space corrections ``correction`` (N, 10) = :data:`CORRECTIONS` in metres and radians:
        the desired CoP p_d shifted by ``correction[:, :2]`` after the support-margin clip (then clipped to the
        support rectangle) before the ankle conversion of step 4, ``correction[:, 2:4]`` added to both hips'
        pitch / roll targets after step 5, and the leg-joint changes of :meth:`foot_placement` for the sole
        offsets ``correction[:, 4:10]`` (right x, y, lift, left x, y, lift). A zero correction gives exactly
        :meth:`act`'s action."""
        if correction is not None:
            correction = check_correction(correction, obs.shape[0], self.CORRECTIONS)
        return self._action(obs, self.targets(obs, correction)), state

    def act(self, obs: np.ndarray, state: Any, episode_start: np.ndarray) -> tuple[np.ndarray, Any]:
        return self._action(obs, self.targets(obs)), state

    def _action(self, obs: np.ndarray, q_t: np.ndarray) -> np.ndarray:
        """Normalized action for servo targets ``q_t``: the targets themselves (position servos) or the PD torque
        ``kp (q_t - q) - kv qdot`` over the torque limits (``actuation="torque"``)."""
        if self.actuation == "position":
            return self.task.action_for_targets(q_t)
        o = self.split(obs)
        q, qd = o["q"][:, self.obs_col], o["qd"][:, self.obs_col]
        torque = self.kp * (q_t - q) - self.kv * qd
        return torque / self.limit
