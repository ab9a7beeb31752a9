"""numpy.linalg's LAPACK calls on small float64 matrices, without the wrapper's overhead.

``np.linalg.solve(a, b)`` on a 3×3 matrix spends ~9 µs checking and converting its arguments
around a ~2.5 µs LAPACK call (``dgesv`` through numpy's ``_umath_linalg`` gufuncs). Perception
makes a dozen such calls per camera frame. These functions make the *same* gufunc call under the
same floating-point error state (a singular matrix raises ``numpy.linalg.LinAlgError``, as
numpy's do), so their results are numpy's, bit for bit; what they skip is the argument handling:
the arguments must already be float64 arrays of the right shapes (square ``a``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.linalg import _linalg, _umath_linalg

_raise: Any = _linalg  # its error callbacks (private, untyped): numpy's own, so the same errors

__all__ = ["eigvalsh", "inv", "solve", "svd"]


def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a x = b: ``np.linalg.solve`` for float64 a (n, n) and b (n,) or (n, k)."""
    gufunc = _umath_linalg.solve1 if b.ndim == 1 else _umath_linalg.solve
    with np.errstate(
        call=_raise._raise_linalgerror_singular,
        invalid="call",
        over="ignore",
        divide="ignore",
        under="ignore",
    ):
        return gufunc(a, b, signature="dd->d")


def inv(a: np.ndarray) -> np.ndarray:
    """a⁻¹: ``np.linalg.inv`` for float64 a (n, n)."""
    with np.errstate(
        call=_raise._raise_linalgerror_singular,
        invalid="call",
        over="ignore",
        divide="ignore",
        under="ignore",
    ):
        return _umath_linalg.inv(a, signature="d->d")


def eigvalsh(a: np.ndarray) -> np.ndarray:
    """Eigenvalues (n,), ascending, of the symmetric a (n, n) from its lower triangle:
    ``np.linalg.eigvalsh`` for float64 a."""
    with np.errstate(
        call=_raise._raise_linalgerror_eigenvalues_nonconvergence,
        invalid="call",
        over="ignore",
        divide="ignore",
        under="ignore",
    ):
        return _umath_linalg.eigvalsh_lo(a, signature="d->d")


def svd(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """U (m, m), σ (min(m, n),) and Vᵀ (n, n) of float64 a (m, n): ``np.linalg.svd(a)``."""
    with np.errstate(
        call=_raise._raise_linalgerror_svd_nonconvergence,
        invalid="call",
        over="ignore",
        divide="ignore",
        under="ignore",
    ):
        u, s, vt = _umath_linalg.svd_f(a, signature="d->ddd")
    return u, s, vt
