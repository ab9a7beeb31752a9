"""The derived log channels, computed over all rows at once, are the per-row values bit for bit."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from runtime.engine.derived import (
    Pinhole,
    base_from_q,
    in_frame,
    kinematic_zmp,
    project,
    quaternion_of,
)
from runtime.sim.cameras import OPTICAL_TO_MUJOCO

RNG = np.random.default_rng(3)


def _rotations(n: int) -> np.ndarray:
    """Random rotations (n, 3, 3), half of them turned by more than 90° (trace ≤ 0 branch)."""
    out = [pin.Quaternion(*q).normalized().toRotationMatrix() for q in RNG.normal(size=(n, 4))]
    out += [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])]
    return np.array(out)


def test_quaternion_of_is_eigens_in_both_branches():
    R = _rotations(400)
    trace = np.trace(R, axis1=1, axis2=2)
    assert (trace > 0).any() and (trace <= 0).any()
    expected = np.array([pin.Quaternion(m).coeffs() for m in R])
    assert np.array_equal(quaternion_of(R), expected)


def test_base_from_q_is_the_per_tick_base():
    q = RNG.normal(size=(300, 39))
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    expected = []
    for row in q:
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, row[[6, 3, 4, 5]])
        expected.append([*row[:3], *pin.Quaternion(R.reshape(3, 3)).coeffs()])
    assert np.array_equal(base_from_q(q), np.array(expected))
    assert base_from_q(q[:0]).shape == (0, 7)


def test_in_frame_is_position_in_of_each_placement():
    placements = [pin.SE3.Random() for _ in range(200)]
    p = RNG.normal(size=(200, 3))
    expected = np.array(
        [M.rotation.T.dot(x - M.translation) for M, x in zip(placements, p, strict=True)]
    )
    H = np.array([M.homogeneous for M in placements])
    assert np.array_equal(in_frame(H, p), expected)


def _projected_once(pinhole: Pinhole, xmat: np.ndarray, c: np.ndarray, p: np.ndarray) -> list:
    """The per-tick projection: optical frame as sim.camera_frame gives it, then the pinhole."""
    rotation = np.asfortranarray(xmat.reshape(3, 3) @ OPTICAL_TO_MUJOCO)
    X, Y, Z = rotation.T.dot(p - c).tolist()
    if Z <= 1e-3:
        return [np.nan, np.nan]
    u, v = pinhole.cx + pinhole.f * X / Z, pinhole.cy + pinhole.f * Y / Z
    w, h = pinhole.width, pinhole.height
    return [u, v] if -w <= u <= 2 * w and -h <= v <= 2 * h else [np.nan, np.nan]


def test_project_is_the_per_tick_pinhole_with_its_nans():
    pinhole = Pinhole(300.0, 160.0, 120.0, 320, 240)
    n = 500
    xmat = _rotations(n - 3).reshape(-1, 9)
    c = RNG.normal(size=(len(xmat), 3))
    p = c + RNG.normal(size=(len(xmat), 3))
    p[0] = np.nan  # an estimate not there yet
    expected = np.array([_projected_once(pinhole, *args) for args in zip(xmat, c, p, strict=True)])
    got = project(pinhole, xmat, c, p)
    assert np.array_equal(got, expected, equal_nan=True)
    seen = np.isfinite(got[:, 0])
    assert 0 < seen.sum() < len(got) - 1  # some seen, some behind or outside


def test_pinhole_is_a_value():
    with pytest.raises(AttributeError):
        Pinhole(1.0, 0.0, 0.0, 1, 1).f = 2.0  # type: ignore[misc]


def test_kinematic_zmp_is_the_per_tick_one_row_by_row():
    """Each row is needed_zmp of that row's (q, v, a), bit for bit; NaN where the floor would
    have to pull (the robot falling faster than gravity)."""
    from runtime.robots.model import load_robot
    from runtime.sim.kinematic import needed_zmp

    robot = load_robot("talos")
    model = robot.model
    q = np.array(
        [pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)) for _ in range(20)]
    )
    q[:, :3] = RNG.normal(size=(20, 3))
    v, a = RNG.normal(size=(2, 20, model.nv))
    a[-1, :3] = 0.0
    a[-1, 2] = -30.0  # downwards at 30 m/s², the base frame upright
    q[-1, 3:7] = [0.0, 0.0, 0.0, 1.0]
    v[-1] = 0.0
    got = kinematic_zmp(model, model.createData(), q, v, a)
    expected = [needed_zmp(model, robot.create_data(), *row) for row in zip(q, v, a, strict=True)]
    assert got.tobytes() == np.array(expected).tobytes()
    assert np.isnan(got[-1]).all() and np.isfinite(got[:-1]).all()
