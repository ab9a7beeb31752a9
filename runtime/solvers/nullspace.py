"""Recursive null-space projection, paper eq. (1) (Siciliano & Slotine 1991).

    q̇₀ = 0,    q̇ᵢ = q̇ᵢ₋₁ + (JᵢPᵢ₋₁)⁺ (vᵢ − Jᵢq̇ᵢ₋₁),    q̇ = q̇ₙ

with Pᵢ the projector onto the null space of the augmented Jacobian (J₁ … Jᵢ).

**How it is computed.** The projector is kept as an orthonormal basis Z of the remaining null
space (Pᵢ = ZᵢZᵢᵀ, Z₀ = I) instead of an n×n matrix. Since (JZZᵀ)⁺ = Z(JZ)⁺ for orthonormal Z,
each level needs one SVD of the small projected Jacobian Aᵢ = JᵢZᵢ₋₁ (mᵢ, kᵢ), kᵢ = DoF left:

    Aᵢ = U S Vᵀ,   r = #{σ > tol},   q̇ += Zᵢ₋₁ V_r S_r⁻¹ U_rᵀ (vᵢ − Jᵢq̇),   Zᵢ = Zᵢ₋₁ V_{r:}

Directions with σ ≤ tol = rcond·max(1, σ₁) are truncated, so a level with no DoF left (k = 0) or
a singular level stays finite. With ``damping`` δ > 0, the kept directions use the damped inverse
σ/(σ² + δ²) (damped least squares); the null space is still the exact complement of the kept
directions, so lower levels never disturb higher ones.

A :class:`FactorCache` kept from one call to the next skips the SVDs (and the ranks and damped
inverses made from them) of leading levels that did not change (constant Jacobians such as the
walk's and the postures', on an unchanged null space): the factors are those the SVD gave for
the same matrix, so q̇ is the same, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from runtime.solvers.levels import Level, SolverError, check_levels

__all__ = ["FactorCache", "NullspaceSolution", "nullspace_decompose", "nullspace_solve"]

RCOND = 1e-10


@dataclass(frozen=True)
class NullspaceSolution:
    """Eq. (1) in detail.

    ``qdot`` (n,) is the solution; ``parts`` (L, n) the contribution of each level (they sum to
    qdot); ``ranks`` the rank each level used; ``null_basis`` (n, k) an orthonormal basis of the
    null space left after the last level (P_n = Z Zᵀ, for eq. (4)).
    """

    qdot: np.ndarray
    parts: np.ndarray
    ranks: tuple[int, ...]
    null_basis: np.ndarray

    def project(self, g: np.ndarray) -> np.ndarray:
        """P_n g (n,): a joint-space vector projected into the last null space."""
        Z = self.null_basis
        return Z @ (Z.T @ g)  # not ndarray.dot: on these views it rounds otherwise (test)


def _svd(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    U, s, Vt, info = lapack.dgesdd(A, compute_uv=1, full_matrices=1)
    if info != 0:  # divide-and-conquer did not converge: fall back to the QR-iteration SVD
        U, s, Vt, info = lapack.dgesvd(A, compute_uv=1, full_matrices=1)
        if info != 0:
            raise SolverError(f"SVD of a {A.shape} projected Jacobian failed (LAPACK info {info})")
    return U, s, Vt


class FactorCache:
    """The factors of the leading levels of the previous solve, reused while they are equal.

    A level whose Jacobian is constant (a posture, the walk's selection matrix) projected on a
    null space that is itself unchanged gives the same Aᵢ = JᵢZᵢ₋₁, hence the same factors, tick
    after tick. Entry i holds Jᵢ and its :class:`_Factors` and is valid only while J₀ … Jᵢ all
    equal the ones stored (compared bit for bit every call, so it never goes stale) and the
    solve's ``rcond`` and damping are those the factors were made with: the first level that
    differs is factored afresh and ends the reuse for that call. The arrays handed out are
    read-only. One cache serves one caller (a controller), not several stacks at once.
    """

    def __init__(self) -> None:
        self._entries: list[tuple[tuple[tuple[int, ...], bytes], _Factors]] = []
        self._settings: tuple[float, float] | None = None  # (rcond, δ²) of the entries

    def use(self, rcond: float, d2: float) -> None:
        """Start a solve with these settings (the entries are dropped if they were others)."""
        if self._settings != (rcond, d2):
            self._entries.clear()
            self._settings = (rcond, d2)

    def lookup(self, i: int, J: np.ndarray) -> _Factors | None:
        """The stored factors of level i if J is bit for bit its stored Jacobian, else None."""
        if i >= len(self._entries):
            return None
        key, factors = self._entries[i]
        return factors if key == _key(J) else None

    def store(self, i: int, J: np.ndarray, factors: _Factors) -> None:
        """Level i's factors (every entry below it is dropped: they depend on this one)."""
        del self._entries[i:]
        self._entries.append((_key(J), factors))


class _Factors(NamedTuple):
    """What a level needs of the SVD A = U S Vᵀ (A (m, k)) of its projected Jacobian, with
    r = #{σ > tol} kept directions (read-only views of LAPACK's arrays)."""

    rank: int  # r
    U: np.ndarray  # (m, r) U_r
    scale: np.ndarray  # (r,): σ/(σ² + δ²) when damped (multiplies), else σ (divides)
    damped: bool
    W: np.ndarray  # (n, r) Z V_r: the kept directions in joint space
    null: np.ndarray  # (n, k - r) Z V_{r:}: the null space left


def _key(J: np.ndarray) -> tuple[tuple[int, ...], bytes]:
    """J's shape and bytes: equal keys, bitwise-equal float64 matrices (0.3 µs for 12×30)."""
    return J.shape, J.tobytes()


def _factor(A: np.ndarray, Z: np.ndarray | None, rcond: float, d2: float) -> _Factors:
    """The factors of A (m, k) on the null basis Z (n, k) (None: the identity, V itself).

    σ ≤ tol = rcond·max(1, σ₁) are truncated; SolverError if a σ is not finite."""
    U, s, Vt, info = lapack.dgesdd(A, compute_uv=1, full_matrices=1)
    if info:
        U, s, Vt = _svd(A)
    W = Vt.T if Z is None else Z.dot(Vt.T)  # (n, k)
    sv = s.tolist()  # a Python loop beats numpy's call overhead on a dozen values
    if not math.isfinite(sum(sv)):
        raise SolverError("non-finite singular values")  # _checked_solve names the level
    tol = rcond * max(1.0, sv[0]) if sv else 0.0
    r = 0
    while r < len(sv) and sv[r] > tol:  # s is sorted, largest first
        r += 1
    # the damped inverse σ/(σ² + δ²) (a multiplier), or σ itself (a divisor)
    scale = np.array([x / (x * x + d2) for x in sv[:r]]) if d2 else s[:r].copy()
    for a in (U, scale, W):
        a.setflags(write=False)
    return _Factors(r, U[:, :r], scale, bool(d2), W[:, :r], W[:, r:])


def _solve(
    levels: Sequence[Level],
    damping: float,
    rcond: float,
    n: int,
    keep: bool,
    cache: FactorCache | None = None,
) -> tuple[np.ndarray, list[np.ndarray], list[int], np.ndarray | None]:
    # Written for few numpy calls per level: at this size each call costs more than its flops.
    # The products are ndarray.dot: the BLAS calls @ makes for these shapes and layouts (the
    # same bits: tests/runtime/solvers/test_nullspace.py), without matmul's dispatch.
    qdot = np.zeros(n)
    parts: list[np.ndarray] = []
    ranks: list[int] = []
    Z: np.ndarray | None = None  # None stands for the identity (nothing projected yet)
    k = n
    d2 = damping * damping
    if cache is not None:
        cache.use(rcond, d2)
    reuse = cache is not None  # every level above this one came from the cache
    for i, (J, v) in enumerate(levels):
        if k == 0:  # no DoF left: this level (and every lower one) gets nothing
            ranks.append(0)
            if keep:
                parts.append(np.zeros(n))
            continue
        factors = cache.lookup(i, J) if reuse and cache is not None else None
        if factors is None:
            factors = _factor(J if Z is None else J.dot(Z), Z, rcond, d2)  # A (m, k)
            if reuse and cache is not None:
                cache.store(i, J, factors)
                reuse = False
        r, U, scale, damped, W, null = factors
        if r:
            residual = v if Z is None else v - J.dot(qdot)  # (m,); q̇ = 0 before level one
            c = residual.dot(U)  # (r,)
            if damped:
                c *= scale
            else:
                c /= scale
            dq = W.dot(c)  # (n,)
            qdot += dq
        else:
            dq = np.zeros(n)
        if keep:
            parts.append(dq)
        ranks.append(r)
        Z = null  # (n, k - r)
        k -= r
    return qdot, parts, ranks, Z


def _checked_solve(
    levels: Sequence[Level],
    damping: float,
    rcond: float,
    n: int,
    keep: bool,
    cache: FactorCache | None = None,
) -> tuple[np.ndarray, list[np.ndarray], list[int], np.ndarray | None]:
    """_solve, checking finiteness once at the end (cheap) and naming the culprit level only if
    something is not finite (a NaN may also make LAPACK fail on the way)."""
    try:
        out = _solve(levels, damping, rcond, n, keep, cache)
        if math.isfinite(out[0].sum()):
            return out
    except SolverError:
        pass
    for i, (J, v) in enumerate(levels):
        if not (np.isfinite(J).all() and np.isfinite(v).all()):
            raise SolverError(f"level {i}: J or v has a NaN or an infinity")
    raise SolverError("eq. (1) produced a non-finite q̇; raise `damping` or `rcond`")


def nullspace_solve(
    levels: Sequence[Level], damping: float = 0.0, *, rcond: float = RCOND
) -> np.ndarray:
    """q̇ (n,) of eq. (1) for levels ``[(J_i (m_i, n), v_i (m_i,)), ...]``, highest first.

    ``damping`` δ (same unit as J's singular values) damps the pseudo-inverses: σ/(σ² + δ²).
    ``rcond`` truncates singular values below rcond·max(1, σ₁) of each projected Jacobian.
    """
    if damping < 0:
        raise SolverError(f"damping must be ≥ 0, got {damping}")
    checked, n = check_levels(levels, finite=False)
    return _checked_solve(checked, damping, rcond, n, keep=False)[0]


def nullspace_decompose(
    levels: Sequence[Level],
    damping: float = 0.0,
    *,
    rcond: float = RCOND,
    n: int | None = None,
    cache: FactorCache | None = None,
    trusted: bool = False,
) -> NullspaceSolution:
    """Eq. (1) with each level's contribution and the last null space (see NullspaceSolution).

    ``n`` is needed only when ``levels`` is empty (then q̇ = 0 and the null space is everything).
    ``cache`` (a :class:`FactorCache` kept by the caller from tick to tick) reuses the SVDs of
    leading levels that did not change; the result is the same, bit for bit. ``trusted`` (with
    ``n``) skips :func:`check_levels` for a caller that builds its levels as float arrays
    J (m, n), v (m,) itself (the controller, every tick); finiteness is checked at the end
    either way.
    """
    if damping < 0:
        raise SolverError(f"damping must be ≥ 0, got {damping}")
    if trusted and n is not None:
        checked = levels
    else:
        checked, n = check_levels(levels, n, finite=False)
    qdot, parts, ranks, Z = _checked_solve(checked, damping, rcond, n, True, cache)
    basis = np.eye(n) if Z is None else Z
    stacked = np.array(parts) if parts else np.zeros((0, n))
    return NullspaceSolution(qdot, stacked, tuple(ranks), basis)
