"""The oracle's detection, compiled (numba): a sphere's sighting in every view in one call.

For each view packed as in :mod:`runtime.perception.stereo_kernel` (R, c, f, cx, cy; the image
is w = 2·cx by h = 2·cy pixels, as :func:`runtime.perception.pinhole.intrinsics` centres it),
the arithmetic of :meth:`runtime.perception.pinhole.CameraView.sighting`, in the same order:
the centre in the optical frame (X, Y, Z) = Rᵀ(p − c) (m); "behind" when Z ≤ r + 1 cm; the
sphere image's centre u = f·X·s + cx, v = f·Y·s + cy with s = Z/(Z² − r²) (px); "outside" when
it is off the image; else its radial half-extent ρ = f·(tan(θ + α) − tan(θ − α))/2 (px),
α = asin(r/‖p_c‖), θ = atan2(√(X² + Y²), Z), and "partial" when the image, widened by
``margin_px``, crosses the border, "visible" otherwise.

The oracle sees the true position of an object in both cameras every frame: one compiled call
instead of a dozen numpy and math calls per view (the products of Rᵀ(p − c) are summed in
another order than numpy's, so the pixels agree to ~1e-12 px, not bit for bit:
tests/runtime/perception/test_sighting_kernel.py). The first call compiles (seconds), then
numba loads it from ``__pycache__``; :func:`prepare_kernel` does so when an oracle is built.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from runtime.perception import pinhole
from runtime.perception.stereo_kernel import PACKED, _to_camera

__all__ = ["BEHIND", "OUTSIDE", "PARTIAL", "SIGHTING_STATUSES", "VISIBLE", "sighting_core"]

VISIBLE, BEHIND, OUTSIDE, PARTIAL = 0, 1, 2, 3
SIGHTING_STATUSES = ("visible", "behind", "outside", "partial")  # by code


# pinhole's own function (plain math on floats), compiled: one formula for both paths
_image_radius = njit(cache=True, error_model="numpy", nogil=True)(pinhole._image_radius)


@njit(cache=True, error_model="numpy", nogil=True)
def sighting_core(
    geo: np.ndarray, p: np.ndarray, radius: float, margin_px: float
) -> np.ndarray:  # pragma: no cover - compiled
    """(status code, u, v, ρ) of the sphere at world ``p`` (3,) (radius m) in each view of
    ``geo`` (15n,), one after the other (4n,): u, v NaN when "behind", ρ NaN unless
    "partial" or "visible" (:meth:`CameraView.sighting`'s values)."""
    n = geo.size // PACKED
    out = np.full(4 * n, np.nan)
    for i in range(n):
        o = PACKED * i
        xc, yc, zc = _to_camera(geo, i, p)
        if zc <= radius + 0.01:
            out[4 * i] = BEHIND
            continue
        s = zc / (zc * zc - radius * radius)
        f, cx, cy = geo[o + 12], geo[o + 13], geo[o + 14]
        u, v = f * (xc * s) + cx, f * (yc * s) + cy
        w, h = 2.0 * cx, 2.0 * cy
        out[4 * i + 1], out[4 * i + 2] = u, v
        if not (0.0 <= u < w and 0.0 <= v < h):
            out[4 * i] = OUTSIDE
            continue
        rho_image = f * _image_radius(math.sqrt(xc * xc + yc * yc + zc * zc), xc, yc, zc, radius)
        rho = rho_image + margin_px
        inside = rho <= u <= w - rho and rho <= v <= h - rho
        out[4 * i] = VISIBLE if inside else PARTIAL
        out[4 * i + 3] = rho_image
    return out


def prepare_kernel() -> None:
    """Load (or compile, the first time on a machine) :func:`sighting_core`, with the one
    signature the oracle uses (C-contiguous writable float64 arrays)."""
    eye = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    geo = np.array([*eye, 0.0, 0.0, 0.0, 300.0, 160.0, 120.0])
    sighting_core(geo, np.array([0.0, 0.0, 1.5]), 0.04, 1.0)
