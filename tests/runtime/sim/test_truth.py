"""Ground truth: ZMP from contact forces, and the fall criterion."""

import math

import numpy as np
import pinocchio as pin
import pytest

from runtime.sim.truth import FallLimits, FootContact, has_fallen, surely_standing, zmp


def _contact(points: list[tuple[float, float, float]], forces: list[tuple[float, float, float]]):
    p, f = np.array(points, dtype=float), np.array(forces, dtype=float)
    total = f.sum(axis=0)
    return FootContact(total, (p * f[:, 2:]).sum(axis=0) / total[2], np.cross(p, f).sum(axis=0))


def test_zmp_of_vertical_forces_is_their_centre_of_pressure():
    left = _contact([(0.1, 0.1, 0.0), (-0.1, 0.1, 0.0)], [(0, 0, 300.0), (0, 0, 100.0)])
    right = _contact([(0.0, -0.1, 0.0)], [(0, 0, 400.0)])
    np.testing.assert_allclose(zmp({"left": left, "right": right}), [0.025, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(left.cop, [0.05, 0.1, 0.0])


def test_tangential_forces_below_the_floor_shift_the_zmp():
    """p_x = Σ(x f_z − z f_x)/Σ f_z: a push along x applied 1 cm under the floor."""
    c = _contact([(0.0, 0.0, -0.01)], [(50.0, 0.0, 500.0)])
    assert zmp({"foot": c})[0] == pytest.approx(0.01 * 50.0 / 500.0)


def test_zmp_is_nan_in_the_air():
    c = FootContact(np.zeros(3), np.full(3, np.nan), np.zeros(3))
    assert np.isnan(zmp({"left": c})).all()


@pytest.mark.parametrize(
    ("height", "tilt_deg", "fallen"),
    [(1.0, 0.0, False), (0.5, 0.0, True), (1.0, 30.0, False), (1.0, 40.0, True)],
)
def test_fall_criterion(height, tilt_deg, fallen):
    R = pin.rpy.rpyToMatrix(math.radians(tilt_deg), 0.0, 0.3)
    assert has_fallen(np.array([0.2, 0.1, height]), R, FallLimits()) is fallen


@pytest.mark.parametrize(
    ("height", "tilt_deg", "sure"),
    [
        (1.0, 0.0, True),
        (0.5, 0.0, False),
        (0.6, 10.0, True),
        (1.0, 30.0, True),
        (1.0, 34.999999, True),  # 1e-8 below cos(35°) on R₂₂: beyond the margin
        (1.0, 34.99999999, False),  # 1e-10: within it, the exact test decides (standing)
        (1.0, 35.0, False),
        (1.0, 40.0, False),
    ],
)
def test_surely_standing_only_where_the_exact_test_says_standing(height, tilt_deg, sure):
    R = pin.rpy.rpyToMatrix(math.radians(tilt_deg), 0.0, 0.3)
    x, y, z, w = pin.Quaternion(R).coeffs().tolist()
    assert surely_standing(height, [w, x, y, z], FallLimits()) is sure
    if sure:
        assert not has_fallen(np.array([0.2, 0.1, height]), R, FallLimits())
