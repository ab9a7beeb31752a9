"""``np.linalg``'s solve, inv, eigvalsh and svd for the small float64 matrices of perception.

Perception solves 3×3 normal equations (Gauss–Newton, eq. JᵀJ·δ = Jᵀ(z − h)), inverts and
checks 3×3 information matrices (R = σ²(JᵀJ)⁻¹), and takes the SVD of a 4×4 DLT matrix, a few
dozen times per camera frame. On such sizes ``np.linalg``'s wrappers cost several times the
LAPACK call itself (array checks, type resolution, ``wrap``). These functions call the very
gufuncs those wrappers call (``numpy.linalg._umath_linalg``: dgesv, also for the inverse,
dsyevd, dgesdd), with the same signature and the same error state, so the results are the same
bits and the failures the same :class:`numpy.linalg.LinAlgError` ("Singular matrix", ...).

On a numpy without that private module the functions are ``np.linalg``'s own (the same
results, the wrappers' cost). The caller guarantees what the wrappers would check: real float64
arrays, ``a`` square (n, n) (no stacks needed here, though the gufuncs take them).
"""

from __future__ import annotations

import numpy as np
from numpy.linalg import LinAlgError

try:
    from numpy.linalg import _umath_linalg as _lapack

    _GUFUNCS = True
except ImportError:  # pragma: no cover - a numpy without it: its public wrappers, below
    _GUFUNCS = False

__all__ = ["eigvalsh", "inv", "solve", "svd"]


def _singular(err: object, flag: object) -> None:
    raise LinAlgError("Singular matrix")


def _eig_failed(err: object, flag: object) -> None:
    raise LinAlgError("Eigenvalues did not converge")


def _svd_failed(err: object, flag: object) -> None:
    raise LinAlgError("SVD did not converge")


def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a·x = b: ``np.linalg.solve(a, b)`` for a (n, n), b (n,) or (n, k) float64."""
    gufunc = _lapack.solve1 if b.ndim == 1 else _lapack.solve
    with np.errstate(
        call=_singular, invalid="call", over="ignore", divide="ignore", under="ignore"
    ):
        return gufunc(a, b, signature="dd->d")


def inv(a: np.ndarray) -> np.ndarray:
    """a⁻¹ (n, n): ``np.linalg.inv(a)`` for a float64 (n, n)."""
    with np.errstate(
        call=_singular, invalid="call", over="ignore", divide="ignore", under="ignore"
    ):
        return _lapack.inv(a, signature="d->d")


def eigvalsh(a: np.ndarray) -> np.ndarray:
    """Eigenvalues (n,), ascending, of the symmetric a (its lower triangle):
    ``np.linalg.eigvalsh(a)``."""
    with np.errstate(
        call=_eig_failed, invalid="call", over="ignore", divide="ignore", under="ignore"
    ):
        return _lapack.eigvalsh_lo(a, signature="d->d")


def svd(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U (m, m), s (min(m, n),), Vᵀ (n, n)) with a = U·diag(s)·Vᵀ: ``np.linalg.svd(a)``
    (full matrices) for a float64 (m, n)."""
    with np.errstate(
        call=_svd_failed, invalid="call", over="ignore", divide="ignore", under="ignore"
    ):
        u, s, vh = _lapack.svd_f(a, signature="d->ddd")
    return u, s, vh


if not _GUFUNCS:  # pragma: no cover - see the module docstring
    solve = np.linalg.solve
    inv = np.linalg.inv
    eigvalsh = np.linalg.eigvalsh
    svd = np.linalg.svd
