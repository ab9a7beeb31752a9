"""The gated Kalman measurement update, compiled (numba): one call per delivered measurement.

For a prior (x, P) (n,), (n, n), a measurement with Jacobian H (k, n), noise R (k, k) and
innovation ν = z − h(x) (k,) (Bar-Shalom, Li and Kirubarajan, *Estimation with Applications to
Tracking and Navigation*, §5.2):

    S = H P Hᵀ + R,   d² = νᵀS⁻¹ν   (the gate: χ²ₖ),
    K = P Hᵀ S⁻¹ = (S⁻¹ H P)ᵀ   (S symmetric; S⁻¹ν and S⁻¹HP from one solve),
    x⁺ = x + K ν,   P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ   (Joseph form, then symmetrised),

the solves by LAPACK ``gesv`` (``np.linalg.solve``) and the products by BLAS (``np.dot``), as
the numpy formulas of :meth:`runtime.perception.kalman.ConstantVelocityModel.update` and
:meth:`runtime.perception.held.HeldObject._update` were; only the Python dispatch of their dozen
small array operations is gone (tests/runtime/perception/test_kalman_kernel.py keeps those
formulas as the reference). The world track (n = 6, H = [I 0]) and a held object (n = 3, a
stereo point with H = I or an image point with k = 2) share it.

The first call compiles (seconds); numba keeps it in ``__pycache__`` (``cache=True``) and
:func:`prepare_kernel` loads it when a perception is built, so that no tick compiles. Every
argument is a C-contiguous, writable float64 array (one compiled signature). A singular S (or a
non-finite one) raises :class:`numpy.linalg.LinAlgError`, as the numpy formulas did.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["joseph_update", "prepare_kernel"]


@njit(cache=True, error_model="numpy", nogil=True)
def joseph_update(
    P: np.ndarray,  # (n, n) prior covariance
    H: np.ndarray,  # (k, n) measurement Jacobian
    R: np.ndarray,  # (k, k) measurement noise
    nu: np.ndarray,  # (k,) innovation z − h(x)
    gate: float,  # d² above which the measurement is rejected (no update computed)
) -> np.ndarray:  # pragma: no cover - compiled
    """(d², K ν (n,), P⁺ (n², row-major)) in one array (1 + n + n²,); only d² (the rest NaN)
    when d² > ``gate``."""
    n, k = P.shape[0], nu.size
    out = np.full(1 + n + n * n, np.nan)
    HP = np.dot(H, P)  # (k, n)
    S = np.dot(HP, H.T) + R  # (k, k)
    rhs = np.empty((k, n + 1))  # [H P | ν]: S⁻¹ν and S⁻¹HP = Kᵀ from one LAPACK solve
    rhs[:, :n] = HP
    rhs[:, n] = nu
    solved = np.linalg.solve(S, rhs)  # (k, n + 1)
    d2 = np.dot(nu, np.ascontiguousarray(solved[:, n]))
    out[0] = d2
    if d2 > gate:
        return out
    K = np.ascontiguousarray(solved[:, :n].T)  # (n, k) = P Hᵀ S⁻¹ (P, S symmetric)
    IKH = np.eye(n) - np.dot(K, H)  # (n, n)
    P_new = np.dot(np.dot(IKH, P), IKH.T) + np.dot(np.dot(K, R), K.T)
    out[1 : 1 + n] = np.dot(K, nu)
    out[1 + n :] = (0.5 * (P_new + P_new.T)).ravel()
    return out


def prepare_kernel() -> None:
    """Load (or compile, the first time on a machine) :func:`joseph_update` with an update of
    each shape perception uses (its one signature): a perception calls it when it is built."""
    joseph_update(np.eye(6), np.eye(3, 6), np.eye(3), np.zeros(3), np.inf)
    joseph_update(np.eye(3), np.ones((2, 3)), np.eye(2), np.zeros(2), np.inf)
