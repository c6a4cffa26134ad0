"""Inverse dynamics of the waist wrench: a model moved kinematically along recorded joint trajectories (fixed
base, moving base, or the walk's instantaneous states), and the state of one model carried over to another.

The waist wrench is the 6-axis sensor of :data:`biped_envs.robots.torso.WRENCH_SITE` (pelvis frame, package axes,
:func:`biped_envs.robots.torso.waist_wrench`) after ``mj_inverse`` and ``mj_rnePostConstraint``.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def fixed_base_wrench(model: Any, start_qpos: np.ndarray, qpos: np.ndarray, dt: float,
                      joints: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The upper body embedded on a fixed base and animated with the recorded ``joints`` of ``qpos`` (N, nq):
    the paper's section 2 procedure.  The robot hangs 1 m above the floor at ``start_qpos`` (pelvis upright,
    unturned) with the pelvis held still; the joints' velocities and accelerations are central differences of
    the record (one-sided at the ends).

    Returns:
        ``(wrench (N, 6), com (N, 3), ang_mom_z (N,))``: the waist wrench sensor at O after inverse dynamics
        (``mj_inverse``; pelvis frame, package axes), the upper body's CoM relative to O and its angular
        momentum about the vertical through O, ``L_O = L_G + (c - O) x M v_G`` (``mj_subtreeVel``).
    """
    import mujoco

    from biped_envs.robots.torso import WRENCH_SITE, waist_wrench

    data = mujoco.MjData(model)
    adr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
    dof = np.array([model.jnt_dofadr[model.joint(j).id] for j in joints])
    root = int(model.jnt_qposadr[model.joint("root").id])
    q = qpos[:, adr]
    qd = np.gradient(q, dt, axis=0)
    qdd = np.gradient(qd, dt, axis=0)
    out = np.empty((q.shape[0], 6))
    com = np.empty((q.shape[0], 3))
    lz = np.empty(q.shape[0])
    site = model.site(WRENCH_SITE)
    body = int(site.bodyid[0])
    mass = float(model.body_subtreemass[body])
    base = start_qpos.copy()
    base[root + 2] += 1.0
    for k in range(q.shape[0]):
        data.qpos[:] = base
        data.qpos[adr] = q[k]
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        data.qvel[dof] = qd[k]
        data.qacc[dof] = qdd[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        mujoco.mj_subtreeVel(model, data)
        out[k] = waist_wrench(model, data)
        r = data.subtree_com[body] - data.site_xpos[site.id]
        com[k] = r
        lz[k] = data.subtree_angmom[body][2] + mass * (r[0] * data.subtree_linvel[body][1]
                                                      - r[1] * data.subtree_linvel[body][0])
    return out, com, lz


def moving_base_wrench(model: Any, qpos: np.ndarray, dt: float) -> np.ndarray:
    """(N, 6) waist wrench (pelvis frame, package axes) of ``model`` moved kinematically along ``qpos`` (N, nq),
    pelvis included: velocities by ``mj_differentiatePos`` between the neighbouring samples (central, one-sided
    at the ends), accelerations by central differences of those, then inverse dynamics (``mj_inverse``).  The
    waist wrench depends only on the upper body's motion, so two torsos moved on the same pelvis motion compare
    without the walk's own divergence."""
    import mujoco

    from biped_envs.robots.torso import waist_wrench

    n = qpos.shape[0]
    qvel = np.empty((n, model.nv))
    for k in range(n):
        lo, hi = max(k - 1, 0), min(k + 1, n - 1)
        mujoco.mj_differentiatePos(model, qvel[k], (hi - lo) * dt, qpos[lo], qpos[hi])
    qacc = np.gradient(qvel, dt, axis=0)
    data = mujoco.MjData(model)
    out = np.empty((n, 6))
    for k in range(n):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        out[k] = waist_wrench(model, data)
    return out


def instant_base_wrench(model: Any, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> np.ndarray:
    """(N, 6) waist wrench (pelvis frame, package axes) by inverse dynamics (``mj_inverse``) at the given
    states and accelerations, e.g. a walk's instantaneous ones (impacts included, unlike the smoothing
    finite differences of :func:`moving_base_wrench`)."""
    import mujoco

    from biped_envs.robots.torso import waist_wrench

    data = mujoco.MjData(model)
    out = np.empty((qpos.shape[0], 6))
    for k in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
        mujoco.mj_inverse(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        out[k] = waist_wrench(model, data)
    return out


def transfer_state(source: Any, target: Any, state: tuple[np.ndarray, np.ndarray, np.ndarray],
                   extra: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> tuple[np.ndarray, ...]:
    """(qpos, qvel, qacc) of ``target`` from ``state`` of ``source`` as :func:`transfer_qpos`, velocities and
    accelerations too (``extra``: name -> (q, qd, qdd), each (N,))."""
    import mujoco

    qpos, qvel, qacc = state
    n = qpos.shape[0]
    out = (np.tile(target.qpos0, (n, 1)), np.zeros((n, target.nv)), np.zeros((n, target.nv)))
    for j in range(target.njnt):
        name = target.joint(j).name
        width, dofs = {0: (7, 6), 1: (4, 3)}.get(int(target.jnt_type[j]), (1, 1))
        a, d = int(target.jnt_qposadr[j]), int(target.jnt_dofadr[j])
        if name in extra:
            for arr, x, col in zip(out, extra[name], (a, d, d)):
                arr[:, col] = x
        elif mujoco.mj_name2id(source, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0:
            b, e = int(source.jnt_qposadr[source.joint(name).id]), int(source.jnt_dofadr[source.joint(name).id])
            out[0][:, a:a + width] = qpos[:, b:b + width]
            out[1][:, d:d + dofs] = qvel[:, e:e + dofs]
            out[2][:, d:d + dofs] = qacc[:, e:e + dofs]
    return out


def transfer_qpos(source: Any, target: Any, qpos: np.ndarray, extra: dict[str, np.ndarray]) -> np.ndarray:
    """(N, target.nq) qpos of ``target``: the joints both models share from ``qpos`` (of ``source``), the
    joints of ``extra`` (name -> (N,)) from it, the rest at ``target.qpos0``."""
    import mujoco

    out = np.tile(target.qpos0, (qpos.shape[0], 1))
    for j in range(target.njnt):
        name = target.joint(j).name
        width = {0: 7, 1: 4}.get(int(target.jnt_type[j]), 1)
        a = int(target.jnt_qposadr[j])
        if name in extra:
            out[:, a] = extra[name]
        elif mujoco.mj_name2id(source, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0:
            b = int(source.jnt_qposadr[source.joint(name).id])
            out[:, a:a + width] = qpos[:, b:b + width]
    return out
