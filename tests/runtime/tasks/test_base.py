"""The task base: the default reference −λe and its 0-d gain."""

import numpy as np
import pytest

from runtime.tasks import StaticWorld
from runtime.tasks.base import make_task, negated_gain


@pytest.mark.parametrize("gain", [5.0, 0.3, 1e-300, 0.0, -0.0, 7.25])
def test_error_times_negated_gain_is_minus_gain_times_error_bit_for_bit(gain):
    rng = np.random.default_rng(1)
    e = np.concatenate([rng.normal(size=50), [0.0, -0.0, np.inf, -np.inf, 1e-310]])
    with np.errstate(invalid="ignore"):  # ∞·0
        assert (e * negated_gain(gain)).tobytes() == (-gain * e).tobytes()


def test_negated_gain_is_kept_and_read_only():
    a = negated_gain(3.5)
    assert a.shape == () and float(a) == -3.5
    assert negated_gain(3.5) is a
    with pytest.raises(ValueError):
        a[()] = 1.0
    assert np.signbit(negated_gain(0.0)) and not np.signbit(negated_gain(-0.0))  # not one key


def test_default_reference_is_minus_gain_times_error_bit_for_bit(robot):
    from runtime.robots.sampling import random_configuration
    from runtime.robots.state import KinematicState

    state = KinematicState(robot, random_configuration(robot, np.random.default_rng(2)), "left")
    task = make_task("posture", robot, group="right_arm", target=0.1)
    e = task.error(state, StaticWorld())
    assert task.reference(state, StaticWorld(), 2.0, e).tobytes() == (-2.0 * e).tobytes()
