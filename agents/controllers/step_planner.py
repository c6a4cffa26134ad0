"""Where and with which foot to step: capture-point step locations on a batch, in the support sole's frame.

Step location (Pratt et al. 2006; Koolen et al. 2012 §6; :mod:`agents.controllers.capture_region`): with the stance
CoP held at ``p`` for the ``remaining`` swing time the capture point at touch-down is

    xi_td = p + (xi - p) e^{omega remaining}

and the swing sole is placed ``offset`` beyond it along ``u = (xi_td - p) / |xi_td - p|``, so that after the
touch-down xi lies between the feet, inside the double-support polygon, from where the ankle strategy brings the
robot to rest (a 0-step capturable state: the step makes the state 1-step capturable when it is reachable, and a
further step is planned from the new stance otherwise). Two constraints follow: the legs never cross (the swing
sole centre stays at least ``min_width`` to its own side of the support sole) and the target is reachable
(:func:`agents.controllers.step_reach.reachable_target`).

Stepping foot (:func:`swing_foot`): the foot on the side the capture point leaves to (so a lateral push is caught
by the foot on that side, not by crossing over); for a capture point between the feet laterally, the foot that
trails along the capture point's direction (the one farther behind in a split stance; on the symmetric nominal
stance the one away from the capture point's small lateral offset, which keeps the stance foot on its side).
"""

from __future__ import annotations

import numpy as np

from .capture_region import predicted_capture_point
from .stance_frame import LEFT


def sole_clip(point: np.ndarray, length: float, width: float, margin: float) -> np.ndarray:
    """``point`` (..., 2) clipped into the sole rectangle (centred at the origin, axis-aligned) shrunk by
    ``margin``: the CoP closest to it on the support sole."""
    hx, hy = 0.5 * length - margin, 0.5 * width - margin
    return np.stack([np.clip(point[..., 0], -hx, hx), np.clip(point[..., 1], -hy, hy)], axis=-1)


def touchdown_capture_point(xi: np.ndarray, cop: np.ndarray, omega: np.ndarray, remaining: np.ndarray) -> np.ndarray:
    """The predicted capture point (N, 2) at touch-down (module docstring)."""
    return predicted_capture_point(xi, cop, omega, remaining)


def capture_step_target(xi_td: np.ndarray, cop: np.ndarray, swing: np.ndarray, offset: float | np.ndarray,
                        min_width: float) -> np.ndarray:
    """Swing sole target (N, 2) in the support sole's frame: ``xi_td + offset u`` (module docstring; ``offset`` a
    number or per row (N,)) with the no-crossing bound ``y >= min_width`` for a left swing foot,
    ``y <= -min_width`` for a right one."""
    d = xi_td - cop
    u = d / np.maximum(np.linalg.norm(d, axis=1), 1e-9)[:, None]
    target = xi_td + np.broadcast_to(np.asarray(offset, dtype=np.float64), u.shape[:1])[:, None] * u
    left = swing == LEFT
    target[:, 1] = np.where(left, np.maximum(target[:, 1], min_width), np.minimum(target[:, 1], -min_width))
    return target


def side_step(xi: np.ndarray, soles: np.ndarray, lateral_band: float) -> np.ndarray:
    """(N,) bool: xi (N, 2) lies more than ``lateral_band`` to a side of the mid-line between the soles (N, 2, 2):
    a step to the side (:func:`swing_foot` then takes the foot on that side)."""
    return np.abs(xi[:, 1] - soles[:, :, 1].mean(axis=1)) > lateral_band


def swing_foot(xi: np.ndarray, soles: np.ndarray, lateral_band: float) -> np.ndarray:
    """The stepping foot (N,) (0 right, 1 left) for capture point ``xi`` (N, 2) and soles (N, 2, 2) (module
    docstring): the foot on xi's side for a :func:`side_step`; else the foot that trails along xi's direction from
    the soles' midpoint (the smaller projection of its sole on ``xi - mid``): in a split stance the one behind, and
    on the symmetric stance the one on the far side of xi's small lateral offset, so that the stance foot is on
    xi's side and the lateral divergence of single support (xi - p from that foot's inner edge) is the smaller
    one; xi's side where the two project equally."""
    mid = soles.mean(axis=1)
    d = xi - mid
    side = (d[:, 1] > 0.0).astype(np.int64)
    along = np.einsum("nfk,nk->nf", soles - mid[:, None], d)
    lead = along[:, 1] - along[:, 0]
    trailing = np.where(np.abs(lead) > 1e-3 * np.linalg.norm(d, axis=1), (lead < 0.0).astype(np.int64), side)
    return np.where(side_step(xi, soles, lateral_band), side, trailing)
