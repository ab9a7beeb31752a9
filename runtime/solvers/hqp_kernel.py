"""The hierarchy of QPs' linear algebra compiled (numba): the levels between two QPs in one call.

:func:`~runtime.solvers.hqp.hqp_solve` walks the levels as eq. (1) does, on an orthonormal
basis Z (n, k) of the solutions of the levels above, at x (n,):

    A = J Z = U S Vᵀ,   r = #{σ > rcond·max(1, σ₁)},   W = Z V,   c = S_r⁻¹ U_rᵀ (v − J x),
    step x + W_r c (eq. (1)'s),   Z ← W_{r:}

until a step leaves the bounds; that level is then a QP (:func:`level_problem`), solved outside
(a QP solver is a Python call), in the coordinates of V, y = V c, where the Hessian AᵀA = V S² Vᵀ
is diagonal. After it, :func:`settle` moves x and keeps the directions that change neither A y
nor a bound the QP found active.

At the stack's size (a few rows per level, n ≈ 30) a numpy call costs more than its arithmetic,
so the levels between two QPs are one compiled call (:func:`advance`), with the arithmetic of
:func:`~runtime.solvers.eq1_kernel.eq1` (undamped, no factor cache): with bounds that no step
leaves, x is eq. (1)'s q̇. Returning an array from compiled code costs more than computing a
small one, so the functions write into the caller's buffers (:class:`Workspace`) and return
sizes. Compiled once per machine (``cache=True``), like eq. (1)'s kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["Workspace", "advance", "level_problem", "narrow", "settle"]


class Workspace:
    """The buffers the kernels fill for a solve with n joints. A matrix with k columns lives in
    the first n·k entries of its flat buffer (C order): :meth:`matrix` gives the view."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.x = np.zeros(n)  # the solution so far
        self.Z = np.zeros(n * n)  # (n, k) the basis of the levels above
        self.W = np.zeros(n * n)  # (n, k) Z V of the level that is a QP
        self.s = np.zeros(n)  # its singular values (first min(m, k))
        self.c = np.zeros(n)  # its eq. (1) step in the coordinates of V (first r)
        self.h = np.zeros(n)  # the QP: diag(h), f, rows G (p, k) and their bounds
        self.f = np.zeros(n)
        self.G = np.zeros(n * n)
        self.lo = np.zeros(n)
        self.hi = np.zeros(n)
        self.rows = np.zeros(n, np.int64)  # the joint of each row of G

    @staticmethod
    def matrix(buffer: np.ndarray, rows: int, cols: int) -> np.ndarray:
        """The (rows, cols) matrix held at the start of a flat buffer (a view)."""
        return buffer[: rows * cols].reshape(rows, cols)


@njit(cache=True)
def _rank(s: np.ndarray, rcond: float) -> int:  # pragma: no cover - compiled
    """#{σ > rcond·max(1, σ₁)} for singular values s sorted largest first."""
    tol = rcond * max(1.0, s[0]) if s.size else 0.0
    r = 0
    while r < s.size and s[r] > tol:
        r += 1
    return r


@njit(cache=True)
def advance(  # pragma: no cover - compiled; tests/runtime/solvers/test_hqp_kernel.py checks it
    J_all: np.ndarray,  # (M, n) the levels' rows, stacked, C order
    v_all: np.ndarray,  # (M,)
    offsets: np.ndarray,  # (L + 1,) int64: level i is rows offsets[i]:offsets[i + 1]
    start: int,  # the first level to take
    k: int,  # columns of Z
    identity: bool,  # Z is the identity (no level taken yet): skip the products with it
    lower: np.ndarray,  # (n,) bounds a step must keep (with the caller's slack)
    upper: np.ndarray,  # (n,)
    rcond: float,
    x: np.ndarray,  # (n,) in: the solution of the levels above; out: of the levels taken
    Z_buf: np.ndarray,  # (n·n,) in/out: Z (n, k), orthonormal basis of their solutions
    W_buf: np.ndarray,  # (n·n,) out: W = Z V (n, k) of the level whose step leaves the bounds
    s_out: np.ndarray,  # (n,) out: its singular values
    c_out: np.ndarray,  # (n,) out: its step S_r⁻¹U_rᵀ(v − J x) (first r)
) -> tuple[int, int, int]:
    """Eq. (1)'s steps from level ``start`` while each keeps x within [lower, upper].

    Returns (i, k, r): i the first level whose step leaves the bounds (L when none does, or
    when no DoF is left), k the columns of Z (and W) before it, r that level's rank.
    """
    n = x.size
    L = offsets.size - 1
    Z = Z_buf[: n * k].reshape((n, k))
    for i in range(start, L):
        if k == 0:
            break
        a, b = offsets[i], offsets[i + 1]
        m = b - a
        J = J_all[a:b]  # (m, n)
        A = J.copy() if identity else J @ Z  # (m, k)
        # full V only when the level has fewer rows than DoF (its null space); U thin
        U, s, Vt = np.linalg.svd(A, full_matrices=m < k)  # U (m, ·), Vt (k, k)
        W = Vt.T.copy() if identity else Z @ Vt.T  # (n, k)
        r = _rank(s, rcond)
        c = np.zeros(r)
        trial = x.copy()
        if r:
            residual = v_all[a:b] - J @ x  # (m,)
            c = np.ascontiguousarray(U[:, :r]).T @ residual  # (r,)
            c /= s[:r]
            trial += np.ascontiguousarray(W[:, :r]) @ c  # (n,)
        inside = True
        for j in range(n):
            if not (lower[j] <= trial[j] <= upper[j]):
                inside = False
                break
        if not inside:
            W_buf[: n * k].reshape((n, k))[:, :] = W
            s_out[: s.size] = s
            c_out[:r] = c
            return i, k, r
        x[:] = trial
        k -= r
        Z = Z_buf[: n * k].reshape((n, k))
        Z[:, :] = W[:, r:]  # (n, k - r)
        identity = False
    return L, k, 0


@njit(cache=True)
def level_problem(  # pragma: no cover - compiled
    k: int,  # columns of W
    r: int,  # directions the level's objective uses
    x: np.ndarray,  # (n,) the solution of the levels above
    lower: np.ndarray,  # (n,) the bounds (may hold ±inf)
    upper: np.ndarray,
    eps: float,  # the weight of the directions the level does not use (0; 1 for the norm QP)
    slack: float,  # a joint whose row of W is within this of 0 does not move
    W_buf: np.ndarray,  # (n·n,) W = Z V (n, k) of the level
    s: np.ndarray,  # (n,) its singular values
    c: np.ndarray,  # (n,) its eq. (1) step in the coordinates of V (first r)
    h: np.ndarray,  # (n,) out: the QP's diagonal Hessian (first k)
    f: np.ndarray,  # (n,) out: its linear term (first k)
    G_buf: np.ndarray,  # (n·n,) out: its rows G (p, k)
    lo: np.ndarray,  # (n,) out: their bounds (first p)
    hi: np.ndarray,
    rows: np.ndarray,  # (n,) int64 out: the joint of each row
) -> int:
    """The level's QP in y (k,), x + W y its solution (:mod:`runtime.solvers.level_qp`):

        min ½ yᵀdiag(h)y + fᵀy   s.t.   lo ≤ G y ≤ hi,   = ½‖S_r (y_r − c)‖² + ½ε‖y_{r:}‖² + const

    h = (σ² for the r used directions, ε for the others), f = −σ²c (0 beyond r); the
    rows of W for the joints the level can move that have a finite bound, their bounds
    lower − x, upper − x relaxed to keep y = 0 feasible (the levels above may end a solver's
    tolerance outside a bound). Returns p, the number of rows."""
    n = x.size
    W = W_buf[: n * k].reshape((n, k))
    for j in range(k):
        h[j] = eps
        f[j] = 0.0
    for j in range(r):
        s2 = s[j] * s[j]
        h[j] = s2
        f[j] = -s2 * c[j]
    p = 0
    for j in range(n):
        if not (np.isfinite(lower[j]) or np.isfinite(upper[j])):
            continue
        for col in range(k):
            if abs(W[j, col]) > slack:  # the level moves joint j
                rows[p] = j
                p += 1
                break
    G = G_buf[: p * k].reshape((p, k))
    for i in range(p):
        j = rows[i]
        G[i] = W[j]
        lo[i] = min(lower[j] - x[j], 0.0)
        hi[i] = max(upper[j] - x[j], 0.0)
    return p


@njit(cache=True)
def settle(  # pragma: no cover - compiled
    k: int,  # columns of W
    r: int,  # directions the level's objective uses
    p: int,  # rows of the QP
    y: np.ndarray,  # (k,) the QP's solution
    lam: np.ndarray,  # (p,) its multipliers: > 0 at the upper bound, < 0 at the lower
    tol: float,  # a multiplier and a gap below this (relative to the objective) are zero
    rcond: float,
    W_buf: np.ndarray,  # (n·n,) W (n, k) of the level
    f: np.ndarray,  # (n,) the QP's linear term (first k: the objective's scale)
    G_buf: np.ndarray,  # (n·n,) its rows G (p, k), their bounds lo, hi and joints rows
    lo: np.ndarray,
    hi: np.ndarray,
    rows: np.ndarray,
    x: np.ndarray,  # (n,) in/out: x + W y
    Z_buf: np.ndarray,  # (n·n,) out: the next levels' basis
) -> int:
    """x += W y; Z ← the directions of W that keep the level's A y and every bound at which the
    QP ended with a non-zero multiplier (every optimal point of the level's QP has both:
    complementary slackness), by :func:`narrow`. Returns the columns of Z."""
    n = x.size
    W = W_buf[: n * k].reshape((n, k))
    G = G_buf[: p * k].reshape((p, k))
    scale = 1.0
    for j in range(k):
        scale = max(scale, abs(f[j]))
    t = tol * scale
    Gy = G @ y
    active = np.zeros(p, np.int64)
    q = 0
    for i in range(p):
        if (lam[i] > t and abs(Gy[i] - hi[i]) <= t) or (lam[i] < -t and abs(Gy[i] - lo[i]) <= t):
            active[q] = rows[i]
            q += 1
    x += W @ y
    N = narrow(W, r, active[:q], rcond)
    Z_buf[: N.size] = N.ravel()
    return N.shape[1]


@njit(cache=True)
def narrow(  # pragma: no cover - compiled
    W: np.ndarray,  # (n, k) Z V of the level
    r: int,  # directions of V the level's objective uses
    rows: np.ndarray,  # (p,) int64: joints whose bound is active with a non-zero multiplier
    rcond: float,
) -> np.ndarray:
    """Orthonormal basis (n, k') of {W y : y_{:r} = 0, (W y)_j = 0 for j in rows}: the
    directions that keep the level's A y and its active bounds."""
    Wn = np.ascontiguousarray(W[:, r:])  # (n, k - r)
    if rows.size == 0 or Wn.shape[1] == 0:
        return Wn
    M = np.empty((rows.size, Wn.shape[1]))
    for i in range(rows.size):
        M[i] = Wn[rows[i]]
    _, s, Vt = np.linalg.svd(M)
    q = _rank(s, rcond)
    return np.ascontiguousarray(Wn @ np.ascontiguousarray(Vt[q:].T))
