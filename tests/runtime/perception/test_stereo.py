"""Two-view triangulation: exactness, covariance, rejections, and accuracy on renders."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from perception_scene import look_rotation
from scipy.spatial.transform import Rotation
from stereo_pair import stereo_pair

from runtime.perception.errors import PerceptionError
from runtime.perception.pinhole import CameraView
from runtime.perception.segmentation import SegmentationConfig, segment, to_hsv
from runtime.perception.stereo import (
    StereoConfig,
    epipolar_distance,
    linear_triangulation,
    triangulate,
)

BASELINE = 0.144


def _pair(head_rotation=None):
    views = stereo_pair(head_rotation)
    return [views["left"], views["right"]]


def test_the_pair_has_the_profiles_baseline_along_optical_x():
    left, right = _pair()
    assert left.to_camera(right.position) == pytest.approx([BASELINE, 0.0, 0.0])


@settings(max_examples=40, deadline=None)
@given(
    st.floats(-0.4, 0.4),
    st.floats(-0.3, 0.3),
    st.floats(0.4, 3.0),
    st.tuples(*[st.floats(-0.05, 0.05)] * 3),
)
def test_exact_pixels_give_the_point_back_from_unrectified_poses(x, y, z, tilt):
    """Any two poses: the right camera is turned a few degrees relative to the left one."""
    left, right = _pair(look_rotation(np.array([1.0, 0.2, -0.3])))
    twist = Rotation.from_rotvec(tilt).as_matrix()
    right = CameraView("right", right.spec, right.rotation @ twist, right.position)
    p = left.position + left.rotation @ np.array([x * z, y * z, z])
    if right.to_camera(p)[2] < 0.3:
        return
    pixels = [left.project(p, 0.04), right.project(p, 0.04)]  # centres of the sphere's images
    point = triangulate([left, right], pixels, 0.04, 0.1)
    assert point.ok
    assert point.position == pytest.approx(p, abs=1e-9)
    points = [left.project(p), right.project(p)]  # projections of the centre
    assert linear_triangulation([left, right], points) == pytest.approx(p, abs=1e-9)
    assert epipolar_distance(left, right, *points) < 1e-6


def test_covariance_matches_monte_carlo_and_the_depth_law():
    """σ_Z = Z²/(f·b)·√2·σ for a rectified pair, and R predicts the scatter of noisy pixels."""
    left, right = _pair()
    Z, sigma, rng = 1.6, 0.5, np.random.default_rng(1)
    p = left.position + left.rotation @ np.array([0.1, 0.05, Z])
    clean = [left.project(p, 0.04), right.project(p, 0.04)]
    cov = triangulate([left, right], clean, 0.04, sigma).covariance
    depth = left.rotation[:, 2]
    sigma_z = math.sqrt(depth @ cov @ depth)
    assert sigma_z == pytest.approx(
        Z**2 / (left.focal_px * BASELINE) * math.sqrt(2) * sigma, rel=0.05
    )
    samples = np.array(
        [
            triangulate(
                [left, right], [u + rng.normal(0, sigma, 2) for u in clean], 0.04, sigma
            ).position
            for _ in range(600)
        ]
    )
    scatter = np.cov(samples.T)
    assert np.sqrt(depth @ scatter @ depth) == pytest.approx(sigma_z, rel=0.15)
    lateral = left.rotation[:, 0]
    assert np.sqrt(lateral @ scatter @ lateral) == pytest.approx(
        math.sqrt(lateral @ cov @ lateral), rel=0.15
    )


def test_inconsistent_pairs_are_rejected():
    left, right = _pair()
    p = left.position + left.rotation @ np.array([0.0, 0.0, 1.5])
    uv_l, uv_r = left.project(p, 0.04), right.project(p, 0.04)
    assert epipolar_distance(left, right, uv_l, uv_r) < 1e-6
    off = uv_r + np.array([0.0, 8.0])  # 8 px off the epipolar line
    assert epipolar_distance(left, right, uv_l, off) == pytest.approx(8.0, rel=0.05)
    assert triangulate([left, right], [uv_l, off], 0.04, 0.2).status == "epipolar"
    crossed = uv_r + np.array([60.0, 0.0])  # rays meet behind the cameras
    assert triangulate([left, right], [uv_l, crossed], 0.04, 0.2).status == "behind"
    rho = left.focal_px * 0.04 / 1.5
    ok = triangulate([left, right], [uv_l, uv_r], 0.04, 0.2, radii_px=[rho, rho])
    assert ok.ok and ok.size_ratio == pytest.approx(1.0, abs=0.01)
    big = triangulate([left, right], [uv_l, uv_r], 0.04, 0.2, radii_px=[3 * rho, 3 * rho])
    assert big.status == "size"  # a blob three times too big is another object


def test_arguments_are_checked():
    left, _ = _pair()
    with pytest.raises(PerceptionError, match="need ≥ 2 views"):
        triangulate([left], [np.zeros(2)], 0.04, 0.1)
    with pytest.raises(PerceptionError, match="a blob radius per view"):
        triangulate([left, left], [np.zeros(2), np.zeros(3)], 0.04, 0.1)
    with pytest.raises(PerceptionError, match="a blob radius per view"):
        triangulate([left, left], [np.zeros(2), np.zeros(2)], 0.04, 0.1, radii_px=[1.0])
    with pytest.raises(PerceptionError, match="min_depth"):
        StereoConfig(min_depth=0.0)


def test_rendered_pairs_triangulate_within_a_centimetre(red_scene):
    """30 placements at 1–2 m from a tilted, turned head: median < 5 mm, 90 % < 1 cm, all < 2 cm
    (at 2 m one pixel of disparity is 11 cm of depth: 1 cm needs 0.09 px)."""
    rng = np.random.default_rng(5)
    cfg, errors = SegmentationConfig(), []
    for _ in range(30):
        yaw, pitch = rng.uniform(-0.5, 0.5), rng.uniform(0.1, 0.45)
        forward = np.array([math.cos(yaw), math.sin(yaw), -math.tan(pitch)])
        red_scene.set_head(np.array([0.0, 0.0, 1.35]), look_rotation(forward))
        left = red_scene.render()["left"]
        xy = left.normalized_of_pixel(rng.uniform([50, 40], [270, 200]))
        ray = left.rotation @ np.array([xy[0], xy[1], 1.0])
        p = left.position + rng.uniform(1.0, 2.0) * ray / np.linalg.norm(ray)
        red_scene.set_ball("ball", p)
        views = red_scene.render()
        dets = [segment(to_hsv(views[c].image), 0.0, cfg) for c in ("left", "right")]
        assert all(d.ok for d in dets), dets
        point = triangulate(
            [views["left"], views["right"]],
            [d.pixel for d in dets],
            0.04,
            0.12,
            radii_px=[d.radius_px for d in dets],
        )
        assert point.ok, point.status
        errors.append(np.linalg.norm(point.position - p))
    errors = np.array(errors)
    assert np.median(errors) < 0.005
    assert np.percentile(errors, 90) < 0.01
    assert errors.max() < 0.02


def test_packed_is_the_view_for_the_kernel():
    left = stereo_pair()["left"]
    f, cx, cy = left.focal_px, left.K[0, 2], left.K[1, 2]
    expected = np.concatenate((left.rotation.ravel(), left.position, [f, cx, cy]))
    assert left.packed.tobytes() == expected.tobytes()


def test_project_with_jacobian_into_writes_the_rows_of_a_stack():
    views = stereo_pair()
    X = np.array([1.4, -0.1, 1.2])
    h, J = np.full(4, np.nan), np.full((4, 3), np.nan)
    for i, v in enumerate((views["left"], views["right"])):
        v.project_with_jacobian_into(X, 0.04, h, J, 2 * i)
        uv, Ji = v.project_with_jacobian(X, 0.04)
        assert h[2 * i : 2 * i + 2].tobytes() == uv.tobytes()
        assert J[2 * i : 2 * i + 2].tobytes() == Ji.tobytes()
        assert np.allclose(uv, v.project(X, 0.04)) and np.allclose(Ji, v.project_jacobian(X, 0.04))
