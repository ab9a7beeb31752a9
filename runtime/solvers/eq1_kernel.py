"""Eq. (1) of the paper compiled (numba): every level of a stack in one call.

    q̇₀ = 0,    q̇ᵢ = q̇ᵢ₋₁ + (JᵢPᵢ₋₁)⁺ (vᵢ − Jᵢq̇ᵢ₋₁),    q̇ = q̇ₙ,    Pᵢ = ZᵢZᵢᵀ

computed as :mod:`runtime.solvers.nullspace` describes: per level the SVD of Aᵢ = JᵢZᵢ₋₁
(m, k) = U S Vᵀ, r = #{σ > rcond·max(1, σ₁)} kept directions with the damped inverse
σ/(σ² + δ²) (or 1/σ undamped), q̇ += Zᵢ₋₁V_r S_r⁺ U_rᵀ (vᵢ − Jᵢq̇), Zᵢ = Zᵢ₋₁V_{r:}.

At the stack's size (a dozen levels of a few rows, n ≈ 30) each numpy call costs more than its
arithmetic, so the whole recursion is one compiled function: the levels come stacked (rows of
J and v, with the offsets where each level starts) and the LAPACK SVD (``gesdd``, full V, as
``numpy.linalg.svd``) is called from compiled code.

**The factor cache.** The factors of a level (r, U_r, the scale, W = Z V, of which W_r are its
directions and W_{r:} the null space left) depend only on Jᵢ and the null space above it. The
caller's cache arrays keep the factors of the leading levels of the last call; a level whose
rows equal the stored ones *bit for bit* (compared as integers: −0.0 ≠ 0.0, NaN never equal),
below levels that all did, reuses them; the first one that differs is factored afresh, stored,
and ends the reuse for the call. Constant Jacobians (the walk's selection, postures) at the top
of a stack are thus factored once. The result is the same with or without the cache, bit for bit.

The first call compiles the kernel (some seconds); numba keeps it in ``__pycache__`` for the
next processes (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["eq1", "project"]


@njit(cache=True)
def _same_rows(J: np.ndarray, stored: np.ndarray) -> bool:  # pragma: no cover - compiled
    """J and stored (m, n) are equal bit for bit (their int64 views)."""
    if J.shape != stored.shape:
        return False
    a = J.ravel().view(np.int64)
    b = stored.ravel().view(np.int64)
    for i in range(a.size):  # noqa: SIM110 (numba compiles no generator for all())
        if a[i] != b[i]:
            return False
    return True


@njit(cache=True)
def eq1(  # pragma: no cover - compiled; tests/runtime/solvers/test_nullspace.py checks it
    J_all: np.ndarray,  # (M, n) the levels' rows, stacked, C order
    v_all: np.ndarray,  # (M,)
    offsets: np.ndarray,  # (L + 1,) int64: level i is rows offsets[i]:offsets[i + 1]
    d2: float,  # δ², 0 for the undamped pseudo-inverse
    rcond: float,
    use_cache: bool,
    c_count: np.ndarray,  # (1,) int64: leading levels whose factors are stored
    c_J: np.ndarray,  # (L_max, m_max, n) their Jacobians
    c_m: np.ndarray,  # (L_max,) int64 rows of each
    c_rank: np.ndarray,  # (L_max,) int64 r
    c_k: np.ndarray,  # (L_max,) int64 k: columns of W
    c_U: np.ndarray,  # (L_max, m_max, m_max) U (m, m), first r columns used
    c_scale: np.ndarray,  # (L_max, m_max) σ/(σ² + δ²) damped, σ undamped
    c_W: np.ndarray,  # (L_max, n, n) W = Z V (n, k)
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """q̇ (n,), the parts (L, n) (Δq̇ of each level, summing to q̇), the ranks (L,) and the
    null basis Z (n, k) left after the last level. Raises on a non-finite SVD input."""
    n = J_all.shape[1]
    L = offsets.size - 1
    qdot = np.zeros(n)
    parts = np.zeros((L, n))
    ranks = np.zeros(L, np.int64)
    Z = np.eye(n)
    k = n
    reuse = use_cache
    for i in range(L):
        if k == 0:  # no DoF left: this level (and every lower one) gets nothing
            continue
        a, b = offsets[i], offsets[i + 1]
        m = b - a
        J = J_all[a:b]  # (m, n)
        hit = reuse and i < c_count[0] and c_m[i] == m and _same_rows(J, c_J[i, :m])
        if hit:
            r = c_rank[i]
            U = c_U[i, :m, :m]
            scale = c_scale[i, : min(m, k)]
            W = c_W[i, :, : c_k[i]]
        else:
            A = J if i == 0 else J @ Z  # (m, k); Z is the identity above level one
            U, s, Vt = np.linalg.svd(A)  # full U (m, m), Vt (k, k)
            W = Vt.T.copy() if i == 0 else Z @ Vt.T  # (n, k)
            tol = rcond * max(1.0, s[0]) if s.size else 0.0
            r = 0
            while r < s.size and s[r] > tol:  # s is sorted, largest first
                r += 1
            scale = s / (s * s + d2) if d2 else s.copy()
            if reuse:  # every level above came from the cache: store this one, end reuse
                c_count[0] = i  # consistent even if a later statement raised
                c_J[i, :m] = J
                c_m[i] = m
                c_rank[i] = r
                c_k[i] = k
                c_U[i, :m, :m] = U
                c_scale[i, : s.size] = scale
                c_W[i, :, :k] = W
                c_count[0] = i + 1
                reuse = False
        if r:
            residual = v_all[a:b] if i == 0 else v_all[a:b] - J @ qdot  # (m,)
            c = np.ascontiguousarray(U[:, :r]).T @ residual  # (r,)
            if d2:
                c *= scale[:r]
            else:
                c /= scale[:r]
            dq = np.ascontiguousarray(W[:, :r]) @ c  # (n,)
            qdot += dq
            parts[i] = dq
        ranks[i] = r
        Z = np.ascontiguousarray(W[:, r:])  # (n, k - r)
        k -= r
    return qdot, parts, ranks, Z.copy()  # a copy: Z may be a view of the cache's W


@njit(cache=True)
def project(Z: np.ndarray, g: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Pₙ g = Z (Zᵀ g) (n,) for an orthonormal null basis Z (n, k) (eq. (4)'s last term)."""
    if Z.shape[1] == 0:
        return np.zeros(Z.shape[0])
    return np.ascontiguousarray(Z) @ (np.ascontiguousarray(Z.T) @ g)
