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


def _scalar_alpha(qdot: np.ndarray, top: np.ndarray, vmax: np.ndarray) -> float:
    """α joint by joint, in Python scalars: the definition the vectorised form must equal."""
    d = qdot - top
    alpha = 1.0
    for j in np.flatnonzero(np.abs(d) > 1e-12):
        room = vmax[j] - np.sign(d[j]) * top[j]
        alpha = min(alpha, max(0.0, room / abs(d[j])))
    return float(alpha)


def test_alpha_and_output_are_the_joint_by_joint_ones_bit_for_bit():
    rng = np.random.default_rng(11)
    for _ in range(3000):
        n = int(rng.integers(1, 31))
        vmax = rng.uniform(0.5, 6.0, n)
        top = rng.normal(0.0, 1.5, n) * rng.integers(0, 2, n)  # some joints the top leaves alone
        qdot = top + rng.normal(0.0, 4.0, n) * rng.integers(0, 2, n)
        out, alpha = saturate_below_top(qdot, top, vmax)
        expected = _scalar_alpha(qdot, top, vmax)
        if np.all(np.abs(qdot) <= vmax):
            assert alpha == 1.0 and out is qdot
            continue
        assert np.float64(alpha).tobytes() == np.float64(expected).tobytes()
        reference = np.clip(top + expected * (qdot - top), -vmax, vmax)
        assert out.tobytes() == reference.tobytes()
