"""The compiled base estimator equals its own Python (the same loops, run by the interpreter)
and the formulas of runtime.estimation.base written with numpy."""

import math

import numpy as np
import pinocchio as pin
import pytest

from runtime.estimation import base_kernel
from runtime.estimation.attitude import heading, merge_tilt_heading
from runtime.estimation.zmp import zmp_from_wrenches


def inputs(seed):
    rng = np.random.default_rng(seed)

    def pose(spread):
        M = pin.SE3(pin.exp3(rng.normal(0, spread, 3)), rng.normal(0, 0.5, 3))
        return M.homogeneous

    soles = np.stack([pose(0.3), pose(0.3)])
    sensors = np.stack([pose(0.05), pose(0.05)])
    com_b = rng.normal(0, 0.1, 3)
    imu = pin.Quaternion(pin.exp3(rng.normal(0, 0.2, 3))).coeffs().copy()
    wrench = rng.normal(0, 20, (2, 6))
    wrench[:, 2] = rng.uniform(0, 900, 2)
    state = np.zeros(base_kernel.STATE)
    state[0] = rng.integers(0, 2)
    Ra = pin.exp3(np.array([0, 0, rng.uniform(-3, 3)]) + rng.normal(0, 0.01, 3))
    state[1:10], state[10:13] = Ra.ravel(), rng.normal(0, 1, 3)
    state[13:16], state[16:19], state[19], state[20] = rng.normal(0, 1, 3), 0.1, 0.0, 1.0
    params = np.zeros(base_kernel.PARAMS)
    params[:9] = pin.exp3(rng.normal(0, 0.1, 3)).ravel()
    params[9:13] = (0.6, 0.0, 40.0, 10.0)
    return soles, sensors, com_b, imu, wrench, state, params


@pytest.mark.parametrize("seed", range(30))
def test_the_compiled_kernel_is_its_python_and_the_numpy_formulas(seed):
    soles, sensors, com_b, imu, wrench, state, params = inputs(seed)
    before = state.copy()
    out, out_py = np.empty(base_kernel.OUT), np.empty(base_kernel.OUT)
    s1, s2 = state.copy(), state.copy()
    k = base_kernel.kinematic_inertial(soles, sensors, com_b, imu, wrench, s1, params, 0.005, out)
    k_py = base_kernel.kinematic_inertial.py_func(
        soles, sensors, com_b, imu, wrench, s2, params, 0.005, out_py
    )
    assert k == k_py
    assert np.allclose(out, out_py, atol=1e-12, equal_nan=True)
    assert np.allclose(s1, s2, atol=1e-12)
    # the numpy formulas of runtime.estimation.base
    a = int(before[0])
    o = 1 - a
    R_imu = pin.Quaternion(imu).toRotationMatrix() @ params[:9].reshape(3, 3).T
    R_a, p_a = before[1:10].reshape(3, 3), before[10:13]

    def base(R_a, p_a, sole):
        R_b = merge_tilt_heading(R_imu, heading(R_a @ sole[:3, :3].T))
        return R_b, p_a - R_b @ sole[:3, 3]

    R_b, p_b = base(R_a, p_a, soles[a])
    load = wrench[:, 2]
    if load.sum() > params[11] and load[o] > params[9] * load.sum():
        assert k == 1 and int(s1[0]) == o
        p_o = p_b + R_b @ soles[o][:3, 3]
        p_o[2] = params[10]
        R_b, p_b = base(R_b @ soles[o][:3, :3], p_o, soles[o])
    else:
        assert k == 0 and int(s1[0]) == a
    assert np.allclose(out[:3], p_b, atol=1e-12)
    assert np.allclose(out[16:25].reshape(3, 3), R_b, atol=1e-12)
    assert np.allclose(pin.Quaternion(out[3:7]).toRotationMatrix(), R_b, atol=1e-12)
    assert np.allclose(out[7:10], R_b @ com_b + p_b, atol=1e-12)
    poses = [
        (R_b @ (soles[f] @ sensors[f])[:3, :3], p_b + R_b @ (soles[f] @ sensors[f])[:3, 3])
        for f in range(2)
    ]
    zmp = zmp_from_wrenches((*poses[f], wrench[f, :3], wrench[f, 3:]) for f in range(2))
    assert np.allclose(out[10:13], zmp, atol=1e-9, equal_nan=True)
    alpha = 1.0 - math.exp(-2.0 * math.pi * 10.0 * 0.005)
    velocity = before[16:19] + alpha * ((p_b - before[13:16]) / 0.005 - before[16:19])
    assert np.allclose(out[13:16], R_b.T @ velocity, atol=1e-9)
