"""Two-view triangulation of a sphere's centre, with its covariance and consistency tests.

Given the centroid of the ball in each image and each camera's pose at capture time:

1. **Linear triangulation (DLT).** Each view with projection matrix P = K[Rᵀ | −Rᵀc] and pixel
   (u, v) gives two rows u·P₃ − P₁ and v·P₃ − P₂ of A X̃ = 0 (Hartley & Zisserman, *Multiple
   View Geometry*, §12.2); X̃ is the right singular vector of A of smallest singular value. No
   rectification is assumed: any two poses work.
2. **Gauss–Newton on the reprojection error**, with the sphere's image centre as the measurement
   model h_i(X) = K·(X, Y)·Z/(Z² − r²) of the point in camera i (see :mod:`pinhole`): this is the
   maximum-likelihood point for Gaussian pixel noise, and its first-order covariance is

       R = σ² (JᵀJ)⁻¹,   J = ∂h/∂X  (2n, 3),

   with σ the pixel standard deviation. For a rectified pair of focal f and baseline b this is
   the textbook σ_Z = Z²/(f·b)·√2·σ along the depth and Z·σ/f across it.
3. **Tests.** Depth Z > ``min_depth`` in every camera ("behind"); the epipolar distance (the
   right pixel to the epipolar line l = F·ũ_left, F = K⁻ᵀ[t]ₓR K⁻¹, averaged with the converse)
   within ``max_epipolar_px`` + ``epipolar_sigmas``·√2·σ ("epipolar": the two blobs are not the
   same point); when blob radii are given, the distance implied by the blob size (a sphere of
   radius r spans a half-angle asin(r/d), so d ≈ r·√(1 + (f/ρ)²) for an image radius ρ) within a
   factor 1 + ``size_tolerance`` of the triangulated one ("size": a different object, or a blob
   cut by an occluder).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from runtime.perception import small_linalg
from runtime.perception.errors import PerceptionError
from runtime.perception.pinhole import CameraView

__all__ = [
    "STEREO_STATUSES",
    "StereoConfig",
    "StereoPoint",
    "epipolar_distance",
    "linear_triangulation",
    "triangulate",
    "triangulation_covariance",
]

STEREO_STATUSES = ("ok", "behind", "epipolar", "size", "degenerate")


@dataclass(frozen=True)
class StereoConfig:
    """Thresholds of :func:`triangulate` (metres, pixels)."""

    min_depth: float = 0.1  # m
    max_epipolar_px: float = 1.5  # px, allowance for segmentation bias
    epipolar_sigmas: float = 4.0  # plus this many √2·σ of pixel noise
    size_tolerance: float = 0.6  # accepted blob-size distance within ×(1 ± tol)
    iterations: int = 3  # Gauss–Newton steps

    def __post_init__(self) -> None:
        if not (
            self.min_depth > 0.0
            and self.max_epipolar_px > 0.0
            and self.epipolar_sigmas >= 0.0
            and self.size_tolerance > 0.0
            and self.iterations >= 0
        ):
            raise PerceptionError(
                f"stereo: invalid {self!r}; expected min_depth > 0, max_epipolar_px > 0, "
                "epipolar_sigmas ≥ 0, size_tolerance > 0, iterations ≥ 0"
            )


@dataclass(frozen=True)
class StereoPoint:
    """A triangulated sphere centre in the world (m) with its covariance (m²)."""

    status: str  # one of STEREO_STATUSES
    position: np.ndarray  # (3,) m, world
    covariance: np.ndarray  # (3, 3) m²
    depths: np.ndarray  # (n,) m, Z in each camera
    epipolar_px: float
    size_ratio: float  # blob-size distance / triangulated distance (NaN without radii)
    views: tuple[CameraView, ...] = ()  # the views it was triangulated from

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def linear_triangulation(views: Sequence[CameraView], pixels: Sequence[np.ndarray]) -> np.ndarray:
    """DLT point (3,) (world) from n ≥ 2 views and their pixels (2,); NaN if at infinity."""
    A = np.empty((2 * len(views), 4))  # (2n, 4)
    for i, (view, uv) in enumerate(zip(views, pixels, strict=True)):
        P = view.P  # (3, 4)
        A[2 * i : 2 * i + 2] = np.multiply.outer(uv, P[2]) - P[:2]  # rows u·P₃ − P₁, v·P₃ − P₂
    A /= np.sqrt(np.add.reduce(A * A, axis=1, keepdims=True))  # np.linalg.norm's row norms
    X = small_linalg.svd(A)[2][-1]
    if abs(X[3]) < 1e-12:
        return np.full(3, np.nan)
    return X[:3] / X[3]


def epipolar_distance(a: CameraView, b: CameraView, uv_a: np.ndarray, uv_b: np.ndarray) -> float:
    """Symmetric epipolar distance (px) between pixel ``uv_a`` in ``a`` and ``uv_b`` in ``b``."""
    # ndarray.dot: the BLAS products of @ in the same order (the same bits), without matmul's
    # dispatch
    R_ba = b.rotation.T.dot(a.rotation)  # a's optical frame -> b's
    t_ba = b.rotation.T.dot(a.position - b.position)
    t0, t1, t2 = t_ba.tolist()  # [t]ₓ from Python floats: the same values
    tx = np.array([[0.0, -t2, t1], [t2, 0.0, -t0], [-t1, t0, 0.0]])
    F = b.K_inv.T.dot(tx).dot(R_ba).dot(a.K_inv)  # (3, 3)
    (ua, va), (ub, vb) = uv_a[:2], uv_b[:2]
    xa, xb = np.array((ua, va, 1.0)), np.array((ub, vb, 1.0))
    line_b, line_a = F.dot(xa), F.T.dot(xb)
    e = float(xb.dot(F).dot(xa))
    (lb0, lb1, _), (la0, la1, _) = line_b.tolist(), line_a.tolist()  # the same values
    return 0.5 * abs(e) * (1.0 / math.hypot(lb0, lb1) + 1.0 / math.hypot(la0, la1))


def triangulate(
    views: Sequence[CameraView],
    pixels: Sequence[np.ndarray],
    radius: float,
    sigma_px: float,
    config: StereoConfig = StereoConfig(),
    radii_px: Sequence[float] | None = None,
) -> StereoPoint:
    """The sphere centre seen at ``pixels`` (each (2,), px) in ``views``, with its covariance.

    ``radius`` (m) is the sphere's, ``sigma_px`` the standard deviation of each pixel coordinate,
    ``radii_px`` the blobs' equivalent radii for the size test (optional).
    """
    if len(views) < 2 or len(views) != len(pixels):
        raise PerceptionError(
            f"triangulate: need ≥ 2 views with one pixel each, got "
            f"{len(views)} views and {len(pixels)} pixels"
        )
    sigma = max(float(sigma_px), 1e-3)
    X = linear_triangulation(views, pixels)
    if not _finite(X):
        return StereoPoint(
            "degenerate",
            np.full(3, np.nan),
            np.full((3, 3), np.nan),
            np.full(len(views), np.nan),
            math.nan,
            math.nan,
            tuple(views),
        )
    depths = np.array([v.to_camera(X)[2] for v in views])
    epi = epipolar_distance(views[0], views[1], pixels[0], pixels[1])
    near = max(config.min_depth, radius)
    if _any_at_most(depths, near):
        return StereoPoint(
            "behind", X, np.full((3, 3), np.nan), depths, epi, math.nan, tuple(views)
        )
    z = np.concatenate(pixels)  # (2n,)
    for _ in range(config.iterations):
        h, J = _stack(views, X, radius)  # (2n,), (2n, 3)
        step = small_linalg.solve(J.T @ J, J.T.dot(z - h))  # (JᵀJ keeps @: dot would take syrk)
        X = X + step
        if float(step @ step) < 1e-16:  # converged to 10 nm
            break
    cov = triangulation_covariance(views, X, radius, sigma)
    if not _finite(cov):
        return StereoPoint("degenerate", X, cov, depths, epi, math.nan, tuple(views))
    cams = [v.to_camera(X) for v in views]  # (3,) each: X in each optical frame
    depths = np.array([c[2] for c in cams])
    ratio = _size_ratio(views, cams, radius, radii_px)
    status = "ok"
    if _any_at_most(depths, near):
        status = "behind"
    elif epi > config.max_epipolar_px + config.epipolar_sigmas * math.sqrt(2.0) * sigma:
        status = "epipolar"
    elif math.isfinite(ratio) and not (
        1.0 / (1.0 + config.size_tolerance) <= ratio <= 1.0 + config.size_tolerance
    ):
        status = "size"
    return StereoPoint(status, X, cov, depths, epi, ratio, tuple(views))


def triangulation_covariance(
    views: Sequence[CameraView], X: np.ndarray, radius: float, sigma_px: float
) -> np.ndarray:
    """σ²(JᵀJ)⁻¹ (3, 3), J (2n, 3) the projection Jacobians at the world point X (3,).

    NaN when the views do not constrain X (parallel rays). The track evaluates this at its
    *predicted* position rather than at the noisy triangulated one: R grows as Z⁴, so weighting
    each frame by R at its own (noisy) depth would favour the frames that came out too close.
    """
    J = _stack(views, X, radius)[1]  # (2n, 3)
    JtJ = J.T @ J
    eig = small_linalg.eigvalsh(JtJ)
    if not eig[0] > 1e-12 * eig[-1]:  # rays (nearly) parallel: depth unobservable
        return np.full((3, 3), np.nan)
    cov = max(float(sigma_px), 1e-3) ** 2 * small_linalg.inv(JtJ)
    return 0.5 * (cov + cov.T)


def _stack(
    views: Sequence[CameraView], X: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Predicted pixels (2n,) and their Jacobian (2n, 3) at the world point X."""
    h, J = np.empty(2 * len(views)), np.empty((2 * len(views), 3))
    for i, v in enumerate(views):
        v.project_with_jacobian_into(X, radius, h, J, 2 * i)
    return h, J


def _size_ratio(
    views: Sequence[CameraView],
    cams: Sequence[np.ndarray],
    radius: float,
    radii_px: Sequence[float] | None,
) -> float:
    """Mean over views of (distance from blob size) / (triangulated distance ‖X_cam‖, ``cams``
    the point in each view's optical frame (3,)); NaN if unknown."""
    if radii_px is None or radius <= 0.0:
        return math.nan
    ratios = [
        radius * math.sqrt(1.0 + (v.focal_px / rho) ** 2) / _norm(c)
        for v, c, rho in zip(views, cams, radii_px, strict=True)
        if math.isfinite(rho) and rho > 0.0
    ]
    if len(ratios) == 2:  # a stereo pair: np.mean's (a + b) / 2, without its array
        return (ratios[0] + ratios[1]) / 2
    return float(np.mean(ratios)) if ratios else math.nan


def _norm(x: np.ndarray) -> float:
    """‖x‖ of a vector (n,): √(x·x), what ``np.linalg.norm`` computes for it (the same bits)."""
    return math.sqrt(float(x @ x))


def _finite(a: np.ndarray) -> bool:
    """``np.isfinite(a).all()``, on Python floats (a (3,) point or a (3, 3) covariance)."""
    return all(map(math.isfinite, a.ravel().tolist()))


def _any_at_most(values: np.ndarray, bound: float) -> bool:
    """``(values <= bound).any()`` on Python floats (NaN compares false either way)."""
    return any(v <= bound for v in values.tolist())
