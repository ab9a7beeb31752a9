"""Centre-line paths: segment geometry and the Dubins CSC words."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.walking import Path, PlanError, Pose2D, Segment, dubins_path
from runtime.walking.path import wrap_angle


def test_arc_segment_is_a_circle() -> None:
    seg = Segment(0.5 * math.pi / 2, 1 / 0.5)  # quarter circle of radius 0.5 m to the left
    end = seg.end(Pose2D(), seg.length)
    assert (end.x, end.y, end.yaw) == pytest.approx((0.5, 0.5, math.pi / 2))
    for s in (0.1, 0.4, 0.7):
        p = seg.end(Pose2D(), s)
        assert math.hypot(p.x, p.y - 0.5) == pytest.approx(0.5)


def test_path_pose_is_continuous_across_segments_and_clamped() -> None:
    path = Path((Segment(1.0), Segment(1.0, -1.0), Segment(0.5)))
    assert path.length == pytest.approx(2.5)
    for s in (1.0, 2.0):
        a, b = path.pose(s - 1e-7), path.pose(s + 1e-7)
        assert abs(a.x - b.x) + abs(a.y - b.y) + abs(a.yaw - b.yaw) < 1e-6
    assert path.pose(10.0) == path.pose(2.5)
    assert path.pose(-1.0) == Pose2D()
    assert path.first_turn == -1.0


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(-4, 4),
    y=st.floats(-4, 4),
    yaw=st.floats(-math.pi, math.pi),
    radius=st.floats(0.2, 1.5),
)
def test_dubins_path_reaches_the_goal_pose(x: float, y: float, yaw: float, radius: float) -> None:
    path = dubins_path(Pose2D(x, y, yaw), radius)
    end = path.pose(path.length)
    assert abs(end.x - x) < 1e-9 and abs(end.y - y) < 1e-9
    assert abs(wrap_angle(end.yaw - yaw)) < 1e-9
    assert path.max_curvature <= 1 / radius + 1e-12
    # never longer than LSL's bound: two full turns and the distance between the circles
    assert path.length <= math.hypot(x, y) + 2 * radius + 4 * math.pi * radius + 1e-9


def test_dubins_straight_ahead_is_a_line() -> None:
    path = dubins_path(Pose2D(2.0, 0.0, 0.0), 0.5)
    assert path.length == pytest.approx(2.0)
    assert path.max_curvature == 0.0


def test_dubins_rejects_a_bad_radius() -> None:
    with pytest.raises(PlanError, match="turning radius"):
        dubins_path(Pose2D(1, 1, 0), 0.0)


def test_pose_compose_and_offset() -> None:
    p = Pose2D(1.0, 2.0, math.pi / 2)
    q = p.compose(Pose2D(1.0, 0.0, 0.1))
    assert (q.x, q.y, q.yaw) == pytest.approx((1.0, 3.0, math.pi / 2 + 0.1))
    o = p.offset(0.5)  # left normal of a pose heading +y is −x
    assert (o.x, o.y) == pytest.approx((0.5, 2.0))


def test_relative_is_the_inverse_of_compose() -> None:
    a, b = Pose2D(0.3, -1.0, 2.0), Pose2D(-0.2, 0.5, -0.7)
    back = a.compose(a.relative(b))
    assert (back.x, back.y, wrap_angle(back.yaw - b.yaw)) == pytest.approx((b.x, b.y, 0.0))
