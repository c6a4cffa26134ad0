"""Cart-table model and ZMP preview control (Kajita et al. 2003, ICRA, "Biped walking pattern
generation by using preview control of zero-moment point"), batched over rows.

Cart-table model (Kajita 2003, eq. 5-7; the thesis's eq. 2.29-2.31), per horizontal axis with
sample time ``T``, state ``x_k = [c, c_dot, c_ddot]`` and input ``u_k`` = CoM jerk::

    x_{k+1} = A x_k + B u_k,   p_k = C x_k
    A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]],  B = [T^3/6, T^2/2, T]^T,  C = [1, 0, -z_c/g]

Preview servo with integral action (Katayama et al. 1985, Int. J. Control 41(3); Kajita 2003,
eq. 8-12). The cost ``J = sum Qe e_k^2 + dx_k^T Qx dx_k + R du_k^2`` with ``e = p - p_ref`` is
minimised on the incremental system with state ``[e_k; dx_k]``::

    At = [[1, C A], [0, A]],  Bt = [C B; B],  It = [1, 0, 0, 0]^T,  Ft = [C A; A]
    Pt = DARE(At, Bt, diag(Qe, Qx I3), R)
    S  = (R + Bt^T Pt Bt)^-1
    Gi = S Bt^T Pt It,   Gx = S Bt^T Pt Ft
    Ac = At - Bt S Bt^T Pt At,  X_1 = -Ac^T Pt It,  Gp(1) = -Gi,
    Gp(j) = S Bt^T X_{j-1},  X_j = Ac^T X_{j-1}

and the control law, summed over the increments, is::

    u_k = -Gi sum_{i<=k} e_i - Gx x_k - sum_{j=1..N} Gp(j) p_ref,k+j

Second stage (Kajita 2003, §3.4): the multibody ZMP ``p*`` of the CoM pattern differs from the
cart-table ZMP; a second preview controller tracks ``dp = p_ref - p*`` and its CoM correction is
added to the first stage's CoM. It needs ``dp`` one preview time ahead, so the first stage runs
``N`` samples ahead and its outputs wait in a FIFO (:class:`TwoStagePreviewController`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from biped_envs.validation import check_int, check_positive, check_real

__all__ = [
    "cart_table_matrices",
    "preview_gains",
    "preview_samples",
    "PreviewGains",
    "PreviewController",
    "TwoStagePreviewController",
]

FloatArray = NDArray[np.float64]

_FLUSH = 2.0 ** -969


def _check_height(z_c: float, max_height: float | None) -> float:
    z = check_positive("z_c", z_c)
    if max_height is not None and z > float(max_height):
        raise ValueError(f"z_c={z!r} must be <= max_height={float(max_height)!r} (the robot's reach)")
    return z


def cart_table_matrices(T: float, z_c: float, g: float = 9.81,
                        max_height: float | None = None) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(A (3, 3), B (3,), C (3,))`` of the discrete cart-table model (Kajita 2003, eq. 7).

    Args:
        T: sample time (s), > 0. z_c: CoM (table) height (m), > 0 and <= ``max_height`` if given.
        g: gravity (m/s^2), > 0.
    """
    T = check_positive("T", T)
    z_c = _check_height(z_c, max_height)
    g = check_positive("g", g)
    a = np.array([[1.0, T, 0.5 * T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    b = np.array([T ** 3 / 6.0, 0.5 * T * T, T])
    c = np.array([1.0, 0.0, -z_c / g])
    return a, b, c


def preview_samples(preview_time: float, T: float) -> int:
    """Number of preview samples ``N = round(preview_time / T)``; at least one control period."""
    T = check_positive("T", T)
    preview_time = check_positive("preview_time", preview_time)
    if preview_time < T * (1.0 - 1e-9):
        raise ValueError(f"preview_time={preview_time!r} must be at least one control period T={T!r}")
    return max(1, int(round(preview_time / T)))


def preview_gains(T: float, z_c: float, g: float = 9.81, Qe: float = 1.0, Qx: float = 0.0,
                  R: float = 1e-6, n_preview: int = 320,
                  max_height: float | None = None) -> tuple[float, FloatArray, FloatArray]:
    """Preview-servo gains ``(Gi, Gx (3,), Gp (n_preview,))`` of the cart-table model.

    Katayama et al. 1985 augmentation as in Kajita 2003 eq. 8-12 (module docstring), solved with
    :func:`scipy.linalg.solve_discrete_are`. Sign convention:
    ``u_k = -Gi sum e - Gx x_k - sum_j Gp[j-1] p_ref,k+j`` (``Gp`` is negative: ``Gp[0] = -Gi``).

    Args:
        T: sample time (s). z_c: CoM height (m). g: gravity. Qe: ZMP-error weight (>= 0, finite).
        Qx: state-increment weight (scalar times I3, >= 0). R: jerk-increment weight (> 0).
        n_preview: number of preview samples N (>= 1). max_height: optional upper bound on z_c.
    """
    a, b, c = cart_table_matrices(T, z_c, g, max_height)
    Qe = check_real("Qe", Qe, low=0.0)
    Qx = check_real("Qx", Qx, low=0.0)
    R = check_positive("R", R)
    n_preview = check_int("n_preview", n_preview, low=1)
    if Qe == 0.0:
        raise ValueError("Qe=0.0 must be > 0: the ZMP error must be weighted")
    ca = c @ a
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = ca
    at[1:, 1:] = a
    bt = np.empty((4, 1))
    bt[0, 0] = c @ b
    bt[1:, 0] = b
    q = np.diag([Qe, Qx, Qx, Qx])
    p = scipy.linalg.solve_discrete_are(at, bt, q, np.array([[R]]))
    s = 1.0 / (R + float(bt[:, 0] @ p @ bt[:, 0]))
    it = np.array([1.0, 0.0, 0.0, 0.0])
    ft = np.vstack([ca[None, :], a])
    btp = bt[:, 0] @ p                       # Bt^T Pt, (4,)
    gi = s * float(btp @ it)
    gx = s * (btp @ ft)
    ac = at - s * np.outer(bt[:, 0], btp @ at)
    gp = np.empty(n_preview)
    gp[0] = -gi
    x = -ac.T @ p @ it
    for j in range(1, n_preview):
        gp[j] = s * float(bt[:, 0] @ x)
        x = ac.T @ x
    return gi, gx, gp


@dataclass(frozen=True)
class PreviewGains:
    """Gains and model of one preview controller (all axes share them)."""

    T: float
    z_c: float
    g: float
    n_preview: int
    Gi: float
    Gx: FloatArray
    Gp: FloatArray
    A: FloatArray
    B: FloatArray
    C: FloatArray

    @classmethod
    def design(cls, T: float, z_c: float, preview_time: float, g: float = 9.81, Qe: float = 1.0,
               Qx: float = 0.0, R: float = 1e-6, max_height: float | None = None) -> "PreviewGains":
        """Gains for a preview time (s), ``N = round(preview_time / T)`` samples."""
        n = preview_samples(preview_time, T)
        gi, gx, gp = preview_gains(T, z_c, g, Qe, Qx, R, n, max_height)
        a, b, c = cart_table_matrices(T, z_c, g, max_height)
        return cls(float(T), float(z_c), float(g), n, gi, gx, gp, a, b, c)


class PreviewController:
    """Batched preview controller: one cart-table state per entry of ``batch_shape``.

    ``batch_shape`` is arbitrary, e.g. ``(2, B)`` (axes x, y times environments) or ``(B, 2)``.
    :meth:`step` takes the reference window ``p_ref[k .. k+N]`` (``batch_shape + (N+1,)``,
    index 0 the current sample), applies the law of Kajita 2003 eq. 12 and advances the state to
    ``k+1``.

    Implementation: each row keeps one contiguous vector ``z = [c, c_dot, c_ddot, E, p, w_0 ..
    w_N]`` (state, error sum ``E``, ZMP ``p = C x`` and the window). With
    ``u = -Gi (E + C x - w_0) - Gx x - sum_j Gp(j) w_j`` the update of the first five entries is
    linear, ``z[:5] <- M z`` with ``M`` (5, N+6) built once (Kajita 2003 eq. 7 and 12)::

        x' = A x + B u,   E' = E + C x - w_0,   p' = C x'

    so a tick is one window copy and one small matrix product per row (the per-call overhead
    of numpy dominates for small batches). Rows are computed independently.
    """

    def __init__(self, gains: PreviewGains, batch_shape: tuple[int, ...]):
        self.gains = gains
        self.batch_shape = tuple(int(s) for s in batch_shape)
        n = gains.n_preview
        self.n_preview = n
        a, b, c = gains.A, gains.B, gains.C
        # u = k . z
        k = np.zeros(n + 6)
        k[:3] = -(gains.Gx + gains.Gi * c)
        k[3] = -gains.Gi
        k[5] = gains.Gi
        k[6:] = -gains.Gp
        m = np.zeros((5, n + 6))
        m[:3, :3] = a
        m[:3, :] += np.outer(b, k)
        m[3, :3] = c
        m[3, 3] = 1.0
        m[3, 5] = -1.0
        m[4, :] = c @ m[:3, :]
        self._mt = np.ascontiguousarray(m.T)
        # one spare row: the product is always a 2-D matrix product with >= 2 rows, whose rows
        # do not depend on how many there are (a 1-row product takes another BLAS path)
        rows = int(np.prod(self.batch_shape, dtype=np.int64))
        self._zall = np.zeros((rows + 1, n + 6))
        self._views()

    def _views(self) -> None:
        """The named views of the one state buffer ``_zall`` (rebuilt after unpickling: pickle copies views)."""
        n = self.n_preview
        rows = self._zall.shape[0] - 1
        self._new = np.empty((rows + 1, 5))
        self._z = self._zall[:rows].reshape(self.batch_shape + (n + 6,))
        #: writable view of the window part of the buffer: fill it and call ``step(None)``
        self.window = self._z[..., 5:]
        self.state = self._z[..., :3]
        self.error_sum = self._z[..., 3]
        self.zmp = self._z[..., 4]
        self._out = (self._z[..., 0], self._z[..., 1], self._z[..., 2], self._z[..., 4])

    def __getstate__(self) -> dict:
        keep = ("gains", "batch_shape", "n_preview", "_mt", "_zall")
        return {k: self.__dict__[k] for k in keep}

    def __setstate__(self, saved: dict) -> None:
        self.__dict__.update(saved)
        self._views()

    def reset(self, index: object = (), position: ArrayLike = 0.0) -> None:
        """Reset the entries ``state[index]`` to rest at ``position`` (integral cleared).

        ``index`` selects along the leading batch axes (``()`` = all), e.g. ``(slice(None), rows)``
        for a ``(2, B)`` batch; ``position`` broadcasts to the selection.
        """
        sel = index if isinstance(index, tuple) else (index,)
        z = self._z[sel]
        z[..., :5] = 0.0
        z[..., 0] = position
        z[..., 4] = z[..., 0]
        self._z[sel] = z

    def step(self, p_ref_window: ArrayLike | None) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Advance every row by one period.

        Args:
            p_ref_window: ``batch_shape + (N+1,)``: ``p_ref`` at ``k, k+1, ..., k+N``; ``None`` if
                :attr:`window` was already filled in place.

        Returns:
            ``(com, com_vel, com_acc, zmp)`` at ``k+1`` (views of internal arrays, each
            ``batch_shape``); ``zmp = C x_{k+1}`` tracks ``p_ref_window[..., 1]``.
        """
        if p_ref_window is not None:
            self.window[...] = p_ref_window
        np.matmul(self._zall, self._mt, out=self._new)
        # flush subnormal numbers to zero (a state resting for long decays into them, and
        # subnormal arithmetic is ~100x slower): x + c - c with c = 2^-969 rounds |x| < 2^-1021 to
        # 0 or a normal number and leaves every |x| > 2^-916 unchanged
        self._new += _FLUSH
        self._new -= _FLUSH
        self._zall[:, :5] = self._new
        return self._out


class TwoStagePreviewController:
    """Kajita 2003 §3.4 two-stage preview control, batched.

    Stage 1 is a :class:`PreviewController` on ``p_ref``; a user function ``multibody_zmp(com,
    com_vel, com_acc) -> p*`` (each ``batch_shape``; e.g. the multibody model's ZMP of the pattern)
    gives the ZMP the real robot would make. Stage 2 is a second preview controller tracking
    ``dp = p_ref - p*``, started from rest at its first sample. Because stage 2 needs ``dp`` up to
    one preview time ahead, stage 1 runs ``N`` samples ahead: :meth:`step` takes the window
    ``p_ref[k+N .. k+2N]`` and returns ``x1_{k+1} + x2_{k+1}``, the stage-1 output delayed by
    ``N`` samples through a FIFO plus the stage-2 correction. The FIFO starts full of the first
    (resting) sample, so a reference that holds still for one preview time at the start (as the
    walking reference does) gives the same pattern as running stage 1 ahead in advance.
    """

    def __init__(self, gains: PreviewGains, batch_shape: tuple[int, ...],
                 multibody_zmp: Callable[[FloatArray, FloatArray, FloatArray], FloatArray]):
        self.gains = gains
        self.batch_shape = tuple(int(s) for s in batch_shape)
        n = gains.n_preview
        self.n_preview = n
        self.stage1 = PreviewController(gains, self.batch_shape)
        self.stage2 = PreviewController(gains, self.batch_shape)
        self.multibody_zmp = multibody_zmp
        rows = int(np.prod(self.batch_shape, dtype=np.int64))
        # ring buffers of the last N+1 stage-1 samples per row, slot = sample % (N+1)
        self._x1 = np.zeros((rows, n + 1, 3))
        self._dp = np.zeros((rows, n + 1))
        self._k = np.zeros(self.batch_shape, dtype=np.int64)
        self._base = (np.arange(rows) * (n + 1)).reshape(self.batch_shape)
        self._ar = np.arange(n + 1)
        self.com = np.zeros(self.batch_shape)
        self.com_vel = np.zeros(self.batch_shape)
        self.com_acc = np.zeros(self.batch_shape)
        self.zmp = np.zeros(self.batch_shape)

    def reset(self, p_ref0: ArrayLike, index: object = (), position: ArrayLike | None = None) -> None:
        """Reset rows to rest at ``position`` (default ``p_ref0``), FIFO full of that rest sample."""
        sel = index if isinstance(index, tuple) else (index,)
        pos = p_ref0 if position is None else position
        self.stage1.reset(sel, pos)
        x1 = self.stage1.state
        dp = np.broadcast_to(np.asarray(p_ref0, dtype=float)
                             - self.multibody_zmp(x1[..., 0], x1[..., 1], x1[..., 2]), self.batch_shape)
        rows = np.arange(self._dp.shape[0]).reshape(self.batch_shape)[sel].ravel()
        self._x1[rows] = x1.reshape(-1, 1, 3)[rows]
        self._dp[rows] = dp.reshape(-1, 1)[rows]
        self.stage2.reset(sel, dp[sel])
        self._k[sel] = 0
        self._refresh()

    def _refresh(self) -> None:
        x1 = self._x1.reshape(-1, 3)[self._base + self._k % (self.n_preview + 1)]
        x2 = self.stage2.state
        np.add(x1[..., 0], x2[..., 0], out=self.com)
        np.add(x1[..., 1], x2[..., 1], out=self.com_vel)
        np.add(x1[..., 2], x2[..., 2], out=self.com_acc)
        np.multiply(self.com_acc, self.gains.C[2], out=self.zmp)
        self.zmp += self.com

    def step(self, p_ref_window_ahead: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Advance one period; ``p_ref_window_ahead`` is ``p_ref[k+N .. k+2N]`` (``batch_shape + (N+1,)``).

        Returns ``(com, com_vel, com_acc, zmp)`` at ``k+1`` (first plus second stage; ``zmp`` is
        the cart-table ZMP of that sum).
        """
        n1 = self.n_preview + 1
        w = np.asarray(p_ref_window_ahead, dtype=float)
        # stage 2 at sample k on dp[k .. k+N] (oldest first: slots (k + j) % (N+1))
        idx = self._base[..., None] + (self._k[..., None] + self._ar) % n1
        self.stage2.window[...] = self._dp.ravel()[idx]
        self.stage2.step(None)
        # stage 1 from sample k+N to k+N+1; its sample goes to the freed slot of sample k
        c, v, a, _ = self.stage1.step(w)
        slot = self._base + self._k % n1
        self._dp.ravel()[slot] = w[..., 1] - self.multibody_zmp(c, v, a)
        self._x1.reshape(-1, 3)[slot] = self.stage1.state
        self._k += 1
        self._refresh()
        return self.com, self.com_vel, self.com_acc, self.zmp
