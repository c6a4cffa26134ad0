"""Actuators computed inside MuJoCo, driven by normalized controls in [-1, 1].

``"torque"``: a motor with ``gear = torque limit``, so tau = limit * ctrl.
``"position"``: a servo tau = kp (q_target - q) - kv qdot whose target is the joint range
mapped affinely from ctrl in [-1, 1] (q_target = mid + half * ctrl); written as a general
actuator with gain kp*half and bias [kp*mid, -kp, -kv], its torque clipped to the limit.
Either way the environment's action is the MuJoCo ``ctrl`` itself.
"""

from __future__ import annotations

from typing import Callable, Sequence

import mujoco
import numpy as np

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


def spec_to_radians(spec: mujoco.MjSpec) -> None:
    """Convert the asset's joint ranges (degrees, as published) to radians and switch the compiler to radians.

    The asset's only angular quantities are hinge ranges (no euler/axisangle/ref), so this is exact; afterwards
    every angle read from or written to the spec (e.g. by :func:`configure_actuators`) is in radians.
    """
    if not spec.compiler.degree:
        return
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            joint.range = np.radians(joint.range)
    spec.compiler.degree = False


def compile_with_home(spec: mujoco.MjSpec, joints: Sequence[str], mode: str, torque_limits: Sequence[float],
                      kp: Sequence[float], kv: Sequence[float],
                      standing_qpos: "Callable[[mujoco.MjModel], np.ndarray]") -> mujoco.MjModel:
    """Configure the actuators of ``joints`` (:func:`configure_actuators`), then compile the model with a keyframe
    ``home``: ``standing_qpos(model)`` and, for servos, the ctrl that holds it."""
    from .servo import holding_ctrl

    configure_actuators(spec, joints, mode, torque_limits, kp, kv)
    model = spec.compile()
    qpos = standing_qpos(model)
    spec.add_key(name="home", qpos=qpos, ctrl=holding_ctrl(model, qpos, mode))
    return spec.compile()
