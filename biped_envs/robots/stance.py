"""Quantities of a robot's model in its nominal stance: gravity, sole frames, support polygon, CoM.

Computed once from the compiled model (forward kinematics of a standing ``qpos``), so a controller,
a task and an analysis read the same numbers instead of recomputing them. The support polygon is the
convex hull of the sole rectangles (:func:`biped_envs.physics.support_polygon`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import mujoco
import numpy as np

from .. import physics
from .spec import FootSpec


def gravity(model: mujoco.MjModel) -> float:
    """Magnitude g (m/s^2) of the model's gravity, ``|model.opt.gravity|``."""
    return float(np.linalg.norm(model.opt.gravity))


@dataclass(frozen=True)
class NominalStance:
    """The stance of one ``qpos`` (world frame): per foot the sole centre (F, 3), heading (F,) and
    rotation (F, 3, 3); the support polygon (K, 2) of all feet; the whole-body CoM (3,); the floor
    height (mean sole height) and the mass."""

    sole_centres: np.ndarray
    sole_yaws: np.ndarray
    sole_rotations: np.ndarray
    support_polygon: np.ndarray
    com: np.ndarray
    floor: float
    mass: float
    feet: tuple[FootSpec, ...]

    @property
    def mid_feet(self) -> np.ndarray:
        """Mid-point of the sole centres (3,)."""
        return self.sole_centres.mean(axis=0)

    @property
    def com_height(self) -> float:
        """CoM height above the floor (m): the LIPM pendulum height z_c."""
        return float(self.com[2] - self.floor)

    def support_rectangle(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) corners (2,) of the world-aligned box around the sole rectangles, for soles that
        face +x (the nominal stance)."""
        half = np.array([[0.5 * f.length, 0.5 * f.width] for f in self.feet])
        c = self.sole_centres[:, :2]
        return (c - half).min(axis=0), (c + half).max(axis=0)


def nominal_stance(model: mujoco.MjModel, qpos: np.ndarray, feet: Sequence[FootSpec]) -> NominalStance:
    """The :class:`NominalStance` of ``model`` at ``qpos`` (forward kinematics and ``subtree_com``)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    feet = tuple(feet)
    centres = np.array([data.site(f.sole_site).xpos for f in feet])
    rots = np.array([data.site(f.sole_site).xmat.reshape(3, 3) for f in feet])
    yaws = np.array([math.atan2(r[1, 0], r[0, 0]) for r in rots])
    corners = physics.sole_corners(centres[None, :, :2], yaws[None], feet[0].length, feet[0].width)
    verts, count = physics.support_polygon(corners, np.ones((1, len(feet)), dtype=bool))
    return NominalStance(sole_centres=centres, sole_yaws=yaws, sole_rotations=rots,
                         support_polygon=verts[0, :int(count[0])].copy(), com=data.subtree_com[0].copy(),
                         floor=float(centres[:, 2].mean()), mass=float(model.body_subtreemass[0]), feet=feet)


def floor_standing_qpos(model: mujoco.MjModel, pose: dict[str, float], feet: Sequence[FootSpec],
                        root: str = "root") -> np.ndarray:
    """qpos with the free joint ``root`` at x = y = 0, identity orientation, the joints of ``pose`` (name -> rad)
    set, the others at ``model.qpos0``, and the height chosen so that the lowest corner of the sole rectangles of
    ``feet`` touches z = 0 (for a flat-footed pose every sole lies on the floor).

    Raises:
        ValueError: if ``pose`` names a joint the model does not have.
    """
    qpos = model.qpos0.copy()
    adr = model.jnt_qposadr[model.joint(root).id]
    qpos[adr : adr + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    for name, angle in pose.items():
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ValueError(f"pose names joint {name!r}, which this model does not have")
        qpos[model.jnt_qposadr[jid]] = angle
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    lowest = math.inf
    for foot in feet:
        site = data.site(foot.sole_site)
        rot = site.xmat.reshape(3, 3)
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                corner = site.xpos + rot @ np.array([sx * foot.length, sy * foot.width, 0.0])
                lowest = min(lowest, float(corner[2]))
    qpos[adr + 2] = -lowest
    return qpos
