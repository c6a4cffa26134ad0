"""Capture-point dynamics of the linear inverted pendulum (LIPM) and its N-step capture regions.

LIPM with constant CoM height z_c and CoP p (Kajita et al. 2001; Pratt et al. 2006, "Capture point: a step toward
humanoid push recovery", Humanoids; the DCM of Englsberger et al. 2015, "Three-dimensional bipedal walking control
based on divergent component of motion", IEEE T-RO 31(2)):

    omega = sqrt(g / z_c),   xi = c + c_dot / omega,   xi_dot = omega (xi - p)

so with p held constant for a time t

    xi(t) = p + (xi(0) - p) e^{omega t}                                                    (capture point)
    c(t)  = p + (c(0) - p) cosh(omega t) + (c_dot(0) / omega) sinh(omega t)                (CoM)

N-step capturability (Koolen et al. 2012, "Capturability-based analysis and control of legged locomotion, Part 1:
Theory and application to three simple gait models", Int. J. Robotics Research 31(9), §6, the LIPM with a finite
foot): with the CoP anywhere within ``r_max`` of the ankle (the foot's CoP range along the push), steps of at most
``l_max`` (ankle to ankle) that each take at least ``step_time`` ``dt_s``, the state is N-step capturable iff the
capture point lies within ``d_N`` of the stance ankle, where

    d_0 = r_max,     d_N = (d_{N-1} - r_max + l_max) e^{-omega dt_s} + r_max

(during the swing the CoP sits at the edge r_max, the capture point runs away from it by e^{omega dt_s}, and the
step may land up to l_max further on, where d_{N-1} must remain). d_N grows with N towards
d_inf = (r_max + (l_max - r_max) e^{-omega dt_s}) / (1 - e^{-omega dt_s}). An impulse J at the CoM moves the
capture point by J / (m omega), so the N-step bound of a push is J_N = m omega (d_N - e) with e the capture point's
starting distance from the ankle (the balanced CoM's offset).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def predicted_capture_point(xi: ArrayLike, cop: ArrayLike, omega: ArrayLike, dt: ArrayLike) -> FloatArray:
    """Capture point (..., 2) after ``dt`` s with the CoP held at ``cop``: ``p + (xi - p) e^{omega dt}``."""
    p = np.asarray(cop, dtype=np.float64)
    grow = np.exp(np.asarray(omega, dtype=np.float64) * np.asarray(dt, dtype=np.float64))
    return p + (np.asarray(xi, dtype=np.float64) - p) * np.asarray(grow)[..., None]


def predicted_com(com: ArrayLike, com_vel: ArrayLike, cop: ArrayLike, omega: ArrayLike, dt: ArrayLike) -> FloatArray:
    """Horizontal CoM (..., 2) after ``dt`` s with the CoP held at ``cop``:
    ``p + (c - p) cosh(omega dt) + (c_dot / omega) sinh(omega dt)``."""
    w = np.asarray(omega, dtype=np.float64)
    wt = (w * np.asarray(dt, dtype=np.float64))[..., None]
    p = np.asarray(cop, dtype=np.float64)
    return p + (np.asarray(com, dtype=np.float64) - p) * np.cosh(wt) + \
        np.asarray(com_vel, dtype=np.float64) / w[..., None] * np.sinh(wt)


def n_step_capture_distance(n: int, r_max: float, l_max: float, step_time: float, omega: float) -> float:
    """Koolen et al. 2012's d_N (m; module docstring): the largest capture-point distance from the stance ankle
    from which N steps suffice (``n = 0``: the CoP range alone)."""
    if n < 0:
        raise ValueError(f"n={n!r} must be >= 0")
    shrink = math.exp(-omega * step_time)
    d = r_max
    for _ in range(n):
        d = (d - r_max + l_max) * shrink + r_max
    return d


def infinite_step_capture_distance(r_max: float, l_max: float, step_time: float, omega: float) -> float:
    """The limit d_inf of d_N as N grows (module docstring)."""
    shrink = math.exp(-omega * step_time)
    return (r_max + (l_max - r_max) * shrink) / (1.0 - shrink)


def capture_impulse(distance: float, start: float, mass: float, omega: float) -> float:
    """Impulse (N s) at the CoM that moves the capture point from ``start`` to ``distance`` (both from the
    ankle along the push): ``m omega (distance - start)``."""
    return mass * omega * (distance - start)
