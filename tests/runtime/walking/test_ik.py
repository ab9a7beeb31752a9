"""Leg IK with the CoM as a task: exact targets, velocities, failures that say why."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from runtime.robots.model import RobotModel
from runtime.walking import IKError, Side
from runtime.walking.ik import IKTarget, LegIK

SIDES: tuple[Side, Side] = ("left", "right")


def _standing_target(ik: LegIK, q: np.ndarray) -> IKTarget:
    pin.framesForwardKinematics(ik.model, ik.data, q)
    feet = {s: ik.data.oMf[ik.sole[s]].copy() for s in SIDES}
    com = pin.centerOfMass(ik.model, ik.data, q).copy()
    zero6 = np.zeros(6)
    return IKTarget(feet, com, np.eye(3), dict.fromkeys(SIDES, zero6), np.zeros(3), np.zeros(3))


@pytest.fixture(scope="module")
def ik(robot: RobotModel) -> LegIK:
    return LegIK(robot, robot.q_reference)


def test_half_sitting_is_its_own_solution(ik: LegIK, robot: RobotModel) -> None:
    q0 = ik.reduced(robot.q_reference)
    q, v = ik.solve(_standing_target(ik, q0), q0)
    np.testing.assert_allclose(q, q0, atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_shifted_com_moves_the_waist_and_keeps_the_feet(ik: LegIK, robot: RobotModel) -> None:
    q0 = ik.reduced(robot.q_reference)
    base = _standing_target(ik, q0)
    target = IKTarget(
        base.feet,
        base.com + np.array([0.03, 0.04, -0.02]),
        pin.rpy.rpyToMatrix(0.0, 0.0, 0.1),
        base.feet_velocity,
        np.array([0.1, 0.0, 0.0]),
        np.array([0.0, 0.0, 0.2]),
    )
    q, v = ik.solve(target, q0)
    full = ik.full(q)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, full)
    for s in SIDES:
        M = data.oMf[robot.frame_id(f"{s}_sole")]
        assert np.linalg.norm(pin.log6(target.feet[s].actInv(M)).vector) < 1e-8
    np.testing.assert_allclose(pin.centerOfMass(robot.model, data, full), target.com, atol=1e-8)
    np.testing.assert_allclose(data.oMi[1].rotation, target.waist, atol=1e-8)
    # the waist moves more than the CoM: the legs' mass lags behind
    assert abs(q[0] - q0[0]) > 0.03
    # the velocity realises the CoM and waist velocities with the feet still
    J = pin.jacobianCenterOfMass(ik.model, ik.data, q)
    np.testing.assert_allclose(J @ v, target.com_velocity, atol=1e-9)
    np.testing.assert_allclose(v[3:6], target.waist.T @ target.waist_velocity, atol=1e-9)
    for s in SIDES:
        Jf = pin.computeFrameJacobian(ik.model, ik.data, q, ik.sole[s], pin.LOCAL)
        np.testing.assert_allclose(Jf @ v, 0.0, atol=1e-9)


def test_unreachable_foot_raises_with_the_time_and_the_target(ik: LegIK, robot: RobotModel) -> None:
    q0 = ik.reduced(robot.q_reference)
    base = _standing_target(ik, q0)
    far = dict(base.feet)
    far["left"] = pin.SE3(np.eye(3), np.array([0.8, 0.1, 0.0]))
    target = IKTarget(far, base.com, np.eye(3), base.feet_velocity, np.zeros(3), np.zeros(3))
    with pytest.raises(IKError, match=r"t = 2\.500 s"):
        ik.solve(target, q0, t=2.5)


def test_a_solution_outside_the_joint_limits_is_refused(ik: LegIK, robot: RobotModel) -> None:
    q0 = ik.reduced(robot.q_reference)
    base = _standing_target(ik, q0)
    turned = dict(base.feet)
    M = base.feet["left"]
    turned["left"] = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, -0.8), M.translation)  # toe in
    target = IKTarget(turned, base.com, np.eye(3), base.feet_velocity, np.zeros(3), np.zeros(3))
    with pytest.raises(IKError, match=r"leg_left_1_joint.*outside its limits"):
        ik.solve(target, q0)


def test_linear_solve_is_numpys_and_falls_back_to_damped_least_squares() -> None:
    from runtime.walking.ik import _damped_solve

    rng = np.random.default_rng(3)
    for _ in range(50):  # np.linalg.solve's answer (bit for bit only where both BLAS builds
        # take the same kernels: SciPy's and NumPy's OpenBLAS differ on AVX-512)
        J, rhs = rng.standard_normal((18, 18)), rng.standard_normal(18)
        np.testing.assert_allclose(_damped_solve(J, rhs), np.linalg.solve(J, rhs), rtol=1e-9)
    J = rng.standard_normal((18, 18))
    J[5] = 0.0  # singular: a row of zeros, as a lost direction
    x = _damped_solve(J, rhs)
    mu = 1e-6
    np.testing.assert_allclose(x, J.T @ np.linalg.solve(J @ J.T + mu**2 * np.eye(18), rhs))
    assert np.all(np.isfinite(x)) and x.shape == (18,)


def test_convergence_test_is_the_max_norm_and_refuses_nan() -> None:
    from runtime.walking.ik import _within

    rng = np.random.default_rng(5)
    for scale in (1e-10, 3e-10, 1e-9, 1e-8):
        r = scale * rng.standard_normal(18)
        assert _within(r, 1e-9) == (np.abs(r).max() < 1e-9)
    r = np.zeros(18)
    r[7] = -1e-9  # on the bound: outside, as |r| < tol is strict
    assert not _within(r, 1e-9) and _within(np.zeros(18), 1e-9)
    r[7] = np.nan
    assert not _within(r, 1e-9)
