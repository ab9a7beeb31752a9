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

The arithmetic runs compiled, in one call (:mod:`runtime.perception.stereo_kernel`); this module
packs its arguments, names the errors and applies the status rules above.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from runtime.perception import stereo_kernel as kernel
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
    return kernel.dlt_core(_packed(views), _stacked(pixels))


def epipolar_distance(a: CameraView, b: CameraView, uv_a: np.ndarray, uv_b: np.ndarray) -> float:
    """Symmetric epipolar distance (px) between pixel ``uv_a`` in ``a`` and ``uv_b`` in ``b``."""
    return kernel.epipolar_core(_packed((a, b)), _stacked((uv_a[:2], uv_b[:2])))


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
    near = float(max(config.min_depth, radius))
    unknown = np.full(len(views), np.nan) if radii_px is None else radii_px
    obs = np.concatenate((*pixels, unknown))  # (3n,) float64 (the NaN or radii upcast ints)
    if obs.size != 3 * len(views):
        raise PerceptionError(
            f"triangulate: expected a (2,) pixel and a blob radius per view ({len(views)} views), "
            f"got pixels of sizes {[np.size(p) for p in pixels]} and radii {radii_px!r}"
        )
    out = kernel.triangulate_core(
        _packed(views), obs, float(radius), sigma, config.iterations, near
    )
    head, epi, ratio, *_ = values = out.tolist()
    stage = int(head)
    X, cov, depths = out[3:6], out[6:15].reshape(3, 3), out[15:]
    status = _STAGE_STATUS.get(stage)
    if stage == kernel.SINGULAR:
        raise np.linalg.LinAlgError("Singular matrix")  # a Gauss–Newton step's JᵀJ
    if status is None:  # DONE: the tests on the refined point
        status = "ok"
        if any(v <= near for v in values[15:]):  # (depths <= near).any(); NaN compares false
            status = "behind"
        elif epi > config.max_epipolar_px + config.epipolar_sigmas * math.sqrt(2.0) * sigma:
            status = "epipolar"
        elif math.isfinite(ratio) and not (
            1.0 / (1.0 + config.size_tolerance) <= ratio <= 1.0 + config.size_tolerance
        ):
            status = "size"
    return StereoPoint(status, X, cov, depths, epi, ratio, tuple(views))


# the statuses of the stages where the kernel stopped early (DONE: decided above)
_STAGE_STATUS = {
    kernel.DLT_AT_INFINITY: "degenerate",  # X̃ at infinity: everything NaN
    kernel.BEHIND_AT_DLT: "behind",  # the DLT point, before Gauss–Newton
    kernel.UNOBSERVABLE: "degenerate",  # parallel rays: covariance NaN
}


def triangulation_covariance(
    views: Sequence[CameraView], X: np.ndarray, radius: float, sigma_px: float
) -> np.ndarray:
    """σ²(JᵀJ)⁻¹ (3, 3), J (2n, 3) the projection Jacobians at the world point X (3,).

    NaN when the views do not constrain X (parallel rays). The track evaluates this at its
    *predicted* position rather than at the noisy triangulated one: R grows as Z⁴, so weighting
    each frame by R at its own (noisy) depth would favour the frames that came out too close.
    """
    X = np.ascontiguousarray(X, dtype=float)
    return kernel.covariance_core(_packed(views), X, float(radius), float(sigma_px))


def _packed(views: Sequence[CameraView]) -> np.ndarray:
    """The views' :attr:`CameraView.packed` rows, one after the other (15n,)."""
    return np.concatenate([v.packed for v in views])


def _stacked(pixels: Sequence[np.ndarray]) -> np.ndarray:
    """The pixels (2,) one after the other (2n,), float64."""
    return np.concatenate(pixels).astype(float, copy=False)
