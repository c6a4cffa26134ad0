"""Smooth unit transitions shared by the ZMP reference and the swing feet."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["min_jerk"]


def min_jerk(tau: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Minimum-jerk unit transition (Flash & Hogan 1985) and its derivatives in ``tau``.

    ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``s' = 30 tau^2 (1 - tau)^2``,
    ``s'' = 60 tau (1 - tau)(1 - 2 tau)``, with ``tau`` clipped to ``[0, 1]``: ``s`` goes from 0 to 1
    with zero first and second derivatives at both ends.
    """
    t = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    u = 1.0 - t
    t2 = t * t
    return t2 * t * (10.0 - 15.0 * t + 6.0 * t2), 30.0 * t2 * u * u, 60.0 * t * u * (1.0 - 2.0 * t)
