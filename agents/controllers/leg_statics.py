"""Joint torques that carry a ground reaction through a leg: the static feed-forward of the stepping controller.

A leg is a serial chain from the pelvis to the sole; the ground pushes on the sole with the wrench ``w`` (force
``f`` through the centre of pressure ``p`` of that foot). In static equilibrium of a massless leg the joints hold it
with (Craig, "Introduction to Robotics", §5.9, the Jacobian transpose)

    tau = J(q)^T w_pelvis,      w_pelvis = (-f, -(p - s) x f)   (the wrench the foot passes on to the pelvis)

with ``J`` the 6 x 6 geometric Jacobian of the sole frame in the pelvis frame (linear rows at the sole centre ``s``,
angular rows; :func:`sole_jacobian`, central differences of :func:`biped_envs.robots.leg_ik.leg_fk_batch`) and all
vectors in pelvis axes: the torque each joint must exert so that the foot presses ``-w`` on the ground. A position
servo ``tau = kp (q_t - q) - kv q_dot`` produces it with the target ``q_t = q + tau / kp`` (``zmp-preview``'s
deflection compensation for TEO, the servo law solved for the target).
"""

from __future__ import annotations

import numpy as np

from biped_envs.robots.leg_ik import LegGeometry, leg_fk_batch


def _vee(m: np.ndarray) -> np.ndarray:
    """The axial vector of the skew part of (..., 3, 3) matrices."""
    return 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]],
                          axis=-1)


def sole_jacobian(geom: LegGeometry, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """(N, 6, 6) Jacobian of the sole frame in the pelvis frame at joint angles ``q`` (N, 6): rows 0-2 the sole
    centre's velocity, rows 3-5 the sole's angular velocity, per unit rate of each joint (columns)."""
    n = q.shape[0]
    steps = np.eye(6) * eps
    qq = np.concatenate([q[:, None] + steps[None], q[:, None] - steps[None]], axis=1).reshape(-1, 6)
    pos, rot = leg_fk_batch(geom, qq)
    pos, rot = pos.reshape(n, 2, 6, 3), rot.reshape(n, 2, 6, 3, 3)
    _, r0 = leg_fk_batch(geom, q)
    lin = (pos[:, 0] - pos[:, 1]) / (2 * eps)                                     # (N, 6 joints, 3)
    ang = _vee((rot[:, 0] - rot[:, 1]) @ np.swapaxes(r0, -1, -2)[:, None]) / (2 * eps)
    return np.concatenate([lin, ang], axis=2).transpose(0, 2, 1)


def static_leg_torques(geom: LegGeometry, q: np.ndarray, force: np.ndarray, cop: np.ndarray) -> np.ndarray:
    """(N, 6) joint torques holding the ground force ``force`` (N, 3) acting at ``cop`` (N, 3) on the sole (both in
    pelvis axes, ``cop`` relative to the sole centre) for joint angles ``q`` (N, 6) (module docstring)."""
    jac = sole_jacobian(geom, q)
    moment = np.cross(cop, force)
    wrench = -np.concatenate([force, moment], axis=1)
    return np.einsum("nij,ni->nj", jac, wrench)


def distribute_cop(cop: np.ndarray, soles: np.ndarray, length: float, width: float,
                   margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Share a desired net CoP ``cop`` (N, 2) between two flat soles centred at ``soles`` (N, 2, 2) (axis-aligned
    ``length x width`` rectangles shrunk by ``margin``): each foot's CoP is its sole point nearest to ``cop`` and the
    normal-force fractions (N, 2) (summing to 1) put the net CoP ``sum_f fraction_f p_f`` at the projection of
    ``cop`` on the segment between the two (the lever rule). Returns (fractions (N, 2), foot CoPs relative to each
    sole centre (N, 2, 2))."""
    hx, hy = 0.5 * length - margin, 0.5 * width - margin
    rel = cop[:, None, :] - soles
    local = np.stack([np.clip(rel[..., 0], -hx, hx), np.clip(rel[..., 1], -hy, hy)], axis=-1)
    p = soles + local
    d = p[:, 1] - p[:, 0]
    lam = np.clip(np.einsum("nk,nk->n", cop - p[:, 0], d) / np.maximum(np.einsum("nk,nk->n", d, d), 1e-12), 0, 1)
    return np.stack([1.0 - lam, lam], axis=1), local
