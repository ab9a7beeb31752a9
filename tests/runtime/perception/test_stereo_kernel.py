"""The compiled triangulation against the numpy formulas it replaced, and independent checks.

The reference below is the former numpy implementation of :mod:`runtime.perception.stereo`
(``np.linalg`` SVD, solve, eigvalsh and inv on the views' ``P``, ``K_inv`` and pinhole methods);
the kernel must agree with it to 1e-9 m (positions, depths) and 1e-9 relative (covariances,
epipolar distances, size ratios) on many random stereo configurations.
"""

import math

import numpy as np
import pytest
from perception_scene import look_rotation
from scipy.spatial.transform import Rotation
from stereo_pair import stereo_pair

from runtime.perception import stereo_kernel as kernel
from runtime.perception.pinhole import CameraView
from runtime.perception.stereo import (
    StereoConfig,
    epipolar_distance,
    linear_triangulation,
    triangulate,
    triangulation_covariance,
)

RADIUS = 0.04


# --- the numpy reference ------------------------------------------------------------------------
def ref_dlt(views, pixels):
    A = np.vstack([np.outer(uv, v.P[2]) - v.P[:2] for v, uv in zip(views, pixels, strict=True)])
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    X = np.linalg.svd(A)[2][-1]
    return np.full(3, np.nan) if abs(X[3]) < 1e-12 else X[:3] / X[3]


def ref_epipolar(a, b, uv_a, uv_b):
    R = b.rotation.T @ a.rotation
    t = b.rotation.T @ (a.position - b.position)
    tx = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    F = b.K_inv.T @ tx @ R @ a.K_inv
    xa, xb = np.append(uv_a, 1.0), np.append(uv_b, 1.0)
    lb, la = F @ xa, F.T @ xb
    return 0.5 * abs(xb @ F @ xa) * (1 / np.hypot(*lb[:2]) + 1 / np.hypot(*la[:2]))


def ref_stack(views, X, r):
    pairs = [v.project_with_jacobian(X, r) for v in views]
    return np.concatenate([h for h, _ in pairs]), np.vstack([J for _, J in pairs])


def ref_covariance(views, X, r, sigma):
    J = ref_stack(views, X, r)[1]
    JtJ = J.T @ J
    eig = np.linalg.eigvalsh(JtJ)
    if not eig[0] > 1e-12 * eig[-1]:
        return np.full((3, 3), np.nan)
    cov = max(sigma, 1e-3) ** 2 * np.linalg.inv(JtJ)
    return 0.5 * (cov + cov.T)


def ref_triangulate(views, pixels, r, sigma, radii, iterations=3):
    X = ref_dlt(views, pixels)
    z = np.concatenate(pixels)
    for _ in range(iterations):
        h, J = ref_stack(views, X, r)
        step = np.linalg.solve(J.T @ J, J.T @ (z - h))
        X = X + step
        if step @ step < 1e-16:
            break
    cams = [v.to_camera(X) for v in views]
    ratios = [
        r * math.sqrt(1 + (v.focal_px / rho) ** 2) / np.linalg.norm(c)
        for v, c, rho in zip(views, cams, radii, strict=True)
        if math.isfinite(rho) and rho > 0
    ]
    ratio = float(np.mean(ratios)) if ratios else math.nan
    return X, ref_covariance(views, X, r, sigma), np.array([c[2] for c in cams]), ratio


# --- random stereo configurations ---------------------------------------------------------------
def random_case(rng):
    """A head turned anywhere, the right camera twisted a few degrees, the ball 0.4–3 m ahead,
    noisy pixels (so that Gauss–Newton has work to do) and blob radii."""
    yaw, pitch = rng.uniform(-math.pi, math.pi), rng.uniform(-0.6, 0.6)
    forward = np.array([math.cos(yaw), math.sin(yaw), -math.tan(pitch)])
    pair = stereo_pair(look_rotation(forward), head_position=rng.uniform(-2, 2, 3))
    left, right = pair["left"], pair["right"]
    twist = Rotation.from_rotvec(rng.uniform(-0.05, 0.05, 3)).as_matrix()
    right = CameraView("right", right.spec, right.rotation @ twist, right.position)
    depth = rng.uniform(0.4, 3.0)
    p = left.position + left.rotation @ np.array([*rng.uniform(-0.4, 0.4, 2) * depth, depth])
    views = [left, right]
    pixels = [v.project(p, RADIUS) + rng.normal(0, 0.5, 2) for v in views]
    radii = [
        v.focal_px * RADIUS / np.linalg.norm(v.to_camera(p)) * rng.uniform(0.8, 1.2) for v in views
    ]
    return views, pixels, radii, p


CASES = [random_case(np.random.default_rng(seed)) for seed in range(300)]


def close(a, b, rel):
    """Equal within ``rel`` of the larger magnitude of b (NaN where b is NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert np.array_equal(np.isnan(a), np.isnan(b))
    scale = max(np.nanmax(np.abs(b), initial=0.0), 1e-300)
    return np.nanmax(np.abs(a - b), initial=0.0) <= rel * scale


def test_the_kernel_agrees_with_the_numpy_formulas_on_random_pairs():
    statuses = set()
    for views, pixels, radii, _ in CASES:
        if min(v.to_camera(ref_dlt(views, pixels))[2] for v in views) <= 0.1:
            continue  # stopped at the DLT point by the behind test: no refinement to compare
        point = triangulate(views, pixels, RADIUS, 0.5, StereoConfig(), radii)
        X, cov, depths, ratio = ref_triangulate(views, pixels, RADIUS, 0.5, radii)
        statuses.add(point.status)
        assert np.abs(point.position - X).max() <= 1e-9
        assert np.abs(point.depths - depths).max() <= 1e-9
        assert close(point.covariance, cov, 1e-9)
        assert point.size_ratio == pytest.approx(ratio, rel=1e-9)
        epi = ref_epipolar(views[0], views[1], *pixels)
        assert point.epipolar_px == pytest.approx(epi, rel=1e-9, abs=1e-9)
    assert "ok" in statuses


def test_dlt_epipolar_and_covariance_alone_agree_with_numpy():
    for views, pixels, _, p in CASES[:100]:
        assert np.abs(linear_triangulation(views, pixels) - ref_dlt(views, pixels)).max() <= 1e-9
        epi = epipolar_distance(views[0], views[1], *pixels)
        assert epi == pytest.approx(ref_epipolar(views[0], views[1], *pixels), rel=1e-9, abs=1e-9)
        cov = triangulation_covariance(views, p, RADIUS, 0.3)
        assert close(cov, ref_covariance(views, p, RADIUS, 0.3), 1e-9)


def test_exact_pixels_reproject_and_the_covariance_is_sigma2_inverse_jtj_by_differences():
    """Independent of the old code: X reprojects onto its pixels, and R = σ²(JᵀJ)⁻¹ with J by
    central differences of the projection."""
    for views, _, _, p in CASES[:60]:
        if min(v.to_camera(p)[2] for v in views) <= 0.3:
            continue
        exact = [v.project(p, RADIUS) for v in views]
        point = triangulate(views, exact, RADIUS, 0.2)
        assert point.ok
        for v, uv in zip(views, exact, strict=True):
            assert np.abs(v.project(point.position, RADIUS) - uv).max() <= 1e-7
        eps = 1e-6
        J = np.column_stack(
            [
                np.concatenate([v.project(p + d, RADIUS) - v.project(p - d, RADIUS) for v in views])
                / (2 * eps)
                for d in np.eye(3) * eps
            ]
        )
        expected = 0.2**2 * np.linalg.inv(J.T @ J)
        got = triangulation_covariance(views, p, RADIUS, 0.2)
        assert close(got, expected, 1e-5)  # finite differences: ~1e-8 relative per entry


def test_parallel_rays_give_a_nan_covariance_and_a_degenerate_point():
    left, right = (stereo_pair()[c] for c in ("left", "right"))
    far = left.position + left.rotation @ np.array([0.0, 0.0, 1e7])  # 10 000 km: no parallax
    assert np.isnan(triangulation_covariance([left, right], far, 0.0, 0.5)).all()
    centre = left.K[:2, 2]  # the optical axis of either camera of the rectified pair
    point = triangulate([left, right], [centre, centre], 0.0, 0.5)  # rays meet at infinity
    assert point.status == "degenerate" and np.isnan(point.position).all()
    assert np.isnan(point.covariance).all() and np.isnan(point.depths).all()


def test_the_size_ratio_skips_unknown_radii_and_needs_radii():
    views, pixels, radii, _ = CASES[0]
    both = triangulate(views, pixels, RADIUS, 0.5, radii_px=radii)
    X, cams = both.position, [v.to_camera(both.position) for v in views]
    one = [
        r * math.sqrt(1 + (v.focal_px / rho) ** 2) / np.linalg.norm(c)
        for v, c, rho, r in zip(views, cams, radii, (RADIUS, RADIUS), strict=True)
    ]
    assert both.size_ratio == pytest.approx(np.mean(one), rel=1e-12)
    first = triangulate(views, pixels, RADIUS, 0.5, radii_px=[radii[0], math.nan])
    assert first.size_ratio == pytest.approx(one[0], rel=1e-12)
    assert math.isnan(triangulate(views, pixels, RADIUS, 0.5, radii_px=[0.0, math.nan]).size_ratio)
    assert math.isnan(triangulate(views, pixels, RADIUS, 0.5).size_ratio)
    assert np.abs(X - triangulate(views, pixels, RADIUS, 0.5).position).max() == 0.0


def test_the_kernel_reports_where_it_stopped():
    views, pixels, radii, _ = CASES[1]
    geo = np.concatenate([v.packed for v in views])
    obs = np.concatenate((*pixels, radii))
    assert kernel.triangulate_core(geo, obs, RADIUS, 0.5, 3, 0.1)[0] == kernel.DONE
    out = kernel.triangulate_core(geo, obs, RADIUS, 0.5, 3, 50.0)
    stage, epi, X, cov, depths = out[0], out[1], out[3:6], out[6:15], out[15:]
    assert stage == kernel.BEHIND_AT_DLT and np.isnan(cov).all()
    assert (depths < 50.0).all() and epi == pytest.approx(ref_epipolar(views[0], views[1], *pixels))
    assert np.abs(X - ref_dlt(views, pixels)).max() <= 1e-9
    kernel.prepare_kernel()  # runs without compiling again
