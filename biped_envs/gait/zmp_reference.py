"""ZMP reference of a footstep plan (Kajita et al. 2003, §4 and Fig. 6).

The reference rests at the centre of the stance sole during single support and moves to the next
stance sole during each double support along a minimum-jerk transition (so it has no jumps: a
jumping reference costs tracking error that no preview length removes). It starts at the midpoint
of the initial stance pair, held for ``initial_hold`` (at least one preview time, so the preview
controller starts from rest), and ends at the midpoint of the final pair, held for ``final_hold``.

Anchor sequence for ``K`` footsteps ``f_0 .. f_{K-1}``:
``Z = [mid(f_0, f_1), f_1, f_2, ..., f_{K-2}, mid(f_{K-2}, f_{K-1})]``; the move ``Z_m -> Z_{m+1}``
fills the double support before swing step ``m + 2`` (``[lift_off - double_support, lift_off]``),
the last one the double support after the last touch-down.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from biped_envs.gait.footsteps import FootstepPlan
from biped_envs.gait.profiles import min_jerk
from biped_envs.validation import check_int, check_positive

__all__ = ["zmp_anchors", "zmp_reference", "sample_zmp_reference"]

FloatArray = NDArray[np.float64]


def zmp_anchors(plan: FootstepPlan, start: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """``(points (M, 2), blend_start (M - 1,))``: the rest points of the ZMP and the start times
    of the transitions between consecutive points (each lasts ``plan.double_support``).

    ``start`` replaces the first rest point (the midpoint of the stance pair): a plan that continues a walk
    starts where the ZMP already is (:mod:`biped_envs.gait.online`)."""
    f = plan.positions
    first = 0.5 * (f[0] + f[1]) if start is None else np.asarray(start, dtype=np.float64)
    if plan.n_steps == 0:
        return first[None, :], np.zeros(0)
    pts = np.vstack([first, f[1:-1], 0.5 * (f[-2] + f[-1])])
    starts = np.concatenate([plan.lift_off[2:] - plan.double_support, [plan.walk_end]])
    return pts, starts


def zmp_reference(plan: FootstepPlan, t: ArrayLike, start: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """ZMP reference and its rate at times ``t`` (any shape): ``(p (..., 2), p_dot (..., 2))``; ``start`` as
    :func:`zmp_anchors`."""
    tt = np.asarray(t, dtype=np.float64)
    pts, starts = zmp_anchors(plan, start)
    if starts.size == 0:
        return np.broadcast_to(pts[0], tt.shape + (2,)).copy(), np.zeros(tt.shape + (2,))
    m = np.searchsorted(starts, tt, side="right") - 1          # last transition begun
    mi = np.maximum(m, 0)
    s, ds, _ = min_jerk((tt - starts[mi]) / plan.double_support)
    s = np.where(m >= 0, s, 0.0)
    ds = np.where(m >= 0, ds, 0.0)
    a, b = pts[mi], pts[mi + 1]
    d = b - a
    return a + s[..., None] * d, (ds / plan.double_support)[..., None] * d


def sample_zmp_reference(plan: FootstepPlan, T: float, pad: int = 0) -> tuple[FloatArray, FloatArray]:
    """The reference sampled at ``t_k = k T`` for ``k = 0 .. round(duration / T) + pad``.

    ``pad`` extra samples past the end of the plan (the final hold continued) give the preview
    controller its window at the last samples. Returns ``(t (n,), p (n, 2))``.
    """
    T = check_positive("T", T)
    pad = check_int("pad", pad, low=0)
    n = int(round(plan.duration / T)) + 1 + pad
    t = np.arange(n) * T
    p, _ = zmp_reference(plan, t)
    return t, p
