"""Whole-body inverse kinematics of TEO's knee bend: where the upright pelvis must be for the model's CoM
to sit at a given height over a fixed point of the feet, both soles at their standing poses.

The legs follow from the analytic 6-DOF leg IK (:mod:`biped_envs.robots.leg_ik`) for each pelvis
position; the CoM of that whole-body pose comes from MuJoCo (``subtree_com`` of the compiled model), and
Newton's method on the pelvis position (finite-difference Jacobian) puts it on the target.
"""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np

from ..validation import check_choice
from .leg_ik import leg_ik
from .stance import nominal_stance
from .teo import LEG_JOINT_KINDS as LEG_KINDS
from .teo import SIDES, TEO_SPEC, UPPER_BODY_OPTIONS, build_teo_model, standing_qpos, teo_leg_geometry

COM_OVER_OPTIONS = ("ankles", "sole_centres")


class SquatKinematics:
    """Whole-body IK of the knee bend on TEO's model: the pelvis position (upright) that puts the
    model's CoM at a given height over the target point with both soles at their standing poses.

    Frame ``T``: world-aligned, origin on the floor under the CoM target (the mid-point of the ankle
    axes or of the sole centres of the standing pose). Leg joint order: ``TEO_SPEC.joints`` (right
    hip yaw ... ankle roll, then left).
    """

    def __init__(self, upper_body: str, com_over: str):
        self._leg_ik = leg_ik
        model = build_teo_model(upper_body, "position")
        self.model = model
        self.data = mujoco.MjData(model)
        q0 = standing_qpos(model)
        self.standing_qpos = q0
        stance = nominal_stance(model, q0, TEO_SPEC.feet)
        feet = [(p.copy(), r.copy()) for p, r in zip(stance.sole_centres, stance.sole_rotations)]
        mid = 0.5 * (feet[0][0] + feet[1][0])
        foot = TEO_SPEC.feet[0]
        back = 0.5 * foot.length - foot.ankle_to_heel if com_over == "ankles" else 0.0
        #: the CoM target point relative to the mid-feet point (sole centres), world axes
        self.offset = np.array([-back, 0.0])
        origin = np.array([mid[0] - back, mid[1], mid[2]])
        self.feet = [(p - origin, r) for p, r in feet]
        self.geoms = [teo_leg_geometry(side) for side in SIDES]
        self._adr = [np.array([model.jnt_qposadr[model.joint(f"{side}_{k}").id] for k in LEG_KINDS])
                     for side in SIDES]
        root = model.jnt_qposadr[model.joint("root").id]
        self._root = root
        #: standing pelvis position and CoM in T
        self.pelvis0 = q0[root:root + 3] - origin
        self.com0 = stance.com - origin
        #: CoM height above the mid-feet point in the nominal stance: the reference's start value
        self.h0 = float(self.com0[2])
        names = [f"{side}_{k}" for side in SIDES for k in LEG_KINDS]
        self.joint_names = tuple(names)
        jids = [model.joint(n).id for n in names]
        self.lower = model.jnt_range[jids, 0].copy()
        self.upper = model.jnt_range[jids, 1].copy()

    def legs(self, pelvis: np.ndarray) -> np.ndarray:
        """Leg joint angles (12,) for the pelvis at ``pelvis`` (T frame, upright)."""
        eye = np.eye(3)
        return np.concatenate([self._leg_ik(g, (pelvis, eye), f) for g, f in zip(self.geoms, self.feet)])

    def com(self, pelvis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(CoM in T (3,), leg joint angles (12,)) with the pelvis at ``pelvis``."""
        q = self.legs(pelvis)
        d = self.data
        d.qpos[:] = self.standing_qpos
        d.qpos[self._root:self._root + 3] = pelvis
        d.qpos[self._adr[0]] = q[:6]
        d.qpos[self._adr[1]] = q[6:]
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d.subtree_com[0].copy(), q

    def solve(self, height: float, guess: np.ndarray | None = None, tol: float = 1e-10) -> tuple[
            np.ndarray, np.ndarray]:
        """(pelvis position in T, leg joint angles) with the CoM at (0, 0, height) in T."""
        target = np.array([0.0, 0.0, height])
        p = (self.pelvis0 + np.array([0.0, 0.0, height - self.h0])) if guess is None else np.array(guess, float)
        eps = 1e-6
        for _ in range(30):
            c, q = self.com(p)
            err = c - target
            if np.max(np.abs(err)) < tol:
                return p, q
            jac = np.empty((3, 3))
            for i in range(3):
                dp = p.copy()
                dp[i] += eps
                jac[:, i] = (self.com(dp)[0] - c) / eps
            p = p - np.linalg.solve(jac, err)
        raise RuntimeError(f"squat IK did not converge at CoM height {height:.4f} m (error {err})")

    def violation(self, q: np.ndarray, margin: float) -> tuple[float, int]:
        """Largest excursion (rad) of q beyond [lower + margin, upper - margin] and its joint index."""
        excess = np.maximum(self.lower + margin - q, q - (self.upper - margin))
        i = int(np.argmax(excess))
        return float(excess[i]), i

    def reachable_depth(self, margin: float, upper_bound: float = 0.3) -> tuple[float, str, float]:
        """(largest CoM depth (m) keeping every leg joint within its soft range less ``margin`` rad,
        the limiting joint, its limit (rad))."""
        p, q = self.solve(self.h0)
        bad, i = self.violation(q, margin)
        if bad > 0:
            return 0.0, self.joint_names[i], self._limit(q, i)
        lo, hi = 0.0, upper_bound
        guess = p
        limiting = None
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            try:
                pm, qm = self.solve(self.h0 - mid, guess)
                bad, i = self.violation(qm, margin)
            except (ValueError, RuntimeError):  # beyond the legs' reach
                bad, i, qm = 1.0, None, None
            if bad > 0:
                hi = mid
                if i is not None:
                    limiting = (self.joint_names[i], self._limit(qm, i))
            else:
                lo, guess = mid, pm
            if hi - lo < 1e-7:
                break
        name, limit = limiting if limiting is not None else ("reach", math.nan)
        return lo, name, limit

    def _limit(self, q: np.ndarray, i: int) -> float:
        return float(self.lower[i] if q[i] - self.lower[i] < self.upper[i] - q[i] else self.upper[i])


@functools.lru_cache(maxsize=16)
def squat_kinematics(upper_body: str, com_over: str) -> SquatKinematics:
    """Cached :class:`SquatKinematics` (treat as read-only; not thread-safe)."""
    check_choice("upper_body", upper_body, UPPER_BODY_OPTIONS)
    check_choice("com_over", com_over, COM_OVER_OPTIONS)
    return SquatKinematics(upper_body, com_over)
