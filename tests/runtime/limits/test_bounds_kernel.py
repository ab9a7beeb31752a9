"""The compiled joint-bound arithmetic gives the floats of the numpy expressions it replaces,
and its Python (the same loops, interpreted) agrees."""

import numpy as np
import pytest

from runtime.limits import bounds_kernel
from runtime.limits.clamping import TOLERANCE


def numpy_bounds(q, lower, upper, vmax, margin, dt):
    """velocity_bounds' numpy expressions (before they were compiled)."""
    lo = np.maximum(-vmax, (lower + margin - q) / dt)
    hi = np.minimum(vmax, (upper - margin - q) / dt)
    return np.minimum(lo, vmax), np.maximum(hi, -vmax)


def cases(seed):
    rng = np.random.default_rng(seed)
    n = 30
    lower = rng.uniform(-2.0, 0.0, n)
    upper = lower + rng.uniform(0.1, 3.0, n)  # wider than twice the margin
    vmax = rng.uniform(0.5, 8.0, n)
    # inside, near a bound, and beyond one by more than q̇ᵐᵃˣ·dt
    q = rng.uniform(lower - 0.1, upper + 0.1, n)
    q[:3] = lower[:3]
    q[3:6] = upper[3:6] + 1.0
    return q, lower, upper, vmax


@pytest.mark.parametrize("seed", range(20))
@pytest.mark.parametrize("margin", [0.0, 0.02])
def test_step_bounds_are_the_numpy_floats(seed, margin):
    q, lower, upper, vmax = cases(seed)
    expected = numpy_bounds(q, lower, upper, vmax, margin, 0.005)
    for kernel in (bounds_kernel.step_bounds, bounds_kernel.step_bounds.py_func):
        lo, hi = kernel(q, lower, upper, vmax, margin, 0.005)
        assert np.array_equal(lo, expected[0]) and np.array_equal(hi, expected[1])
        assert np.all(lo <= hi)


def test_step_bounds_keep_a_nan_as_numpy_does():
    q, lower, upper, vmax = cases(0)
    q[4] = np.nan
    lo, hi = bounds_kernel.step_bounds(q, lower, upper, vmax, 0.0, 0.005)
    expected = numpy_bounds(q, lower, upper, vmax, 0.0, 0.005)
    assert np.array_equal(lo, expected[0], equal_nan=True)
    assert np.array_equal(hi, expected[1], equal_nan=True)
    assert np.isnan(lo[4]) and np.isnan(hi[4])


@pytest.mark.parametrize("seed", range(20))
def test_inside_is_the_numpy_test(seed):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-3.0, 0.0, 30)
    hi = lo + rng.uniform(0.0, 3.0, 30)
    for x in (
        rng.uniform(lo, hi),  # inside
        np.where(np.arange(30) == seed, hi + 2 * TOLERANCE, (lo + hi) / 2),  # one just out
        np.where(np.arange(30) == seed, lo - 0.5 * TOLERANCE, (lo + hi) / 2),  # within tolerance
        np.where(np.arange(30) == seed, np.nan, (lo + hi) / 2),  # a NaN is not inside
    ):
        expected = bool(np.all(x >= lo - TOLERANCE) and np.all(x <= hi + TOLERANCE))
        assert bounds_kernel.inside(x, lo, hi, TOLERANCE) is expected
        assert bounds_kernel.inside.py_func(x, lo, hi, TOLERANCE) is expected
