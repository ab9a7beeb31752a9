"""The numeric core of :func:`runtime.perception.stereo.triangulate`, compiled (numba).

Every view comes packed as 15 floats (:attr:`CameraView.packed`): its rotation R (3, 3)
(optical frame -> world, row-major), its optical centre c (3,) (m, world) and its intrinsics
f, cx, cy (px). From them, in one call (:func:`triangulate_core`):

1. **DLT.** P = K[Rᵀ | −Rᵀc] (3, 4); each view gives the rows u·P₃ − P₁, v·P₃ − P₂ of A (2n, 4),
   each normalised to unit length; X̃ is the right singular vector of A of smallest singular
   value, the eigenvector of AᵀA (4, 4) of the smallest eigenvalue (LAPACK ``syevd``, as
   ``numpy.linalg.eigh``), X = X̃[:3]/X̃[3] (none if |X̃[3]| < 1e-12).
2. **Depths** Z_i = (Rᵢᵀ(X − cᵢ))₃ (m) at the DLT point; the caller's ``near`` stops there.
3. **Gauss–Newton**, ``iterations`` steps of JᵀJ·δ = Jᵀ(z − h), X += δ, stopping once
   δ·δ < 1e-16 m², with the sphere-centre image h_i(X) = (cx + a·X_c, cy + a·Y_c), a = f·Z_c/D,
   D = Z_c² − r², and its Jacobian f·[[a', 0, c·X_c], [0, a', c·Y_c]]·Rᵀ, a' = Z_c/D,
   c = −(Z_c² + r²)/D² (:mod:`runtime.perception.pinhole`); the 3×3 systems by LAPACK ``gesv``
   (``numpy.linalg.solve``).
4. **Covariance** σ²(JᵀJ)⁻¹ = σ² V diag(1/λ) Vᵀ at the final point from JᵀJ's eigen-decomposition
   (LAPACK ``syevd``, as ``numpy.linalg.eigh``), NaN when λ_min ≤ 1e-12·λ_max (rays nearly
   parallel): :func:`covariance_core`. The DLT and the covariance share that one routine: a
   frame's code runs cold (3 control ticks in 20), where each distinct LAPACK path costs tens of
   µs more than its arithmetic.
5. **Epipolar distance** (px) between the first two views: F = K_b⁻ᵀ[t]ₓR K_a⁻¹ with
   R = R_bᵀR_a, t = R_bᵀ(c_a − c_b); ½|x̃_bᵀFx̃_a|·(1/‖(Fx̃_a)₁,₂‖ + 1/‖(Fᵀx̃_b)₁,₂‖).
6. **Size ratio**: the mean over views with a finite blob radius ρ > 0 of r·√(1 + (f/ρ)²)/‖X_c‖
   (NaN without any, or when r ≤ 0).

These are the formulas of :mod:`runtime.perception.stereo`'s former numpy implementation; the
compiled arithmetic (fused, reordered, another LAPACK path) agrees with it to ~1e-12, not bit for
bit (tests/runtime/perception/test_stereo_kernel.py keeps the numpy formulas as the reference).

The first call compiles (some seconds); numba keeps it in ``__pycache__`` (``cache=True``), and
:func:`prepare_kernel` loads it when a perception is built, so that no tick compiles. The kernels
release the GIL (``nogil``): a camera perception's vision thread triangulates beside the control
loop. ``error_model="numpy"``: a division by zero gives ±inf/NaN as in numpy, no exception.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "BEHIND_AT_DLT",
    "DLT_AT_INFINITY",
    "DONE",
    "PACKED",
    "SINGULAR",
    "UNOBSERVABLE",
    "covariance_core",
    "epipolar_core",
    "prepare_kernel",
    "triangulate_core",
]

PACKED = 15  # floats per view: R (9, row-major), c (3), f, cx, cy
# how far triangulate_core went (its first result)
DLT_AT_INFINITY, BEHIND_AT_DLT, SINGULAR, UNOBSERVABLE, DONE = 0, 1, 2, 3, 4


@njit(cache=True, error_model="numpy", nogil=True)
def _to_camera(
    geo: np.ndarray, i: int, X: np.ndarray
) -> tuple[float, float, float]:  # pragma: no cover
    """Rᵢᵀ(X − cᵢ) of view i (m, optical frame)."""
    o = PACKED * i
    d0, d1, d2 = X[0] - geo[o + 9], X[1] - geo[o + 10], X[2] - geo[o + 11]
    return (
        geo[o] * d0 + geo[o + 3] * d1 + geo[o + 6] * d2,
        geo[o + 1] * d0 + geo[o + 4] * d1 + geo[o + 7] * d2,
        geo[o + 2] * d0 + geo[o + 5] * d1 + geo[o + 8] * d2,
    )


@njit(cache=True, error_model="numpy", nogil=True)
def dlt_core(geo: np.ndarray, z: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """The DLT point (3,) of n views ``geo`` (15n,) and pixels ``z`` (2n,); NaN at infinity or
    for a non-finite A."""
    n = geo.size // PACKED
    A = np.empty((2 * n, 4))  # (2n, 4)
    for i in range(n):
        o = PACKED * i
        f, cx, cy = geo[o + 12], geo[o + 13], geo[o + 14]
        P = np.empty((3, 4))  # K [Rᵀ | −Rᵀc]
        for k in range(3):
            rk0, rk1, rk2 = geo[o + k], geo[o + 3 + k], geo[o + 6 + k]  # row k of Rᵀ
            t = -(rk0 * geo[o + 9] + rk1 * geo[o + 10] + rk2 * geo[o + 11])
            P[k, 0], P[k, 1], P[k, 2], P[k, 3] = rk0, rk1, rk2, t
        for j in range(4):
            P[0, j] = f * P[0, j] + cx * P[2, j]
            P[1, j] = f * P[1, j] + cy * P[2, j]
        for r in range(2):
            s = 0.0
            for j in range(4):
                A[2 * i + r, j] = z[2 * i + r] * P[2, j] - P[r, j]
                s += A[2 * i + r, j] ** 2
            s = math.sqrt(s)
            for j in range(4):
                A[2 * i + r, j] /= s
    X = np.full(3, np.nan)
    if not np.isfinite(A).all():
        return X
    # the eigenvector of AᵀA of the smallest eigenvalue σ²: the routine of the covariance (the
    # squared condition costs digits only Gauss–Newton's first step needs, and it refines them)
    Xh = np.ascontiguousarray(np.linalg.eigh(np.dot(A.T, A))[1][:, 0])  # (4,)
    if abs(Xh[3]) < 1e-12:
        return X
    X[0], X[1], X[2] = Xh[0] / Xh[3], Xh[1] / Xh[3], Xh[2] / Xh[3]
    return X


@njit(cache=True, error_model="numpy", nogil=True)
def _normal_equations(
    geo: np.ndarray, X: np.ndarray, radius: float, z: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """JᵀJ (3, 3) and Jᵀ(z − h) (3,) of the stacked sphere-centre projections at X."""
    n = geo.size // PACKED
    JtJ, Jtr = np.zeros((3, 3)), np.zeros(3)
    r2 = radius * radius
    for i in range(n):
        o = PACKED * i
        Xc, Yc, Zc = _to_camera(geo, i, X)
        f, cx, cy = geo[o + 12], geo[o + 13], geo[o + 14]
        D = Zc * Zc - r2
        a, c = f * Zc / D, -f * (Zc * Zc + r2) / (D * D)
        res0, res1 = z[2 * i] - (cx + a * Xc), z[2 * i + 1] - (cy + a * Yc)
        # rows of ∂(u, v)/∂p_cam · Rᵀ: (a, 0, cX)·Rᵀ and (0, a, cY)·Rᵀ, Rᵀ[k, j] = R[j, k]
        for k in range(3):
            u_k = a * geo[o + 3 * k] + c * Xc * geo[o + 3 * k + 2]
            v_k = a * geo[o + 3 * k + 1] + c * Yc * geo[o + 3 * k + 2]
            Jtr[k] += u_k * res0 + v_k * res1
            for j in range(3):
                u_j = a * geo[o + 3 * j] + c * Xc * geo[o + 3 * j + 2]
                v_j = a * geo[o + 3 * j + 1] + c * Yc * geo[o + 3 * j + 2]
                JtJ[k, j] += u_k * u_j + v_k * v_j
    return JtJ, Jtr


@njit(cache=True, error_model="numpy", nogil=True)
def _solve(A: np.ndarray, b: np.ndarray) -> tuple[bool, np.ndarray]:  # pragma: no cover
    """(True, A⁻¹b) by LAPACK ``gesv``, or (False, b) when A is singular."""
    try:
        return True, np.linalg.solve(A, b)
    except Exception:  # numba's LinAlgError: "Matrix is singular to machine precision."
        return False, b


@njit(cache=True, error_model="numpy", nogil=True)
def covariance_core(
    geo: np.ndarray, X: np.ndarray, radius: float, sigma_px: float
) -> np.ndarray:  # pragma: no cover - compiled
    """σ²(JᵀJ)⁻¹ (3, 3) at the world point X (3,), σ = max(σ_px, 1e-3), symmetric by
    construction; NaN when the views do not constrain X (λ_min ≤ 1e-12·λ_max, a non-finite
    JᵀJ)."""
    JtJ = _normal_equations(geo, X, radius, np.zeros(2 * (geo.size // PACKED)))[0]
    cov = np.full((3, 3), np.nan)
    if not np.isfinite(JtJ).all():
        return cov
    eig, V = np.linalg.eigh(JtJ)  # ascending (LAPACK syevd), JᵀJ = V diag(λ) Vᵀ
    if not eig[0] > 1e-12 * eig[2]:  # rays (nearly) parallel: depth unobservable
        return cov
    # (JᵀJ)⁻¹ = V diag(1/λ) Vᵀ from the decomposition the test needed (no second routine)
    s2 = max(sigma_px, 1e-3) ** 2
    for k in range(3):
        for j in range(3):
            cov[k, j] = s2 * (
                V[k, 0] * V[j, 0] / eig[0] + V[k, 1] * V[j, 1] / eig[1] + V[k, 2] * V[j, 2] / eig[2]
            )
    return cov


@njit(cache=True, error_model="numpy", nogil=True)
def epipolar_core(geo: np.ndarray, z: np.ndarray) -> float:  # pragma: no cover - compiled
    """Symmetric epipolar distance (px) of pixels z[0:2] in view 0 and z[2:4] in view 1."""
    t0, t1, t2 = _to_camera(geo, 1, geo[9:12])  # t = R_bᵀ(c_a − c_b)
    tx = ((0.0, -t2, t1), (t2, 0.0, -t0), (-t1, t0, 0.0))
    E = np.zeros((3, 3))  # [t]ₓ R_bᵀ R_a
    for i in range(3):
        for j in range(3):
            for m in range(3):
                rbm_ra = 0.0  # (R_bᵀR_a)[m, j] = Σ_l R_b[l, m] R_a[l, j]
                for ell in range(3):
                    rbm_ra += geo[15 + 3 * ell + m] * geo[3 * ell + j]
                E[i, j] += tx[i][m] * rbm_ra
    # normalised rays x = K⁻¹ũ, K⁻¹ũ = ((u − cx)/f, (v − cy)/f, 1); F = K_b⁻ᵀ E K_a⁻¹
    fa, fb = geo[12], geo[27]
    xa = ((z[0] - geo[13]) / fa, (z[1] - geo[14]) / fa, 1.0)
    xb = ((z[2] - geo[28]) / fb, (z[3] - geo[29]) / fb, 1.0)
    ea = np.zeros(3)  # E x_a: b's epipolar line in normalised coordinates
    eb = np.zeros(3)  # Eᵀ x_b
    for i in range(3):
        for j in range(3):
            ea[i] += E[i, j] * xa[j]
            eb[j] += E[i, j] * xb[i]
    e = xb[0] * ea[0] + xb[1] * ea[1] + xb[2] * ea[2]  # x̃_bᵀ F x̃_a = x_bᵀ E x_a
    # the pixel lines F x̃_a = K_b⁻ᵀ E x_a, Fᵀ x̃_b = K_a⁻ᵀ Eᵀ x_b: their first two entries
    # are (E x_a)₁,₂ / f_b and (Eᵀ x_b)₁,₂ / f_a
    norm_b = math.hypot(ea[0] / fb, ea[1] / fb)
    norm_a = math.hypot(eb[0] / fa, eb[1] / fa)
    return 0.5 * abs(e) * (1.0 / norm_b + 1.0 / norm_a)


@njit(cache=True, error_model="numpy", nogil=True)
def _result(
    stage: int, X: np.ndarray, cov: np.ndarray, depths: np.ndarray, epi: float, ratio: float
) -> np.ndarray:  # pragma: no cover - compiled
    """The results in one array (15 + n,) (one array to box: the caller slices it)."""
    n = depths.size
    out = np.empty(15 + n)
    out[0], out[1], out[2] = stage, epi, ratio
    out[3:6] = X
    out[6:15] = cov.ravel()
    out[15:] = depths
    return out


@njit(cache=True, error_model="numpy", nogil=True)
def triangulate_core(
    geo: np.ndarray,  # (15n,) the packed views
    obs: np.ndarray,  # (3n,) the pixels stacked (2n, px), then the blob radii (n, px; NaN unknown)
    radius: float,  # m
    sigma_px: float,
    iterations: int,
    near: float,  # m: a depth at most this at the DLT point stops there
) -> np.ndarray:  # pragma: no cover - compiled
    """(stage, epipolar px, size ratio, X (3,), covariance (9,) row-major, depths (n,)) in one
    array (15 + n,), stage one of DLT_AT_INFINITY (nothing else set), BEHIND_AT_DLT (X, depths,
    epipolar at the DLT point), SINGULAR (a Gauss–Newton JᵀJ), UNOBSERVABLE (X refined,
    covariance NaN) or DONE."""
    n = geo.size // PACKED
    z, radii_px = obs[: 2 * n], obs[2 * n :]
    depths = np.full(n, np.nan)
    cov = np.full((3, 3), np.nan)
    X = dlt_core(geo, z)
    if not (math.isfinite(X[0]) and math.isfinite(X[1]) and math.isfinite(X[2])):
        return _result(DLT_AT_INFINITY, X, cov, depths, math.nan, math.nan)
    behind = False
    for i in range(n):
        depths[i] = _to_camera(geo, i, X)[2]
        behind = behind or depths[i] <= near
    epi = epipolar_core(geo, z)
    if behind:
        return _result(BEHIND_AT_DLT, X, cov, depths, epi, math.nan)
    for _ in range(iterations):
        JtJ, Jtr = _normal_equations(geo, X, radius, z)
        solved, step = _solve(JtJ, Jtr)
        if not solved:
            return _result(SINGULAR, X, cov, depths, epi, math.nan)
        X = X + step
        if step[0] ** 2 + step[1] ** 2 + step[2] ** 2 < 1e-16:  # converged to 10 nm
            break
    cov = covariance_core(geo, X, radius, sigma_px)
    if not np.isfinite(cov).all():
        return _result(UNOBSERVABLE, X, cov, depths, epi, math.nan)
    total, count = 0.0, 0
    for i in range(n):
        Xc, Yc, Zc = _to_camera(geo, i, X)
        depths[i] = Zc
        rho = radii_px[i]
        if radius > 0.0 and math.isfinite(rho) and rho > 0.0:
            f = geo[PACKED * i + 12]
            total += (
                radius * math.sqrt(1.0 + (f / rho) ** 2) / math.sqrt(Xc * Xc + Yc * Yc + Zc * Zc)
            )
            count += 1
    ratio = total / count if count else math.nan
    return _result(DONE, X, cov, depths, epi, ratio)


def prepare_kernel() -> None:
    """Load (or compile, the first time on a machine) the kernels with a triangulation of a
    rectified pair: a perception calls it when it is built, so that no tick compiles."""
    eye = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    geo = np.array(
        [*eye, 0.0, 0.0, 0.0, 300.0, 160.0, 120.0, *eye, 0.1, 0.0, 0.0, 300.0, 160.0, 120.0]
    )
    obs = np.array([160.0, 120.0, 140.0, 120.0, np.nan, np.nan])
    triangulate_core(geo, obs, 0.04, 0.1, 3, 0.1)
