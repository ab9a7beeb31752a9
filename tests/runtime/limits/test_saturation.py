"""Velocity saturation keeps the top level's motion and scales the rest by one factor."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.limits.saturation import saturate_below_top


def test_within_limits_nothing_changes():
    qdot, alpha = saturate_below_top(np.array([0.5, -0.2]), np.array([0.1, 0.0]), np.ones(2))
    np.testing.assert_array_equal(qdot, [0.5, -0.2])
    assert alpha == 1.0


def test_the_part_below_the_top_is_scaled_until_the_tightest_joint_fits():
    top = np.array([0.8, 0.0, 0.0])
    qdot = np.array([1.4, 2.0, -0.5])  # d = (0.6, 2.0, -0.5)
    out, alpha = saturate_below_top(qdot, top, np.array([1.0, 1.0, 1.0]))
    assert alpha == pytest.approx(min(0.2 / 0.6, 1.0 / 2.0))
    np.testing.assert_allclose(out, top + alpha * (qdot - top))
    assert np.all(np.abs(out) <= 1.0 + 1e-12)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-5, 5), min_size=4, max_size=4),
    st.lists(st.floats(-0.9, 0.9), min_size=4, max_size=4),
)
def test_bounds_hold_and_direction_below_the_top_is_kept(qdot, top):
    qdot, top, vmax = np.array(qdot), np.array(top), np.ones(4)
    out, alpha = saturate_below_top(qdot, top, vmax)
    assert np.all(np.abs(out) <= vmax + 1e-12)
    assert 0.0 <= alpha <= 1.0
    np.testing.assert_allclose(out, top + alpha * (qdot - top), atol=1e-12)
