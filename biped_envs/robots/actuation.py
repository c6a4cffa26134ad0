"""Actuators computed inside MuJoCo, driven by normalized controls in [-1, 1].

``"torque"``: a motor with ``gear = torque limit``, so tau = limit * ctrl.
``"position"``: a servo tau = kp (q_target - q) - kv qdot whose target is the joint range
mapped affinely from ctrl in [-1, 1] (q_target = mid + half * ctrl); written as a general
actuator with gain kp*half and bias [kp*mid, -kp, -kv], its torque clipped to the limit.
Either way the environment's action is the MuJoCo ``ctrl`` itself.
"""

from __future__ import annotations

from typing import Sequence

import mujoco

from ..validation import check_choice

ACTUATION_MODES = ("torque", "position")


def configure_actuators(spec: mujoco.MjSpec, joints: Sequence[str], mode: str,
                        torque_limits: Sequence[float], kp: Sequence[float], kv: Sequence[float]) -> None:
    """Set the actuator of each joint (actuators are named like their joints) in ``spec``."""
    check_choice("actuation", mode, ACTUATION_MODES)
    for name, limit, p, d in zip(joints, torque_limits, kp, kv):
        act = spec.actuator(name)
        joint = spec.joint(name)
        act.ctrlrange = [-1.0, 1.0]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        if mode == "torque":
            act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            act.biastype = mujoco.mjtBias.mjBIAS_NONE
            act.gear[0] = limit
            act.gainprm[0] = 1.0
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
        else:
            lo, hi = joint.range
            mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
            act.gear[0] = 1.0
            act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            act.gainprm[0] = p * half
            act.biasprm[0] = p * mid
            act.biasprm[1] = -p
            act.biasprm[2] = -d
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-limit, limit]
