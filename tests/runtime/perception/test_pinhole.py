"""The pinhole convention shared with the simulation, and the image of a sphere."""

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.perception.errors import PerceptionError
from runtime.perception.pinhole import (
    CameraView,
    intrinsics,
    sphere_center_jacobian,
    sphere_image_center,
    sphere_image_radius,
)
from runtime.robots.profile import load_profile

SPEC = load_profile("talos").cameras["left"]


def _view(rotation=None, position=(0.0, 0.0, 0.0)) -> CameraView:
    return CameraView("left", SPEC, np.eye(3) if rotation is None else rotation, position)


def test_intrinsics_follow_the_convention():
    K = intrinsics(SPEC)
    assert K[0, 0] == K[1, 1] == pytest.approx(120.0 / math.tan(math.radians(25.0)))
    assert (K[0, 2], K[1, 2]) == (160.0, 120.0)  # w/2, h/2: the corner of pixel (0, 0) is 0


def test_projection_and_back():
    v = _view()
    p = np.array([0.1, -0.05, 1.5])
    uv = v.project(p)
    assert uv == pytest.approx([160 + SPEC.focal_px * 0.1 / 1.5, 120 - SPEC.focal_px * 0.05 / 1.5])
    assert v.normalized_of_pixel(uv) == pytest.approx(p[:2] / p[2])
    assert np.all(np.isnan(v.project(np.array([0.0, 0.0, -1.0]))))


def test_projection_matrix_agrees_with_project():
    rng = np.random.default_rng(0)
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    R *= np.sign(np.linalg.det(R))
    v = _view(R, (0.3, -0.2, 1.1))
    p = v.position + R @ np.array([0.2, 0.1, 2.0])
    h = v.projection_matrix() @ np.append(p, 1.0)
    assert h[:2] / h[2] == pytest.approx(v.project(p))


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.8, 0.8), st.floats(-0.6, 0.6), st.floats(0.3, 3.0), st.floats(0.01, 0.08))
def test_sphere_image_center_is_the_middle_of_the_radial_extent(x, y, z, r):
    """The ellipse's centre lies halfway between its radial extremes tan(θ ± α)."""
    p = np.array([x * z, y * z, z])
    d = np.linalg.norm(p)
    alpha, theta = math.asin(r / d), math.atan2(math.hypot(p[0], p[1]), z)
    if theta + alpha >= 1.4:
        return
    rho = math.hypot(p[0], p[1]) / z
    centre = sphere_image_center(p, r)
    expected = 0.5 * (math.tan(theta + alpha) + math.tan(theta - alpha))
    assert np.linalg.norm(centre) == pytest.approx(expected, abs=1e-12)
    if rho > 1e-9:  # along the radial direction, pushed outward
        assert centre / np.linalg.norm(centre) == pytest.approx(p[:2] / math.hypot(*p[:2]))
    assert sphere_image_radius(p, r) == pytest.approx(
        0.5 * (math.tan(theta + alpha) - math.tan(theta - alpha))
    )
    assert sphere_image_center(p, 0.0) == pytest.approx(p[:2] / z)


def test_sphere_center_jacobian_matches_finite_differences():
    p, r, h = np.array([0.3, -0.2, 1.2]), 0.04, 1e-6
    fd = np.column_stack(
        [
            (sphere_image_center(p + e, r) - sphere_image_center(p - e, r)) / (2 * h)
            for e in h * np.eye(3)
        ]
    )
    assert sphere_center_jacobian(p, r) == pytest.approx(fd, abs=1e-7)
    R = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    v = _view(R, (0.1, 0.2, 1.3))
    q = v.position + np.array([1.5, 0.3, -0.2])
    fd = np.column_stack(
        [(v.project(q + e, r) - v.project(q - e, r)) / (2 * h) for e in h * np.eye(3)]
    )
    assert v.project_jacobian(q, r) == pytest.approx(fd, rel=1e-5)


def test_visibility():
    v = _view()
    assert v.visibility(np.array([0.0, 0.0, 1.5]), 0.04) == "visible"
    assert v.visibility(np.array([0.0, 0.0, -1.5]), 0.04) == "behind"
    assert v.visibility(np.array([5.0, 0.0, 1.5]), 0.04) == "outside"
    x_edge = 1.5 * (159.0 - 160.0 + 160.0) / SPEC.focal_px  # centre 1 px inside the edge
    assert v.visibility(np.array([x_edge, 0.0, 1.5]), 0.04) == "partial"


def test_sighting_returns_the_projection_and_image_radius_it_tests():
    v = _view()
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = rng.uniform([-1.0, -1.0, 0.2], [1.0, 1.0, 2.5])
        status, uv, rho = v.sighting(p, 0.04)
        assert status == v.visibility(p, 0.04)
        if status in ("visible", "partial"):
            assert uv.tobytes() == v.project(p, 0.04).tobytes()  # the same bits
            assert rho == v.focal_px * sphere_image_radius(v.to_camera(p), 0.04)
        else:
            assert math.isnan(rho)
    status, uv, rho = v.sighting(np.array([0.0, 0.0, -1.5]), 0.04)
    assert status == "behind" and np.isnan(uv).all()


def test_view_validates_its_inputs():
    with pytest.raises(PerceptionError, match=r"rotation must be \(3, 3\)"):
        CameraView("left", SPEC, np.eye(2), (0, 0, 0))
    with pytest.raises(PerceptionError, match="not a rotation"):
        CameraView("left", SPEC, 2 * np.eye(3), (0, 0, 0))
    with pytest.raises(PerceptionError, match=r"image must be \(240, 320, 3\) uint8"):
        CameraView("left", SPEC, np.eye(3), (0, 0, 0), np.zeros((240, 320, 3), np.float32))


def test_a_reflection_or_a_skewed_matrix_is_not_a_rotation():
    with pytest.raises(PerceptionError, match="not a rotation"):
        CameraView("left", SPEC, np.diag([1.0, 1.0, -1.0]), (0, 0, 0))  # det −1
    skewed = np.eye(3)
    skewed[0, 1] = 2e-6  # RᵀR off the identity by more than 1e-6
    with pytest.raises(PerceptionError, match="not a rotation"):
        CameraView("left", SPEC, skewed, (0, 0, 0))
    nearly = np.eye(3)
    nearly[0, 1] = 4e-7  # within the tolerance
    CameraView("left", SPEC, nearly, (0, 0, 0))
    with pytest.raises(PerceptionError, match="not a rotation"):
        CameraView("left", SPEC, np.full((3, 3), np.nan), (0, 0, 0))


def test_views_of_a_camera_share_read_only_intrinsics_and_keep_p_exact():
    R = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    c = np.array([0.1, -0.2, 1.3])
    a, b = CameraView("left", SPEC, R, c), CameraView("left", SPEC, np.eye(3), c)
    assert a.K is b.K and not a.K.flags.writeable and not a.K_inv.flags.writeable
    expected = intrinsics(SPEC) @ np.hstack([R.T, (-R.T @ c)[:, None]])
    assert a.P.tobytes() == expected.tobytes()


def test_projection_with_jacobian_is_the_matmul_formula_bit_for_bit():
    """The view's products (ndarray.dot) give what the @ formulas give, to the last bit."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(11)
    for _ in range(200):
        R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        c = rng.normal(size=3)
        view = _view(R, c)
        p = c + R @ np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(0.5, 3.0)])
        radius = rng.uniform(0.0, 0.1)
        X, Y, Z = (R.T @ (p - c)).tolist()
        assert view.to_camera(p).tobytes() == (R.T @ (p - c)).tobytes()
        K = intrinsics(SPEC)
        f, cx, cy = K[0, 0], K[0, 2], K[1, 2]
        r2 = radius * radius
        D = Z * Z - r2
        a, b = f * Z / D, -f * (Z * Z + r2) / (D * D)
        uv, J = view.project_with_jacobian(p, radius)
        assert uv.tobytes() == np.array([cx + a * X, cy + a * Y]).tobytes()
        assert J.tobytes() == (np.array([[a, 0.0, b * X], [0.0, a, b * Y]]) @ R.T).tobytes()


def test_sighting_is_the_composition_of_the_projection_functions_bit_for_bit():
    rng = np.random.default_rng(12)
    view = _view()
    seen = set()
    for _ in range(2000):
        p = np.array([*rng.uniform(-1.5, 1.5, 2), rng.uniform(-0.2, 3.0)])
        radius = rng.uniform(0.0, 0.2)
        status, uv, rho = view.sighting(p, radius)
        seen.add(status)
        pc = view.to_camera(p)
        if pc[2] <= radius + 0.01:
            assert status == "behind" and np.isnan(uv).all() and math.isnan(rho)
            continue
        expected_uv = view.pixel_of_normalized(sphere_image_center(pc, radius))
        assert uv.tobytes() == expected_uv.tobytes()
        if status == "outside":
            assert math.isnan(rho)
        else:
            expected_rho = view.focal_px * sphere_image_radius(pc, radius)
            assert struct.pack("<d", rho) == struct.pack("<d", expected_rho)
            assert status == view.visibility(p, radius)
    assert seen == {"behind", "outside", "partial", "visible"}


def test_rotation_check_is_numpys_allclose_and_determinant():
    """The float check decides as np.allclose(RᵀR, I, atol=1e-6) and det R ≥ 0 do."""
    from scipy.spatial.transform import Rotation

    from runtime.perception.pinhole import _is_rotation

    rng = np.random.default_rng(13)
    for k in range(3000):
        R = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
        R = R + rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-9, -4)  # around the bounds
        if k % 3 == 0:
            R[:, 0] = -R[:, 0]  # a reflection
        expected = np.allclose(R.T @ R, np.eye(3), atol=1e-6) and np.linalg.det(R) >= 0.0
        assert _is_rotation(R) == expected
    assert not _is_rotation(np.full((3, 3), np.nan))
