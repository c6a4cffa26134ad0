"""Continuous-time linearization of a MuJoCo model about a state, by central differences.

xdot = f(x, u) with x = [qpos, qvel] (hinge joints only, so qpos and qvel have one size) and
u = joint torques (generalized forces on the actuated dofs, applied through qfrc_applied, so
the result is independent of the actuator model). Returns A = df/dx and B = df/du.
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np


def linearize(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray | None = None,
              dofs: Sequence[int] | None = None, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """(A (2n, 2n), B (2n, m)) about (qpos, qvel) with zero control; ``dofs`` are the torque inputs."""
    if model.nq != model.nv:
        raise ValueError("linearize supports models whose qpos and qvel have the same size (no free/ball joints)")
    n = model.nv
    dofs = list(range(n)) if dofs is None else list(dofs)
    d = mujoco.MjData(model)
    q0 = np.asarray(qpos, float)
    v0 = np.zeros(n) if qvel is None else np.asarray(qvel, float)

    def qacc(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        d.qpos[:], d.qvel[:] = q, v
        d.ctrl[:] = 0.0
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[dofs] = tau
        mujoco.mj_forward(model, d)
        return d.qacc.copy()

    tau0 = np.zeros(len(dofs))
    a = np.zeros((2 * n, 2 * n))
    b = np.zeros((2 * n, len(dofs)))
    a[:n, n:] = np.eye(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = eps
        a[n:, i] = (qacc(q0 + e, v0, tau0) - qacc(q0 - e, v0, tau0)) / (2 * eps)
        a[n:, n + i] = (qacc(q0, v0 + e, tau0) - qacc(q0, v0 - e, tau0)) / (2 * eps)
    for j in range(len(dofs)):
        e = np.zeros(len(dofs))
        e[j] = eps
        b[n:, j] = (qacc(q0, v0, e) - qacc(q0, v0, -e)) / (2 * eps)
    return a, b
