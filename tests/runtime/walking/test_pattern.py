"""The walking pattern along whole plans: IK tracking, limits, CoM, support, references."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from runtime.robots.model import RobotModel
from runtime.walking import LegReferenceProvider, WalkingPattern
from runtime.walking.plans import SIDES


def _tracking(pattern: WalkingPattern, robot: RobotModel) -> dict[str, float]:
    """Worst errors over every sample: full-model FK of the planned q against the plan."""
    data = robot.create_data()
    worst = {"foot_pos": 0.0, "foot_rot": 0.0, "waist_rot": 0.0, "com": 0.0}
    for k in range(pattern.t.size):
        q = pattern.q_full(k)
        pin.framesForwardKinematics(robot.model, data, q)
        for s in SIDES:
            M = data.oMf[robot.frame_id(f"{s}_sole")]
            foot = pattern.feet[s]
            worst["foot_pos"] = max(
                worst["foot_pos"], float(np.linalg.norm(M.translation - foot.position[k]))
            )
            worst["foot_rot"] = max(
                worst["foot_rot"], float(np.linalg.norm(pin.log3(foot.rotation[k].T @ M.rotation)))
            )
        yaw = pattern.waist_yaw[k]
        R = pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
        worst["waist_rot"] = max(
            worst["waist_rot"], float(np.linalg.norm(pin.log3(R.T @ data.oMi[1].rotation)))
        )
        com = pin.centerOfMass(robot.model, data, q)
        worst["com"] = max(worst["com"], float(np.linalg.norm(com - pattern.com[k])))
    return worst


def _all(straight_pattern: WalkingPattern, turning: list[WalkingPattern]) -> list[WalkingPattern]:
    return [straight_pattern, *turning]


def test_ik_tracks_feet_waist_and_full_model_com_along_whole_plans(
    straight_pattern: WalkingPattern, turning_patterns: list[WalkingPattern], robot: RobotModel
) -> None:
    for pattern in _all(straight_pattern, turning_patterns):
        worst = _tracking(pattern, robot)
        assert worst["foot_pos"] < 1e-3 and worst["foot_rot"] < 0.01, worst
        assert worst["waist_rot"] < 0.01, worst
        assert worst["com"] < 1e-6, worst  # the CoM is a task of the IK: exact


def test_full_model_com_follows_the_preview_com(
    straight_pattern: WalkingPattern, turning_patterns: list[WalkingPattern]
) -> None:
    for pattern in turning_patterns:  # first stage only: the CoM reference is the preview's
        np.testing.assert_allclose(pattern.com[:, :2], pattern.com_preview, atol=1e-12)
    # the second stage moves the CoM by a few mm only
    shift = np.abs(straight_pattern.com[:, :2] - straight_pattern.com_preview).max()
    assert 1e-4 < shift < 0.02
    # and the CoM height stays that of q0 (the cart-table assumption)
    assert np.ptp(straight_pattern.com[:, 2]) < 1e-12


def test_joints_stay_within_position_and_velocity_limits(
    straight_pattern: WalkingPattern, turning_patterns: list[WalkingPattern]
) -> None:
    for pattern in _all(straight_pattern, turning_patterns):
        ik = pattern.ik
        assert np.all(pattern.q_legs >= ik.lower) and np.all(pattern.q_legs <= ik.upper)
        assert np.all(np.abs(pattern.qdot_legs) < 0.6 * ik.velocity_limit)
        # the knee stays bent, away from the stretched singularity
        knees = [pattern.ik.leg_names.index(f"leg_{s}_4_joint") for s in ("left", "right")]
        assert pattern.q_legs[:, knees].min() > 0.2


def test_velocities_are_consistent_with_the_positions(straight_pattern: WalkingPattern) -> None:
    p = straight_pattern
    fd = np.gradient(p.q_legs, p.dt, axis=0)
    assert np.abs(fd - p.qdot_legs)[1:-1].max() < 0.01  # rad/s (peaks are about 2.5 rad/s)


def test_pattern_starts_at_q0_and_ends_at_rest(
    straight_pattern: WalkingPattern, robot: RobotModel
) -> None:
    p = straight_pattern
    q0_legs = robot.q_reference[robot.group_q("legs")]
    np.testing.assert_allclose(p.q_legs[0], q0_legs, atol=1e-8)
    np.testing.assert_allclose(p.qdot_legs[0], 0.0, atol=1e-8)
    assert p.finished(p.plan.duration) and not p.finished(p.plan.t_walk_end)
    end = p.at(p.plan.duration)
    assert np.linalg.norm(end.com_velocity) < 2e-3  # m/s, at rest
    assert np.linalg.norm(end.com[:2] - end.zmp_ref) < 2e-3  # over the final ZMP
    # the final posture is the initial one, 1 m ahead
    np.testing.assert_allclose(p.q_legs[-1], q0_legs, atol=2e-3)


def test_support_foot_never_moves_and_support_matches_contact(
    straight_pattern: WalkingPattern, turning_patterns: list[WalkingPattern]
) -> None:
    for p in _all(straight_pattern, turning_patterns):
        for side, other in zip(SIDES, SIDES[::-1], strict=True):
            fixed = p.support_foot == side
            assert np.abs(p.feet[side].twist[fixed]).max() < 1e-12
            single = p.support == side
            assert np.all(p.feet[side].contact[single]) and not np.any(
                p.feet[other].contact[single]
            )
        double = p.support == "double"
        assert np.all(p.feet["left"].contact[double] & p.feet["right"].contact[double])
        assert set(np.unique(p.support)) == {"left", "right", "double"}


def test_leg_reference_interpolates_the_table(straight_pattern: WalkingPattern) -> None:
    p = straight_pattern
    assert isinstance(p, LegReferenceProvider)
    k = 700
    ref = p.leg_reference(k * p.dt)
    np.testing.assert_allclose(ref.q, p.q_legs[k])
    # the rate over the next control period, close to the instantaneous derivative
    np.testing.assert_allclose(ref.qdot, (p.q_legs[k + 1] - p.q_legs[k]) / p.dt, atol=1e-9)
    assert np.abs(ref.qdot - p.qdot_legs[k]).max() < 0.15
    assert ref.support == p.support[k] and ref.support_foot == p.support_foot[k]
    mid = p.leg_reference((k + 0.5) * p.dt)
    # Hermite midpoint: between the samples, and consistent with the slopes
    expect = 0.5 * (p.q_legs[k] + p.q_legs[k + 1]) + p.dt / 8 * (
        p.qdot_legs[k] - p.qdot_legs[k + 1]
    )
    np.testing.assert_allclose(mid.q, expect, atol=1e-12)
    np.testing.assert_allclose(mid.qdot, (p.leg_reference((k + 1.5) * p.dt).q - mid.q) / p.dt)
    after = p.leg_reference(p.duration + 5.0)
    np.testing.assert_allclose(after.q, p.q_legs[-1])
    assert np.all(after.qdot == 0.0) and after.support == "double"
    assert ref.q.shape == ref.qdot.shape == (12,)


def test_leg_reference_on_the_samples_is_the_interpolation_bit_for_bit(
    straight_pattern: WalkingPattern,
) -> None:
    """At t = k·dt the rate comes from the precomputed table: the same bits as the Hermite
    interpolation at t and t + dt; the result does not alias the tables."""
    p = straight_pattern
    for k in (0, 1, 333, 700, p.t.size - 2):
        t = k * p.dt
        ref = p.leg_reference(t)
        q = p._q_at(*p._locate(t))
        qdot = (p._q_at(*p._locate(t + p.dt)) - q) / p.dt
        assert np.array_equal(ref.q, q) and np.array_equal(ref.qdot, qdot)
        ref.q[:] = ref.qdot[:] = np.nan  # a copy: the tables are untouched
        assert np.all(np.isfinite(p.q_legs[k])) and np.all(np.isfinite(p.step_rates[k]))
    assert not p.step_rates.flags.writeable


def test_index_remembers_the_last_time_and_agrees_with_locate(
    straight_pattern: WalkingPattern,
) -> None:
    p = straight_pattern
    for t in (0.0, 0.0025, 1.234, 3.5 * p.dt, p.duration, p.duration + 1.0, -1.0, 1.234):
        assert p._index(t) == p._locate(t)
    k, f = p._index(3.5 * p.dt)
    assert k == 3 and f == pytest.approx(0.5)
    assert p._index(p.duration + 1.0) == (p.t.size - 1, 0.0)


def test_second_stage_reduces_the_multibody_zmp_error(straight_pattern: WalkingPattern) -> None:
    first, second = straight_pattern.zmp_error(False), straight_pattern.zmp_error(True)
    assert second.rms < 0.25 * first.rms  # measured: 19.3 mm → 2.5 mm rms
    assert second.max < 0.015


def test_at_and_footprints(straight_pattern: WalkingPattern) -> None:
    p = straight_pattern
    s = p.at(3.0)
    k = round(3.0 / p.dt)
    assert s.t == pytest.approx(3.0)
    np.testing.assert_allclose(s.com, p.com[k])
    np.testing.assert_allclose(s.feet["left"].translation, p.feet["left"].position[k])
    assert len(p.footprints) == 2 + p.plan.n_steps
    last = {f.side: f.pose for f in p.footprints[-2:]}
    assert last["left"].x == pytest.approx(last["right"].x)
    assert last["left"].x - p.footprints[0].pose.x == pytest.approx(1.0)


def test_plan_is_relative_to_where_the_robot_stands(robot: RobotModel) -> None:
    """From a robot standing at (1, −0.5) facing 0.6 rad, the plan goes along its heading."""
    from runtime.walking import straight

    q0 = robot.q_reference.copy()
    start = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.6), np.array([1.0, -0.5, q0[2]]))
    q0[:7] = pin.SE3ToXYZQUAT(start)
    p = WalkingPattern(robot, straight(0.4, 0.2, 0.8, hold=0.8, settle=0.8), q0, second_stage=False)
    first = {f.side: f.pose for f in p.footprints[:2]}
    last = {f.side: f.pose for f in p.footprints[-2:]}
    heading = np.array([np.cos(0.6), np.sin(0.6)])
    for side in SIDES:
        assert np.dot(last[side].xy - first[side].xy, heading) == pytest.approx(0.4, abs=1e-6)
        assert last[side].yaw == pytest.approx(0.6, abs=1e-6)
    np.testing.assert_allclose(p.q_legs[0], q0[robot.group_q("legs")], atol=1e-8)
    assert _tracking(p, robot)["foot_pos"] < 1e-3


def _sole_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (T,) between two convex quadrilaterals (T, 4, 2) per sample (0: overlap)."""

    def inside(p: np.ndarray, poly: np.ndarray) -> np.ndarray:  # (T, 4) points in poly
        e = np.roll(poly, -1, axis=1) - poly  # (T, 4 edges, 2)
        rel = p[:, :, None, :] - poly[:, None, :, :]  # (T, points, edges, 2)
        side = e[:, None, :, 0] * rel[..., 1] - e[:, None, :, 1] * rel[..., 0]
        return np.all(side >= 0, axis=2) | np.all(side <= 0, axis=2)

    def to_edges(p: np.ndarray, poly: np.ndarray) -> np.ndarray:  # (T,) min point-edge
        a0 = poly[:, None, :, :]
        d = np.roll(poly, -1, axis=1)[:, None, :, :] - a0  # (T, 1, edges, 2)
        rel = p[:, :, None, :] - a0
        u = np.clip(np.sum(rel * d, -1) / np.sum(d * d, -1), 0.0, 1.0)
        return np.linalg.norm(rel - u[..., None] * d, axis=-1).min(axis=(1, 2))

    overlap = inside(a, b).any(axis=1) | inside(b, a).any(axis=1)
    return np.where(overlap, 0.0, np.minimum(to_edges(a, b), to_edges(b, a)))


def test_swing_foot_keeps_clear_of_the_stance_foot_on_turns(
    turning_patterns: list[WalkingPattern], robot: RobotModel
) -> None:
    """The swing foot travels along its offset track: on turns it keeps about the 4 cm gap of
    standing (a straight chord would come within 1 mm of the stance foot on the goal plan)."""
    length, width = robot.profile.feet["left"].size
    local = 0.5 * np.array([[length, width], [-length, width], [-length, -width], [length, -width]])
    for p in turning_patterns:
        soles = {}
        for s in SIDES:
            yaw = np.arctan2(p.feet[s].rotation[:, 1, 0], p.feet[s].rotation[:, 0, 0])
            c, si = np.cos(yaw), np.sin(yaw)
            rot = np.stack([np.stack([c, -si], -1), np.stack([si, c], -1)], -2)  # (T, 2, 2)
            soles[s] = p.feet[s].position[:, None, :2] + np.einsum("tij,kj->tki", rot, local)
        gap = float(_sole_distance(soles["left"], soles["right"]).min())
        assert gap > 0.025, (p.plan.kind, gap)
