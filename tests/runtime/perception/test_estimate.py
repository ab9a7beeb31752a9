"""Object specs and estimates: validation and the frame helpers the tasks use."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from stereo_pair import stereo_pair

from runtime.perception.errors import PerceptionError
from runtime.perception.estimate import ObjectEstimate, ObjectSpec


def _estimate(position, velocity=(0.0, 0.0, 0.0)):
    P = np.diag([1e-4, 4e-4, 9e-4, 1e-2, 1e-2, 1e-2])
    return ObjectEstimate(
        "camera",
        "ball",
        1.0,
        "tracking",
        True,
        np.asarray(position, float),
        np.asarray(velocity, float),
        P,
        {"left": np.array([160.0, 120.0]), "right": np.full(2, np.nan)},
        0.97,
        0.97,
    )


def test_position_velocity_and_covariance_in_a_moving_frame():
    """velocity_in is the time derivative of position_in for a frame that translates and turns."""
    p0, v = np.array([1.4, -0.3, 1.0]), np.array([0.02, 0.01, -0.01])
    o0, vo, w = np.array([0.1, 0.0, 1.3]), np.array([0.2, 0.05, 0.0]), np.array([0.1, -0.3, 0.4])
    R0 = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix()

    def frame(t):
        return Rotation.from_rotvec(w * t).as_matrix() @ R0, o0 + vo * t

    h = 1e-6
    rel = [_estimate(p0 + v * t).position_in(*frame(t)) for t in (-h, h)]
    est = _estimate(p0, v)
    R, o = frame(0.0)
    assert est.velocity_in(R, o, vo, w) == pytest.approx((rel[1] - rel[0]) / (2 * h), abs=1e-6)
    assert est.position_in(R, o) == pytest.approx(R.T @ (p0 - o))
    assert est.covariance_in(R) == pytest.approx(R.T @ est.covariance[:3, :3] @ R)
    assert est.velocity_in(R, o) == pytest.approx(R.T @ v)


def test_normalised_coordinates_and_pixels_in_a_camera():
    left = stereo_pair()["left"]
    p = left.position + left.rotation @ np.array([0.2, -0.1, 2.0])
    est = _estimate(p)
    assert est.normalized_in(left) == pytest.approx([0.1, -0.05])
    assert est.pixel_in(left) == pytest.approx(left.project(p))
    assert np.all(np.isnan(_estimate(left.position - left.rotation[:, 2]).normalized_in(left)))
    assert est.detected("left") and not est.detected("right") and not est.detected("top")
    assert est.valid and not _estimate([math.nan] * 3).valid


def test_specs_are_checked():
    with pytest.raises(PerceptionError, match=r"unknown colour 'mauve'; colours: red, "):
        ObjectSpec("ball", "mauve", 0.04)
    with pytest.raises(PerceptionError, match=r"radius must be a positive length"):
        ObjectSpec("ball", "red", -0.04)
    assert ObjectSpec("ball", "red", 0.04).named_color.hue_deg == pytest.approx(0.0)
