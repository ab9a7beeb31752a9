"""The tilt of one rotation with the heading of another (the kinematic-inertial merge)."""

import math

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.estimation.attitude import heading, merge_tilt_heading, rotation_z, tilt_error

angle = st.floats(-math.pi, math.pi, allow_nan=False)
tilt = st.floats(-1.2, 1.2, allow_nan=False)  # roll, pitch away from the x-axis-vertical pole


def rpy(roll, pitch, yaw):
    return pin.rpy.rpyToMatrix(roll, pitch, yaw)


@settings(max_examples=200, deadline=None)
@given(tilt, tilt, angle, angle)
def test_the_merge_keeps_the_tilt_and_takes_the_heading(roll, pitch, yaw, psi):
    R = rpy(roll, pitch, yaw)
    M = merge_tilt_heading(R, psi)
    assert np.allclose(M.T @ M, np.eye(3), atol=1e-12)
    assert np.allclose(M[2], R[2], atol=1e-12)  # the vertical in its axes: its tilt
    assert abs(math.remainder(heading(M) - psi, 2 * math.pi)) < 1e-9
    assert np.allclose(M, rpy(roll, pitch, psi), atol=1e-9)  # roll, pitch kept, yaw replaced


@settings(max_examples=100, deadline=None)
@given(tilt, tilt, angle, angle)
def test_a_heading_change_is_no_tilt_error(roll, pitch, yaw, turn):
    R = rpy(roll, pitch, yaw)
    assert tilt_error(R, rotation_z(turn) @ R) < 1e-6
    upright = rpy(0.0, pitch, yaw)  # one more degree of pitch is a degree of tilt
    assert abs(tilt_error(upright, rpy(0.0, pitch + 0.01, yaw)) - 0.01) < 1e-9
