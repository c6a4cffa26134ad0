"""The numba switch and the compiled primitives the per-step kernels share.

Each compiled per-step kernel lives beside the NumPy code it twins: the pendulum tasks' step in
:mod:`biped_envs.tasks.pendulum_kernel`, TEO's in :mod:`biped_envs.tasks.teo_balance_kernel`, the knee-bend
reference in :mod:`biped_envs.tasks.teo_squat`, the core's per-step guards (action clip, divergence test) in
:mod:`biped_envs.core`. This module holds what they share: :data:`AVAILABLE`, the :func:`jit` decorator,
NumPy's scalar ``maximum`` / ``minimum``, and the leg IK's twin (:func:`leg_ik`, used by
:func:`biped_envs.robots.leg_ik.leg_ik_batch`).

A kernel computes exactly what its NumPy twin computes (which stays as the reference and the fallback),
with the same operations in the same order on IEEE doubles, so every result matches bit for bit except
where a transcendental function is involved: LLVM's ``exp``, ``expm1``, ``atan2`` and ``acos`` (numba) and
NumPy's SIMD versions differ by at most one unit in the last place on a few percent of arguments (measured,
x86-64 AVX-512, numba 0.68 / NumPy 2.4); in the leg IK such a difference passes through a few more
operations (up to 4 ulp on walking poses, more where the knee's ``acos`` is ill-conditioned near full
stretch). Single env and vector env rows always go through the same implementation, so they stay
bit-identical to each other either way.

Kernels take named inputs: separate arrays, and NumPy structured arrays (one record of named fields, e.g. the
sensordata columns of each sensor) where a kernel reads many offsets or constants, so a kernel reads
``cols.com`` rather than ``ix[62]``; a record array is as cheap to pass as a plain array (numba types it by its
dtype), unlike a NamedTuple (typed field by field on every call: ~5 us per call for ten fields).

Compiled with numba when it is installed (the ``fast`` extra) and not disabled by the environment variable
``BIPED_ENVS_NUMBA=0``; :data:`AVAILABLE` says which. Without numba, :func:`jit` returns the function
itself (plain Python, never called by the envs: they take their NumPy paths).

numba caches each compiled function by its own module's source: after editing this module, also touch the
modules whose kernels call it (or clear their ``__pycache__``), or their cached kernels keep the old code.
"""

from __future__ import annotations

import math
import os
from typing import Callable, TypeVar

import numpy as np

try:  # optional dependency
    if os.environ.get("BIPED_ENVS_NUMBA", "1") == "0":
        raise ImportError("disabled by BIPED_ENVS_NUMBA=0")
    import numba
except ImportError:  # pragma: no cover - depends on the installation
    numba = None

#: True when the kernels are compiled (numba importable and not disabled)
AVAILABLE: bool = numba is not None

F = TypeVar("F", bound=Callable)


def jit(fn: F) -> F:
    """``numba.njit(cache=True, nogil=True)`` of ``fn`` when numba is available, else ``fn`` itself."""
    return numba.njit(cache=True, nogil=True)(fn) if numba is not None else fn


def record(dtype: np.dtype, **values: object) -> np.ndarray:
    """A one-element structured array of ``dtype`` with ``values`` (every field must be given): the named
    constants or column offsets a kernel reads as ``rec[0].name``."""
    missing = sorted(set(dtype.names) - set(values))
    extra = sorted(set(values) - set(dtype.names))
    if missing or extra:
        raise ValueError(f"record fields missing {missing} / unknown {extra}")
    out = np.zeros(1, dtype=dtype)
    for name, value in values.items():
        out[name] = value
    return out


@jit
def maximum(a: float, b: float) -> float:
    """``np.maximum`` of two scalars (NaN propagates, a tie returns ``a``)."""
    return a if (a >= b or a != a) else b


@jit
def minimum(a: float, b: float) -> float:
    """``np.minimum`` of two scalars (NaN propagates, a tie returns ``a``)."""
    return a if (a <= b or a != a) else b


@jit
def leg_ik(p0: np.ndarray, r0: np.ndarray, p7: np.ndarray, r7: np.ndarray, hip: np.ndarray, sole: np.ndarray,
           jog: float, thigh: float, shank: float, reach_tol: float) -> tuple[np.ndarray, int, float]:
    """:func:`biped_envs.robots.leg_ik.leg_ik_batch` row by row (the closed form of that module's docstring:
    S. Kajita et al., *Introduction to Humanoid Robotics*, Springer 2014, sec. 2.5, with the exact shank jog).

    ``p0, r0``: pelvis positions (n, 3) and rotations (n, 3, 3); ``p7, r7``: sole poses (n, 3), (n, 3, 3);
    ``hip``: the hip centre (3,); ``sole``: ankle centre to sole (3,). Every product and sum is the NumPy
    path's, in its order (the 3x3 products in full, zeros included). Returns (q (n, 6), the first row whose
    target is out of reach or -1, that row's hip-to-ankle distance)."""
    n = p0.shape[0]
    q = np.empty((n, 6))
    lo = (thigh - shank) ** 2 - reach_tol
    hi = (thigh + shank) ** 2 + reach_tol
    rf = np.empty((3, 3))
    a = np.empty((3, 3))
    x = np.empty((3, 3))
    for i in range(n):
        # foot pose in the pelvis frame: rf = r0^T r7, pf = r0^T (p7 - p0)
        for u in range(3):
            for v in range(3):
                rf[u, v] = r0[i, 0, u] * r7[i, 0, v] + r0[i, 1, u] * r7[i, 1, v] + r0[i, 2, u] * r7[i, 2, v]
        d0, d1, d2 = p7[i, 0] - p0[i, 0], p7[i, 1] - p0[i, 1], p7[i, 2] - p0[i, 2]
        h0 = hip[0] - (r0[i, 0, 0] * d0 + r0[i, 1, 0] * d1 + r0[i, 2, 0] * d2)
        h1 = hip[1] - (r0[i, 0, 1] * d0 + r0[i, 1, 1] * d1 + r0[i, 2, 1] * d2)
        h2 = hip[2] - (r0[i, 0, 2] * d0 + r0[i, 1, 2] * d1 + r0[i, 2, 2] * d2)
        # the hip centre seen from the ankle centre, in the foot frame: r = rf^T (h - pf) + s
        rx = rf[0, 0] * h0 + rf[1, 0] * h1 + rf[2, 0] * h2 + sole[0]
        ry = rf[0, 1] * h0 + rf[1, 1] * h1 + rf[2, 1] * h2 + sole[1]
        rz = rf[0, 2] * h0 + rf[1, 2] * h1 + rf[2, 2] * h2 + sole[2]
        rho2 = ry * ry + rz * rz
        vz2 = rho2 - jog * jog
        v2 = rx * rx + vz2
        if vz2 <= 0.0 or v2 > hi or v2 < lo:
            return q, i, math.sqrt(rx * rx + rho2)
        vz = math.sqrt(vz2)
        q6 = math.atan2(ry, rz) + math.atan2(jog, vz)
        c4 = minimum(maximum((v2 - thigh * thigh - shank * shank) / (2.0 * thigh * shank), -1.0), 1.0)
        q4 = math.acos(c4)
        q5 = math.atan2(-thigh * math.sin(q4), thigh * math.cos(q4) + shank) - math.atan2(rx, vz)
        # m = rf Rx(-q6) Ry(-(q4 + q5))
        c, s = math.cos(-q6), math.sin(-q6)
        for u in range(3):
            a[u, 0] = rf[u, 0] * 1.0 + rf[u, 1] * 0.0 + rf[u, 2] * 0.0
            a[u, 1] = rf[u, 0] * 0.0 + rf[u, 1] * c + rf[u, 2] * s
            a[u, 2] = rf[u, 0] * 0.0 + rf[u, 1] * -s + rf[u, 2] * c
        b = -(q4 + q5)
        c, s = math.cos(b), math.sin(b)
        for u in range(3):
            x[u, 0] = a[u, 0] * c + a[u, 1] * 0.0 + a[u, 2] * -s
            x[u, 1] = a[u, 0] * 0.0 + a[u, 1] * 1.0 + a[u, 2] * 0.0
            x[u, 2] = a[u, 0] * s + a[u, 1] * 0.0 + a[u, 2] * c
        q1 = math.atan2(-x[0, 1], x[1, 1])
        q2 = math.atan2(x[2, 1], -x[0, 1] * math.sin(q1) + x[1, 1] * math.cos(q1))
        q3 = math.atan2(-x[2, 0], x[2, 2])
        q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i, 4], q[i, 5] = q1, q2, q3, q4, q5, q6
    return q, -1, 0.0
