"""Reward terms: bounded kernels and one pure function per term, composed with weights.

Terms are magnitudes (costs positive); the weights, from config only, carry the signs.
:func:`compose` returns the reward and ``{"reward/<term>": weight * term}`` so the reported
contributions add up to the reward exactly (summed in the order given).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np


def row_mean(x: np.ndarray) -> np.ndarray:
    """Mean over the last axis of (N, K), summed column by column in a fixed order: NumPy's
    pairwise/SIMD reductions can differ in the last bit between batch sizes, which would break
    the bit-identical single-env vs vector-env guarantee."""
    total = x[:, 0].copy()
    for j in range(1, x.shape[1]):
        total += x[:, j]
    return total / x.shape[1]


def gaussian_kernel(error: np.ndarray, scale: float) -> np.ndarray:
    """exp(-(e/scale)^2) in (0, 1]; averaged over the last axis when ``error`` is 2-D."""
    k = np.exp(-np.square(error / scale))
    return row_mean(k) if k.ndim > 1 else k


def control_cost(action: np.ndarray) -> np.ndarray:
    """Mean squared normalized action."""
    return row_mean(np.square(action))


def compose(terms: Mapping[str, np.ndarray], weights: Mapping[str, float]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """reward = sum_i w_i term_i; returns (reward (N,), {"reward/<name>": w_i term_i})."""
    parts = {}
    total = None
    for name, value in terms.items():
        contribution = weights[name] * value
        parts[f"reward/{name}"] = contribution
        total = contribution if total is None else total + contribution
    return total, parts
