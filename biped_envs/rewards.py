"""Reward terms: bounded kernels and one pure function per term, composed with weights.

Terms are magnitudes (costs positive); the weights, from config only, carry the signs.
:func:`compose` returns the reward and ``{"reward/<term>": weight * term}`` so the reported
contributions add up to the reward exactly (summed in the order given).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from .physics import outside_penalty, zmp_kernel  # noqa: F401  (ZMP-stability kernels live with the read-outs)


def gaussian_kernel(error: np.ndarray, scale: float) -> np.ndarray:
    """exp(-(e/scale)^2) in (0, 1]; averaged over the last axis when ``error`` is 2-D."""
    k = np.exp(-np.square(error / scale))
    return k.mean(axis=-1) if k.ndim > 1 else k


def control_cost(action: np.ndarray) -> np.ndarray:
    """Mean squared normalized action."""
    return np.mean(np.square(action), axis=-1)


def compose(terms: Mapping[str, np.ndarray], weights: Mapping[str, float]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """reward = sum_i w_i term_i; returns (reward (N,), {"reward/<name>": w_i term_i})."""
    parts = {}
    total = None
    for name, value in terms.items():
        contribution = weights[name] * value
        parts[f"reward/{name}"] = contribution
        total = contribution if total is None else total + contribution
    return total, parts
