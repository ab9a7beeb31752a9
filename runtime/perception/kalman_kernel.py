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
stereo point with H = I or an image point with k = 2) share it. A world track's delivery runs
in one call, :func:`track_delivery`: the prediction to the capture time, the triangulation
covariance at the predicted position and this update (a frame's code runs cold, three control
ticks in twenty, where each compiled call and its Python glue cost tens of µs).

The first call compiles (seconds); numba keeps it in ``__pycache__`` (``cache=True``) and
:func:`prepare_kernel` loads it when a perception is built, so that no tick compiles. Every
argument is a C-contiguous, writable float64 array (one compiled signature). A singular S (or a
non-finite one) raises :class:`numpy.linalg.LinAlgError`, as the numpy formulas did. numba's
cache of :func:`track_delivery` is keyed on this file only: after a change to
:func:`runtime.perception.stereo_kernel.covariance_core`, clear ``__pycache__``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from runtime.perception.stereo_kernel import covariance_core

__all__ = ["joseph_update", "prepare_kernel", "track_delivery"]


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


@njit(cache=True, error_model="numpy", nogil=True)
def track_delivery(
    x: np.ndarray,  # (6,) the track's state (p, v) at its time
    P: np.ndarray,  # (6, 6) its covariance
    FQ: np.ndarray,  # (2, 6, 6) F and Q of the prediction to the capture time
    geo: np.ndarray,  # (15n,) the views the point was triangulated from (stereo_kernel), or (0,)
    z: np.ndarray,  # (3,) the triangulated position
    R: np.ndarray,  # (3, 3) its covariance at z
    radius: float,  # m, the object's
    sigma_px: float,  # px, the pixel standard deviation
    gate: float,  # d² above which the measurement is rejected
) -> np.ndarray:  # pragma: no cover - compiled
    """A world track's delivery in one call: the prediction x⁻ = F x, P⁻ = F P Fᵀ + Q to the
    capture time, the measurement's covariance σ²(JᵀJ)⁻¹ re-evaluated at the predicted position
    (:func:`runtime.perception.stereo_kernel.covariance_core`; R itself when it is not finite or
    there are no views) and the gated update with H = [I 0] (:func:`joseph_update`):
    (d², x⁻ (6,), P⁻ (36,), x⁺ (6,), P⁺ (36,)) (85,), x⁺ and P⁺ NaN when d² > ``gate``.

    These are the formulas of ``ConstantVelocityModel.predict``, the stereo covariance and
    ``gated_update`` one after the other; a delivered frame runs cold (3 control ticks in 20),
    so one compiled call replaces three and their Python glue."""
    out = np.full(85, np.nan)
    F, Q = FQ[0], FQ[1]
    xp = np.dot(F, x)
    Pp = np.dot(np.dot(F, P), F.T) + Q
    Rm = R
    if geo.size > 0:
        near = covariance_core(geo, np.ascontiguousarray(xp[:3]), radius, sigma_px)
        if np.isfinite(near).all():
            Rm = near
    nu = z - xp[:3]
    upd = joseph_update(Pp, np.eye(3, 6), Rm, nu, gate)
    out[0] = upd[0]
    out[1:7] = xp
    out[7:43] = Pp.ravel()
    if upd[0] <= gate:
        out[43:49] = xp + upd[1:7]
        out[49:85] = upd[7:]
    return out


def prepare_kernel() -> None:
    """Load (or compile, the first time on a machine) :func:`joseph_update` with an update of
    each shape perception uses (its one signature): a perception calls it when it is built."""
    joseph_update(np.eye(6), np.eye(3, 6), np.eye(3), np.zeros(3), np.inf)
    joseph_update(np.eye(3), np.ones((2, 3)), np.eye(2), np.zeros(2), np.inf)
    FQ = np.stack((np.eye(6), np.zeros((6, 6))))
    for geo in (np.empty(0), np.zeros(30)):  # a measurement without and with its views
        track_delivery(np.zeros(6), np.eye(6), FQ, geo, np.zeros(3), np.eye(3), 0.04, 0.1, np.inf)
