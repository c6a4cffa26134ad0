"""The emulator's design and the inverse problem: its mass properties (the RPPP's parameters), the paper's RR and RPP
scaled like it, and the RPPP joint trajectories that reproduce a walk's upper body (the paper's section 2 and
4.3).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from .dynamics import fixed_base_wrench


@dataclass(frozen=True)
class EmulatorDesign:
    """The emulator of one robot: ``body`` its mass properties about O at rest (:func:`emulator_inertia`),
    ``lumped`` the rigid upper body's, ``params`` its RPPP parameters (masses and rest CoM scaled, the yaw inertia
    its turning bodies'), ``a`` the height of its CoM above O and ``inertia_diff`` the largest entry difference of
    the two composite inertias over the largest entry."""

    body: Any
    lumped: Any
    params: Any
    a: float
    inertia_diff: float


def emulator_design(env_id: str) -> EmulatorDesign:
    """The :class:`EmulatorDesign` of the walking env ``env_id``'s emulator torso."""
    from biped_envs.torso_wrench import RPPPParams

    body = emulator_inertia(env_id)
    lumped = emulator_inertia(env_id, "rigid")
    inertia_diff = float(np.max(np.abs(body.inertia - lumped.inertia)) / np.max(np.abs(lumped.inertia)))
    a = float(body.com[2])
    # the emulator's own parameters: masses and rest CoM as scaled, I = its turning inertia about the yaw axis
    dx, dy = float(body.com[0]), float(body.com[1])
    params = dataclasses.replace(RPPPParams.scaled(body.mass, a, (dx, dy)), inertia=turning_inertia(env_id))
    return EmulatorDesign(body, lumped, params, a, inertia_diff)


def emulator_inertia(env_id: str, torso: str = "emulator") -> Any:
    """The emulator's mass properties about O at q = 0 (:func:`biped_envs.robots.torso.upper_body_inertia` of its
    waist body's subtree): mass, rest CoM ``(dx, dy, a)`` and inertia, from which its RPPP parameters follow
    (``torso="rigid"``: the lumped upper body's, the same quantities of the upper body at its nominal pose)."""
    import gymnasium as gym
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, upper_body_inertia

    env = gym.make(env_id, torso=torso)
    model = env.unwrapped.task.model
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    waist = model.body(int(model.site(WRENCH_SITE).bodyid[0])).name
    inertia = upper_body_inertia(model, data, waist)
    env.close()
    return inertia


def turning_inertia(env_id: str) -> float:
    """The RPPP's yaw inertia I (the GSE's): the inertia of the turning bodies (platform and sliders, the
    subtree of ``torso_platform``) about the yaw axis at q = 0, from the emulator's model."""
    import gymnasium as gym
    import mujoco

    from biped_envs.robots.torso import upper_body_inertia

    env = gym.make(env_id, torso="emulator")
    model = env.unwrapped.task.model
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    turning = float(upper_body_inertia(model, data, "torso_platform").inertia[2, 2])
    env.close()
    return turning


def released_at_start(task: Any) -> list[float]:
    """Diagonal of the upper body's :func:`biped_envs.robots.torso.released_inertia` at O in ``task``'s start
    stance: released inertia about x, y, z (kg m^2), then released mass along x, y, z (kg)."""
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, released_inertia

    model = task.model
    data = mujoco.MjData(model)
    data.qpos[:] = task.start_qpos
    waist = model.body(int(model.site(WRENCH_SITE).bodyid[0])).name
    return np.diag(released_inertia(model, data, waist)).tolist()


def scaled_mechanisms(mass: float, a: float) -> dict[str, Any]:
    """The paper's RR (Table 1) and RPP (Table 2) scaled like the emulator: masses x ``mass`` / 54 kg, lengths x
    ``a`` / 0.35 m, inertias x both (mass x length^2); the RPPP as the emulator's own parameters."""
    from biped_envs.torso_wrench import RPPParams, RRParams

    mu, lam = mass / 54.0, a / 0.35
    rr, rpp = RRParams(), RPPParams()
    return {
        "RR": RRParams(a=rr.a * lam, b=rr.b * lam, m12=rr.m12 * mu, m3=rr.m3 * mu, i2z=rr.i2z * mu * lam ** 2,
                       i3=tuple(v * mu * lam ** 2 for v in rr.i3)),
        "RPP": RPPParams(a=rpp.a * lam, m12=rpp.m12 * mu, m3=rpp.m3 * mu, m4=rpp.m4 * mu,
                         inertia=rpp.inertia * mu * lam ** 2),
    }


def solve_emulator(full: dict[str, Any], body: Any, params: Any) -> tuple[Any, np.ndarray]:
    """The inverse problem for the walk ``full`` (:func:`walk` with ``torso="full"``): the upper body embedded at O
    on a fixed base and animated with its recorded joints (:func:`fixed_base_wrench`, the paper's section 2), and
    the RPPP joint trajectories (``params``) whose CoM and vertical angular momentum follow the upper body's
    (:func:`biped_envs.torso_wrench.rppp_inverse_momentum`; ``body``: the emulator's mass properties at rest).

    Returns:
        ``(solution, fixed-base target wrench (N, 6))``: an :class:`biped_envs.torso_wrench.InverseSolution` at
        the walk's control steps.
    """
    from biped_envs.torso_wrench import InverseSolution, rppp_inverse_momentum

    task, dt = full["task"], full["dt"]
    model = task.model
    upper = tuple(model.joint(j).name for j in range(model.njnt)
                  if model.joint(j).name != "root" and model.joint(j).name not in task.joints)
    target, com, lz = fixed_base_wrench(model, task.start_qpos, full["qpos"], dt, upper)
    q = rppp_inverse_momentum(com - body.com, lz, dt, params)
    qd = np.gradient(q, dt, axis=0)
    return InverseSolution(q, qd, np.gradient(qd, dt, axis=0), np.zeros(4)), target
