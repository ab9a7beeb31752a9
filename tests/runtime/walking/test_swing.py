"""Swing feet: rest at both ends, clearance, flat landing, exact velocities."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from runtime.walking.path import Path, Segment
from runtime.walking.swing import FootTrajectory, SwingFoot, Track, lift_profile, smoothstep5


def _swing(height: float = 0.05) -> SwingFoot:
    start = pin.SE3(pin.rpy.rpyToMatrix(0.002, 0.0, 0.0), np.array([0.0, 0.085, 0.0]))
    end = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.3), np.array([0.4, 0.1, 0.0]))
    return SwingFoot(start, end, 1.0, 1.64, height)


def test_time_scalings_are_at_rest_at_both_ends() -> None:
    for f in (smoothstep5, lift_profile):
        for s in (0.0, 1.0):
            assert f(s)[1] == pytest.approx(0.0, abs=1e-12)
    assert smoothstep5(0.0)[0] == 0.0 and smoothstep5(1.0)[0] == 1.0
    assert lift_profile(0.5)[0] == pytest.approx(1.0)


def test_lift_off_and_touch_down_at_zero_velocity_and_the_foot_lands_flat() -> None:
    sw = _swing()
    for t in (1.0, 1.64):
        s = sw.sample(t)
        assert np.allclose(s.velocity, 0.0) and np.allclose(s.angular_velocity, 0.0)
    end = sw.sample(1.64)
    np.testing.assert_allclose(end.position, sw.end.translation, atol=1e-12)
    np.testing.assert_allclose(end.rotation, sw.end.rotation, atol=1e-12)
    roll, pitch, _ = pin.rpy.matrixToRpy(end.rotation)
    assert abs(roll) < 1e-12 and abs(pitch) < 1e-12
    # near touch-down the foot is already nearly at rest: 5 ms before, under 1 cm/s
    assert np.linalg.norm(sw.sample(1.635).velocity) < 0.01


def test_peak_height_is_the_step_height_at_mid_swing() -> None:
    sw = _swing(0.05)
    heights = [sw.sample(t).position[2] for t in np.linspace(1.0, 1.64, 129)]
    assert max(heights) == pytest.approx(0.05, abs=1e-6)
    assert sw.sample(1.32).position[2] == pytest.approx(0.05)
    assert min(heights) >= -1e-12


def test_velocities_are_the_time_derivatives() -> None:
    sw, h = _swing(), 1e-6
    for t in np.linspace(1.01, 1.63, 9):
        a, b = sw.sample(t), sw.sample(t + h)
        np.testing.assert_allclose((b.position - a.position) / h, a.velocity, atol=1e-4)
        omega_fd = a.rotation @ pin.log3(a.rotation.T @ b.rotation) / h
        np.testing.assert_allclose(omega_fd, a.angular_velocity, atol=1e-4)


def test_foot_trajectory_rests_between_swings() -> None:
    sw = _swing()
    traj = FootTrajectory("left", sw.start, (sw,))
    assert traj.in_contact(0.5) and not traj.in_contact(1.3) and traj.in_contact(2.0)
    np.testing.assert_allclose(traj.sample(0.5).position, sw.start.translation)
    np.testing.assert_allclose(traj.sample(3.0).position, sw.end.translation)
    assert np.allclose(traj.sample(3.0).velocity, 0.0)


def _arc_track() -> tuple[SwingFoot, Track]:
    """The outer (right) foot of a left turn of radius 1 m, from s = 0.2 to s = 0.6."""
    path = Path((Segment(2.0, 1.0),))
    track = Track(path, -0.085, 0.2, 0.6)
    p0, y0, _, _ = track.at(0.0)
    p1, y1, _, _ = track.at(1.0)
    start = pin.SE3(pin.rpy.rpyToMatrix(0.003, -0.002, y0), np.array([*p0, 0.0]))
    end = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, y1), np.array([*p1, 0.0]))
    return SwingFoot(start, end, 1.0, 1.64, 0.05, track), track


def test_tracked_swing_follows_the_offset_arc_and_lands_flat() -> None:
    sw, _ = _arc_track()
    for t in np.linspace(1.0, 1.64, 17):
        s = sw.sample(t)
        # on the circle of radius R + d around the turn centre (0, 1)
        assert np.hypot(s.position[0], s.position[1] - 1.0) == pytest.approx(1.085, abs=1e-9)
    np.testing.assert_allclose(sw.sample(1.0).rotation, sw.start.rotation, atol=1e-12)
    end = sw.sample(1.64)
    np.testing.assert_allclose(end.rotation, sw.end.rotation, atol=1e-12)
    np.testing.assert_allclose(end.position, sw.end.translation, atol=1e-12)


def test_tracked_swing_velocities_are_the_time_derivatives() -> None:
    sw, h = _arc_track()[0], 1e-6
    for t in np.linspace(1.01, 1.63, 9):
        a, b = sw.sample(t), sw.sample(t + h)
        np.testing.assert_allclose((b.position - a.position) / h, a.velocity, atol=1e-4)
        omega_fd = a.rotation @ pin.log3(a.rotation.T @ b.rotation) / h
        np.testing.assert_allclose(omega_fd, a.angular_velocity, atol=1e-4)


def test_table_is_sample_and_in_contact_at_every_time_bit_for_bit() -> None:
    """Two swings (a chord, then along a track), the instants at the lift-off and touch-down
    events included: the table holds exactly what sample-by-sample evaluation gives."""
    first = _swing()
    tracked, _ = _arc_track()
    second = SwingFoot(first.end, tracked.end, 2.2, 2.84, 0.04, tracked.track)
    traj = FootTrajectory("right", first.start, (first, second))
    times = np.concatenate((np.arange(0.0, 3.5, 0.005), [1.0, 1.64, 2.2, 2.84, 1.64 - 1e-10]))
    pos, rot, twist, contact = traj.table(times)
    for k, t in enumerate(times):
        s = traj.sample(float(t))
        assert np.array_equal(pos[k], s.position) and np.array_equal(rot[k], s.rotation)
        assert np.array_equal(twist[k], np.concatenate((s.velocity, s.angular_velocity)))
        assert contact[k] == traj.in_contact(float(t))
    assert not contact.all() and contact.any()
