"""The multibody ZMP from RNEA agrees with the centroidal-momentum formula."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel
from runtime.walking.multibody import finite_difference_acceleration, multibody_zmp

G = 9.81


def test_rnea_zmp_equals_the_centroidal_formula(robot: RobotModel) -> None:
    """p = c − (z_c m c̈ + (L̇_y, −L̇_x)) / (m (g + c̈_z)), L̇ about the CoM (Kajita's book)."""
    model, data = robot.model, robot.create_data()
    rng = np.random.default_rng(3)
    n, ground = 5, 0.05
    q = np.stack(
        [pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)) for _ in range(n)]
    )
    q[:, :3] = rng.normal(scale=0.3, size=(n, 3))
    v, a = rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))
    zmp = multibody_zmp(model, q, v, a, ground)
    mass = pin.computeTotalMass(model)
    for k in range(n):
        pin.computeCentroidalMomentumTimeVariation(model, data, q[k], v[k], a[k])
        c, f, L = data.com[0], data.dhg.linear, data.dhg.angular
        fz, zc = f[2] + mass * G, c[2] - ground
        expect = (c[0] - (zc * f[0] + L[1]) / fz, c[1] - (zc * f[1] - L[0]) / fz)
        np.testing.assert_allclose(zmp[k], expect, atol=1e-10)


def test_robot_at_rest_has_its_zmp_under_the_com(robot: RobotModel) -> None:
    q = robot.q_reference[None, :]
    zero = np.zeros((1, robot.nv))
    zmp = multibody_zmp(robot.model, q, zero, zero)
    com = pin.centerOfMass(robot.model, robot.create_data(), robot.q_reference)
    np.testing.assert_allclose(zmp[0], com[:2], atol=1e-12)


def test_finite_difference_acceleration_is_exact_on_a_parabola() -> None:
    t = np.arange(0.0, 1.0, 0.01)
    v = np.column_stack((t**2, 3 * t))
    a = finite_difference_acceleration(v, 0.01)
    np.testing.assert_allclose(a[1:-1], np.column_stack((2 * t, np.full_like(t, 3.0)))[1:-1])
