"""The hand's drift: smooth, bounded, at the asked speed, deterministic in the seed."""

import numpy as np
import pytest

from runtime.sim.hand import hand_path
from runtime.sim.objects import DriftSpec, StillSpec

START = np.array([1.4, -0.35, 1.0])


@pytest.mark.parametrize("seed", [0, 7, 123])
def test_drift_starts_at_the_start_and_stays_within_bound(seed):
    path = hand_path(START, DriftSpec(speed=0.02, within=0.05), seed, "ball")
    np.testing.assert_allclose(path.position(0.0), START, atol=1e-15)
    t = np.arange(0.0, 120.0, 0.05)
    offsets = np.array([path.position(s) for s in t]) - START
    assert np.linalg.norm(offsets, axis=1).max() <= 0.05 + 1e-12
    assert path.bound <= 0.05 + 1e-12
    assert np.linalg.norm(offsets, axis=1).max() > 0.01  # it really moves


def test_rms_speed_is_the_asked_speed():
    path = hand_path(START, DriftSpec(speed=0.02, within=0.05), 7, "ball")
    assert path.rms_speed == pytest.approx(0.02)
    t = np.arange(0.0, 600.0, 0.1)
    speeds = np.linalg.norm([path.velocity(s) for s in t], axis=1)
    assert np.sqrt(np.mean(speeds**2)) == pytest.approx(0.02, rel=0.1)
    # velocity is the derivative of position
    dt = 1e-6
    fd = (path.position(3.0 + dt) - path.position(3.0 - dt)) / (2 * dt)
    np.testing.assert_allclose(path.velocity(3.0), fd, atol=1e-8)


def test_same_seed_same_path_other_seed_or_name_other_path():
    a = hand_path(START, DriftSpec(0.02, 0.05), 7, "ball")
    b = hand_path(START, DriftSpec(0.02, 0.05), 7, "ball")
    c = hand_path(START, DriftSpec(0.02, 0.05), 8, "ball")
    d = hand_path(START, DriftSpec(0.02, 0.05), 7, "cube")
    assert np.array_equal(a.position(4.2), b.position(4.2))
    assert not np.allclose(a.position(4.2), c.position(4.2))
    assert not np.allclose(a.position(4.2), d.position(4.2))


def test_still_hand_does_not_move():
    path = hand_path(START, StillSpec(), 7, "ball")
    np.testing.assert_array_equal(path.position(10.0), START)
    np.testing.assert_array_equal(path.velocity(10.0), np.zeros(3))


def test_position_is_the_formula_bit_for_bit():
    """x(t) = origin + Σ_k a_k ⊙ sin(ω_k t + φ_k), summed as ndarray.sum(axis=0) sums it."""
    path = hand_path(np.array([1.4, -0.35, 1.0]), DriftSpec(0.02, 0.05), 7, "ball")
    for t in np.linspace(0.0, 60.0, 997):
        terms = path.amplitude * np.sin(path.rate * t + path.phase)  # (K, 3)
        expected = path.origin + terms.sum(axis=0)
        assert path.position(float(t)).tobytes() == expected.tobytes()


@pytest.mark.parametrize("terms", [3, 1, 0])
def test_position_is_the_numpy_formula_bit_for_bit(terms):
    """position() on floats gives the numbers of origin + Σ a ⊙ sin(ω t + φ) made with numpy
    (np.sin, the terms summed by np.add.reduce), at many times, for K terms."""
    rng = np.random.default_rng(terms)
    path = hand_path(START, DriftSpec(0.02, 0.05), 3, "ball")
    if terms != 3:
        k = slice(0, terms)
        path = type(path)(START, path.amplitude[k], path.rate[k], path.phase[k])
    for t in [*rng.uniform(0.0, 1000.0, 20000).tolist(), 0.0, 0.005, 30.0]:
        sines = path.amplitude * np.sin(path.rate * t + path.phase)
        expected = path.origin + np.add.reduce(sines, 0)
        assert path.position(t).tobytes() == expected.tobytes(), t
