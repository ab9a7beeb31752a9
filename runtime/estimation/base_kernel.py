"""The base estimator's arithmetic, compiled (numba): one call per control tick.

:class:`runtime.estimation.base.BaseEstimator` gathers what Pinocchio computes (the soles'
placements in the base frame at the encoders' joints, the CoM in the base frame) and what the
sensors read; :func:`kinematic_inertial` does the rest, the formulas of
:mod:`runtime.estimation.base` (its docstring has the math): the IMU's orientation of the base
R_imu = ʷR_i·ᵇR_iᵀ, the heading of the anchored legs R_kin = ʷR_a·ᵇR_aᵀ, the merge
ʷR_b = Rz(ψ(R_kin) − ψ(R_imu))·R_imu, the base ʷp_b = ʷp_a − ʷR_b·ᵇp_a; the anchor's hand-over
to the other foot once it carries more than ``share`` of the load (its pose where the estimate
has it, at the floor's height); the CoM and the ZMP of the soles' sensors in the world
(:mod:`runtime.estimation.zmp`'s formula); the low-passed velocity of ʷp_b.

Why compiled: the same arithmetic in numpy is some thirty calls on 3-vectors and 3 × 3
matrices, each mostly Python overhead (40 µs per tick against a kinematic tick of ~400 µs);
compiled it is one call. Written as plain loops on floats, it runs as Python too
(``kinematic_inertial.py_func``): tests/runtime/estimation/test_base_kernel.py checks that the
two agree, and test_base.py the estimator against Pinocchio's own kinematics.

Layouts (float64, C-contiguous): ``soles`` (2, 4, 4) each foot's sole in the base frame, in the
profile's order of the feet; ``sensors`` (2, 4, 4) each foot's force sensor in its sole's frame;
``wrench`` (2, 6) each sensor's force (3) and torque (3) in its axes; ``state`` (STATE,) the
anchor's index, ʷR_a (9, row-major), ʷp_a (3), the last ʷp_b (3), the filtered velocity (3),
the last time and whether there is one; ``params`` (PARAMS,) ᵇR_i (9, row-major), the share,
the floor's height, the least load (N) and the velocity cutoff (Hz); ``out`` (OUT,) ʷp_b (3),
the quaternion (x, y, z, w) of ʷR_b, the CoM (3), the ZMP (3), the base's velocity in its axes
(3) and ʷR_b (9, row-major).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["OUT", "PARAMS", "STATE", "kinematic_inertial", "prepare_kernel"]

STATE, PARAMS, OUT = 21, 13, 25


@njit(cache=True, error_model="numpy", nogil=True)
def kinematic_inertial(
    soles: np.ndarray,
    sensors: np.ndarray,
    com_b: np.ndarray,
    imu: np.ndarray,
    wrench: np.ndarray,
    state: np.ndarray,
    params: np.ndarray,
    t: float,
    out: np.ndarray,
) -> int:  # pragma: no cover - compiled
    """One update (module docstring); returns 1 when the anchor passed to the other foot."""
    x, y, z, w = imu[0], imu[1], imu[2], imu[3]
    Ri = np.empty((3, 3))  # ʷR_i
    Ri[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    Ri[0, 1] = 2.0 * (x * y - w * z)
    Ri[0, 2] = 2.0 * (x * z + w * y)
    Ri[1, 0] = 2.0 * (x * y + w * z)
    Ri[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    Ri[1, 2] = 2.0 * (y * z - w * x)
    Ri[2, 0] = 2.0 * (x * z - w * y)
    Ri[2, 1] = 2.0 * (y * z + w * x)
    Ri[2, 2] = 1.0 - 2.0 * (x * x + y * y)
    R_imu = np.zeros((3, 3))  # ʷR_i·ᵇR_iᵀ
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += Ri[i, k] * params[3 * j + k]
            R_imu[i, j] = s
    psi_imu = math.atan2(R_imu[1, 0], R_imu[0, 0])
    switched = 0
    Rb = np.empty((3, 3))
    pb = np.empty(3)
    for attempt in range(2):
        a = int(state[0])
        # R_kin = ʷR_a·ᵇR_aᵀ: its first column's x and y give the legs' heading
        c0 = 0.0
        c1 = 0.0
        for k in range(3):
            c0 += state[1 + k] * soles[a, 0, k]
            c1 += state[4 + k] * soles[a, 0, k]
        turn = math.atan2(c1, c0) - psi_imu
        ct, st = math.cos(turn), math.sin(turn)
        for j in range(3):
            Rb[0, j] = ct * R_imu[0, j] - st * R_imu[1, j]
            Rb[1, j] = st * R_imu[0, j] + ct * R_imu[1, j]
            Rb[2, j] = R_imu[2, j]
        for i in range(3):
            s = 0.0
            for k in range(3):
                s += Rb[i, k] * soles[a, k, 3]
            pb[i] = state[10 + i] - s
        if attempt == 1:
            break
        # the anchor passes to the other foot once it carries more than the share of the load
        o = 1 - a
        la, lo = wrench[a, 2], wrench[o, 2]
        total = la + lo
        if not (total > params[11] and lo > params[9] * total):
            break
        for i in range(3):
            for j in range(3):
                s = 0.0
                for k in range(3):
                    s += Rb[i, k] * soles[o, k, j]
                state[1 + 3 * i + j] = s
            s = 0.0
            for k in range(3):
                s += Rb[i, k] * soles[o, k, 3]
            state[10 + i] = pb[i] + s
        state[12] = params[10]  # on the floor
        state[0] = o
        switched = 1
    # outputs: the base, its quaternion, the CoM, the ZMP
    for i in range(3):
        out[i] = pb[i]
        s = 0.0
        for k in range(3):
            s += Rb[i, k] * com_b[k]
        out[7 + i] = s + pb[i]
        for j in range(3):
            out[16 + 3 * i + j] = Rb[i, j]
    trace = Rb[0, 0] + Rb[1, 1] + Rb[2, 2]
    if trace > 0.0:  # the quaternion of a rotation matrix (Shepperd's branches)
        s = 0.5 / math.sqrt(trace + 1.0)
        qw, qx = 0.25 / s, (Rb[2, 1] - Rb[1, 2]) * s
        qy, qz = (Rb[0, 2] - Rb[2, 0]) * s, (Rb[1, 0] - Rb[0, 1]) * s
    elif Rb[0, 0] > Rb[1, 1] and Rb[0, 0] > Rb[2, 2]:
        s = 2.0 * math.sqrt(1.0 + Rb[0, 0] - Rb[1, 1] - Rb[2, 2])
        qw, qx = (Rb[2, 1] - Rb[1, 2]) / s, 0.25 * s
        qy, qz = (Rb[0, 1] + Rb[1, 0]) / s, (Rb[0, 2] + Rb[2, 0]) / s
    elif Rb[1, 1] > Rb[2, 2]:
        s = 2.0 * math.sqrt(1.0 + Rb[1, 1] - Rb[0, 0] - Rb[2, 2])
        qw, qx = (Rb[0, 2] - Rb[2, 0]) / s, (Rb[0, 1] + Rb[1, 0]) / s
        qy, qz = 0.25 * s, (Rb[1, 2] + Rb[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + Rb[2, 2] - Rb[0, 0] - Rb[1, 1])
        qw, qx = (Rb[1, 0] - Rb[0, 1]) / s, (Rb[0, 2] + Rb[2, 0]) / s
        qy, qz = (Rb[1, 2] + Rb[2, 1]) / s, 0.25 * s
    if qw < 0.0:  # the hemisphere of w ≥ 0
        qx, qy, qz, qw = -qx, -qy, -qz, -qw
    out[3], out[4], out[5], out[6] = qx, qy, qz, qw
    # the ZMP: each sensor's world pose ʷR_b·ᵇT_sole·ˢᵒˡᵉT_sensor, its wrench in the world
    Nx = 0.0
    Ny = 0.0
    Fz = 0.0
    for f in range(2):
        Rs = np.zeros((3, 3))  # sensor axes in the base: ᵇR_sole·R_offset
        ps = np.zeros(3)
        for i in range(3):
            s = soles[f, i, 3]
            for k in range(3):
                s += soles[f, i, k] * sensors[f, k, 3]
                for j in range(3):
                    Rs[i, j] += soles[f, i, k] * sensors[f, k, j]
            ps[i] = s
        fw = np.zeros(3)
        nw = np.zeros(3)
        pw = np.zeros(3)
        for i in range(3):
            fb = 0.0
            nb = 0.0
            for k in range(3):
                fb += Rs[i, k] * wrench[f, k]
                nb += Rs[i, k] * wrench[f, 3 + k]
            for r in range(3):  # to the world: ʷR_b times the base-axes vectors
                fw[r] += Rb[r, i] * fb
                nw[r] += Rb[r, i] * nb
                pw[r] += Rb[r, i] * ps[i]
        for r in range(3):
            pw[r] += pb[r]
        Nx += pw[1] * fw[2] - pw[2] * fw[1] + nw[0]
        Ny += pw[2] * fw[0] - pw[0] * fw[2] + nw[1]
        Fz += fw[2]
    if Fz > 1e-6:
        out[10], out[11], out[12] = -Ny / Fz, Nx / Fz, 0.0
    else:
        out[10], out[11], out[12] = math.nan, math.nan, math.nan
    # the velocity: the low-passed change of ʷp_b, in the base's axes
    if state[20] > 0.0 and t > state[19]:
        dt = t - state[19]
        alpha = 1.0 - math.exp(-2.0 * math.pi * params[12] * dt)
        for i in range(3):
            state[16 + i] += alpha * ((pb[i] - state[13 + i]) / dt - state[16 + i])
    for i in range(3):
        state[13 + i] = pb[i]
        s = 0.0
        for k in range(3):
            s += Rb[k, i] * state[16 + k]
        out[13 + i] = s
    state[19] = t
    state[20] = 1.0
    return switched


def prepare_kernel() -> None:
    """Load (or compile, the first time on a machine) :func:`kinematic_inertial` with the
    signature the estimator calls it with."""
    eye = np.zeros((2, 4, 4))
    eye[:, 0, 0] = eye[:, 1, 1] = eye[:, 2, 2] = eye[:, 3, 3] = 1.0
    state = np.zeros(STATE)
    state[1], state[5], state[9] = 1.0, 1.0, 1.0
    params = np.zeros(PARAMS)
    params[0], params[4], params[8], params[9] = 1.0, 1.0, 1.0, 0.6
    imu = np.array([0.0, 0.0, 0.0, 1.0])
    kinematic_inertial(
        eye, eye.copy(), np.zeros(3), imu, np.zeros((2, 6)), state, params, 0.0, np.zeros(OUT)
    )
