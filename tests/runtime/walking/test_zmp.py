"""The ZMP reference: rest point, stance feet, smooth double-support shifts."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.walking import Side, straight, zmp_reference
from runtime.walking.plans import other_side
from runtime.walking.zmp import rest_point

DT = 0.005
FEET: dict[Side, tuple[np.ndarray, float]] = {
    "left": (np.array([0.0, 0.085]), 0.0),
    "right": (np.array([0.0, -0.085]), 0.0),
}


def _ref(offset: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, tuple]:
    plan = straight(0.6, 0.2, 0.8)
    steps = plan.footsteps(0.17)
    t = np.arange(0.0, plan.duration, DT)
    return t, zmp_reference(t, FEET, steps, plan.t_double, offset), steps


def test_reference_rests_at_the_offset_midpoint_then_visits_each_stance_foot() -> None:
    offset = np.array([0.006, 0.001])
    t, ref, steps = _ref(offset)
    np.testing.assert_allclose(ref[t < 1.6], np.tile(offset, (int(np.sum(t < 1.6)), 1)))
    feet = {s: p.copy() for s, (p, _) in FEET.items()}
    for st in steps:
        in_swing = (t >= st.t_lift) & (t < st.t_land)
        np.testing.assert_allclose(
            ref[in_swing], np.tile(feet[other_side(st.side)], (in_swing.sum(), 1))
        )
        feet[st.side] = st.pose.xy
    end = rest_point(feet["left"], feet["right"], 0.0, 0.0, offset)
    np.testing.assert_allclose(ref[-1], end)
    np.testing.assert_allclose(end, [0.6 + 0.006, 0.001])


def test_reference_is_continuous_with_bounded_slope() -> None:
    _t, ref, _ = _ref()
    speed = np.linalg.norm(np.diff(ref, axis=0), axis=1) / DT
    # a C¹ smoothstep over T_ds = 0.16 s: peak speed 1.5·distance/T_ds, distance ≤ 0.262 m
    assert speed.max() < 1.5 * np.hypot(0.2, 0.17) / 0.16 * 1.01
    accel = np.abs(np.diff(speed)) / DT
    assert accel.max() < 6 * np.hypot(0.2, 0.17) / 0.16**2 * 1.05  # no jump in the slope


def test_double_support_shift_stays_between_the_two_feet() -> None:
    t, ref, steps = _ref()
    st = steps[1]  # the left foot lifts; the reference moves from the right foot to the left
    a, b = steps[0].pose.xy, np.array([0.0, 0.085])
    window = (t >= st.t_lift - 0.16) & (t <= st.t_lift)
    for p in ref[window]:
        cross = (b - a)[0] * (p - a)[1] - (b - a)[1] * (p - a)[0]
        assert abs(cross) < 1e-12  # on the segment between the two foot centres
        assert -1e-12 <= np.dot(p - a, b - a) <= np.dot(b - a, b - a) + 1e-12


@pytest.mark.parametrize("yaw", [0.0, 0.7])
def test_rest_point_turns_its_offset_with_the_feet(yaw: float) -> None:
    p = rest_point(np.zeros(2), np.zeros(2), yaw, yaw, np.array([0.01, 0.0]))
    np.testing.assert_allclose(p, 0.01 * np.array([np.cos(yaw), np.sin(yaw)]))
