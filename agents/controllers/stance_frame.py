"""TEO's kinematic state in the frame of a support sole, from the observation alone.

Read through the task's ``obs_layout``: ``q`` (leg joints), ``gravity`` (the IMU's gravity direction), ``com`` (CoM
minus the mid-feet point, world axes), ``com_vel`` and ``foot_force`` (normal force / m g per foot).

Frame of the support sole ``s`` (per row): origin at its sole centre, z up, x along its heading. The pelvis
orientation is ``R = Rz(psi) Ry(pitch) Rx(roll)`` with pitch and roll from the measured gravity direction and the yaw
psi chosen so that the support sole's heading is 0 (the soles never yaw in this frame unless they slip). With the
sole poses ``(p_f, R_f)`` in the pelvis frame from the analytic leg forward kinematics
(:func:`biped_envs.robots.leg_ik.leg_fk_batch`):

    sole f      = R p_f - R p_s                      pelvis = -R p_s
    CoM         = com_obs + (sole o - sole s) / 2    (com_obs is relative to the mid-feet point, o the other foot)
    omega       = sqrt(g / z_c),  z_c the CoM height above the support sole,
    xi          = c + c_dot / omega                  (capture point, Pratt et al. 2006; the DCM of Englsberger
                                                      et al. 2015, IEEE T-RO 31(2), horizontal part)

(world axes and frame axes are taken as equal: the yaw of the support sole in the world is not observed and
stays ~0 on the nominal stance.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from biped_envs.robots.leg_ik import LegGeometry, leg_fk_batch, rotation

#: feet order of every (N, 2, ...) array
RIGHT, LEFT = 0, 1


def heading(rot: np.ndarray) -> np.ndarray:
    """Yaw (rad) of the x axis of rotations ``rot`` (..., 3, 3) projected on the floor."""
    return np.arctan2(rot[..., 1, 0], rot[..., 0, 0])


def tilt_from_gravity(gravity: np.ndarray) -> np.ndarray:
    """(N, 3, 3) pelvis rotation ``Ry(pitch) Rx(roll)`` (no yaw) whose world-down axis, seen in the body frame,
    is the measured unit gravity direction ``gravity`` (N, 3)."""
    up = -gravity
    pitch = np.arctan2(-up[:, 0], np.hypot(up[:, 1], up[:, 2]))
    roll = np.arctan2(up[:, 1], up[:, 2])
    return rotation(1, pitch) @ rotation(0, roll)


@dataclass
class StanceState:
    """Per row, in the support sole's frame (module docstring): soles (N, 2, 3) and headings (N, 2), pelvis position
    (N, 3) and rotation (N, 3, 3), CoM (N, 3) and its velocity (N, 3), omega (N,), capture point xi (N, 2), normal
    forces (N, 2) in N, and ``support`` (N,) the support foot the frame is attached to."""

    soles: np.ndarray
    sole_yaw: np.ndarray
    pelvis: np.ndarray
    pelvis_rot: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    omega: np.ndarray
    xi: np.ndarray
    force: np.ndarray
    support: np.ndarray


def stance_state(blocks: dict[str, np.ndarray], legs: tuple[LegGeometry, LegGeometry], leg_cols: np.ndarray,
                 support: np.ndarray, weight: float, g: float, min_height: float = 0.3) -> StanceState:
    """The :class:`StanceState` of a batch from its observation ``blocks`` (the task's named blocks, (N, size) each).

    ``leg_cols``: the 12 columns of block ``q`` holding the right then the left leg in leg-IK order;
    ``support`` (N,) the foot (0 right, 1 left) whose sole is the frame; ``weight`` m g (N) scales ``foot_force``;
    ``min_height`` floors z_c in omega (a falling robot)."""
    q = blocks["q"][:, leg_cols]
    n = q.shape[0]
    rows = np.arange(n)
    pos, rot = zip(*(leg_fk_batch(geom, q[:, 6 * f:6 * f + 6]) for f, geom in enumerate(legs)))
    pos, rot = np.stack(pos, axis=1), np.stack(rot, axis=1)
    tilt = tilt_from_gravity(blocks["gravity"])
    r = rotation(2, -heading(tilt @ rot[rows, support])) @ tilt
    soles_p = np.einsum("nij,nfj->nfi", r, pos)
    origin = soles_p[rows, support]
    soles = soles_p - origin[:, None]
    com = blocks["com"] + 0.5 * soles[rows, 1 - support]
    omega = np.sqrt(g / np.maximum(com[:, 2], min_height))
    xi = com[:, :2] + blocks["com_vel"][:, :2] / omega[:, None]
    return StanceState(soles=soles, sole_yaw=heading(r[:, None] @ rot), pelvis=-origin, pelvis_rot=r, com=com,
                       com_vel=blocks["com_vel"].copy(), omega=omega, xi=xi, force=blocks["foot_force"] * weight,
                       support=np.asarray(support).copy())
