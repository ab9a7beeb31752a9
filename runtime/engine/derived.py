"""Log channels that are pure functions of other logged values, computed over all rows at once.

The log row of a tick (:mod:`runtime.engine.logrow`) stores the raw inputs; these functions make
the derived channels from them when the log is read or saved (:meth:`TickLog.derive
<runtime.io.ticklog.TickLog.derive>`), vectorised over the N rows, with the same floating-point
operations in the same order as the per-tick code did, so the values are the same bit for bit:

* ``base`` (N, 7): the base position and its quaternion (x, y, z, w) from ``q``'s base
  (position, quaternion x, y, z, w): the rotation matrix as MuJoCo's ``mju_quat2Mat`` makes it
  (called per row: its compiled sums use fused multiply-adds that numpy cannot reproduce), then
  the quaternion of that matrix as Eigen's ``Quaternion(Matrix3)`` (pinocchio's
  ``pin.Quaternion``) computes it, Shepperd's method: with the trace τ = m00 + (m11 + m22),

      τ > 0:  s = √(τ + 1),  w = s/2,  (x, y, z) = (m21 − m12, m02 − m20, m10 − m01) · (0.5/s)
      else:   i = argmax of the diagonal (first of ties), j = i+1, k = j+1 (mod 3),
              s = √(m_ii − m_jj − m_kk + 1),  q_i = s/2,  w = (m_kj − m_jk) · (0.5/s),
              q_j = (m_ji + m_ij) · (0.5/s),  q_k = (m_ki + m_ik) · (0.5/s).

* ``pixel_estimate/<camera>/<object>`` (N, 2) px: an estimated centre p projected in the real
  camera (the pinhole model of :mod:`runtime.perception.pinhole`): the optical rotation
  R = R_mujoco · diag(1, −1, −1) (:func:`runtime.sim.cameras.optical_frame`), (X, Y, Z) = Rᵀ(p − c),
  (u, v) = (cx + f·X/Z, cy + f·Y/Z); NaN when Z ≤ 1 mm or (u, v) is far outside the image
  (u ∉ [−w, 2w] or v ∉ [−h, 2h]).

* ``zmp`` (N, 3) m of a kinematic run: the ZMP the motion needs, from the inverse dynamics at
  each row's (q, v, a) (:func:`runtime.sim.kinematic.needed_zmp`, row by row: the same call the
  tick made). It costs ~13 µs a row (RNEA), paid when the log is read or saved, not in the tick.

* ``object/<name>/in/<frame>`` (N, 3) m: an estimate p in a gripper frame of placement
  (R, o): Rᵀ(p − o), as :meth:`ObjectEstimate.position_in
  <runtime.perception.estimate.ObjectEstimate.position_in>` computes it.

The 3 × 3 products are ``np.matmul`` over the stack of rows: numpy hands each row to the same
BLAS routine (gemm, gemv) as the per-row ``@`` and ``ndarray.dot``, so they round alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from runtime.sim.cameras import OPTICAL_TO_MUJOCO
from runtime.sim.kinematic import needed_zmp

__all__ = [
    "Pinhole",
    "base_from_q",
    "in_frame",
    "kinematic_zmp",
    "optical_rotations",
    "project",
    "quaternion_of",
]


@dataclass(frozen=True)
class Pinhole:
    """A camera's pinhole: focal length ``f`` and centre ``cx``, ``cy`` (px), image ``width``
    and ``height`` (px)."""

    f: float
    cx: float
    cy: float
    width: int
    height: int


def quaternion_of(R: np.ndarray) -> np.ndarray:
    """The unit quaternions (N, 4), x, y, z, w, of rotation matrices ``R`` (N, 3, 3), as
    Eigen's ``Quaternion(Matrix3)`` computes each (see the module docstring)."""
    out = np.empty((len(R), 4))
    trace = R[:, 0, 0] + (R[:, 1, 1] + R[:, 2, 2])
    pos = trace > 0
    if pos.any():
        m = R[pos]
        s = np.sqrt(trace[pos] + 1.0)
        out[pos, 3] = 0.5 * s
        s = 0.5 / s
        out[pos, 0] = (m[:, 2, 1] - m[:, 1, 2]) * s
        out[pos, 1] = (m[:, 0, 2] - m[:, 2, 0]) * s
        out[pos, 2] = (m[:, 1, 0] - m[:, 0, 1]) * s
    for n in np.flatnonzero(~pos):  # rare (a base turned by more than 90°): per row
        m = R[n]
        i = 0
        if m[1, 1] > m[0, 0]:
            i = 1
        if m[2, 2] > m[i, i]:
            i = 2
        j, k = (i + 1) % 3, (i + 2) % 3
        s = np.sqrt(m[i, i] - m[j, j] - m[k, k] + 1.0)
        out[n, i] = 0.5 * s
        s = 0.5 / s
        out[n, 3] = (m[k, j] - m[j, k]) * s
        out[n, j] = (m[j, i] + m[i, j]) * s
        out[n, k] = (m[k, i] + m[i, k]) * s
    return out


def base_from_q(q: np.ndarray) -> np.ndarray:
    """The ``base`` channel (N, 7): position (m), then quaternion x, y, z, w, from the
    configurations ``q`` (N, nq) (base position, quaternion x, y, z, w, joints)."""
    wxyz = np.ascontiguousarray(q[:, [6, 3, 4, 5]])  # (N, 4) MuJoCo's order
    R = np.empty((len(q), 9))
    for row, quat in zip(R, wxyz, strict=True):
        mujoco.mju_quat2Mat(row, quat)
    out = np.empty((len(q), 7))
    out[:, :3] = q[:, :3]
    out[:, 3:] = quaternion_of(R.reshape(-1, 3, 3))
    return out


def _transposed(R: np.ndarray) -> np.ndarray:
    """Rᵀ (N, 3, 3) row-major: the memory of each per-row ``R.T`` of a column-major R."""
    return np.ascontiguousarray(R.transpose(0, 2, 1))


def in_frame(placement: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Points ``p`` (N, 3) m, world, in frames of ``placement`` (N, 4, 4) (homogeneous, m):
    Rᵀ(p − o)."""
    Rt = _transposed(placement[:, :3, :3])
    return np.matmul(Rt, (p - placement[:, :3, 3])[:, :, None])[:, :, 0]


def optical_rotations(xmat: np.ndarray) -> np.ndarray:
    """Optical frames' rotations (N, 3, 3) from MuJoCo camera frames ``xmat`` (N, 9), row-major
    (``data.cam_xmat``): R = R_mujoco · diag(1, −1, −1)."""
    return np.matmul(xmat.reshape(-1, 3, 3), OPTICAL_TO_MUJOCO)


def project(pinhole: Pinhole, xmat: np.ndarray, position: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Image points (N, 2) px of the centres ``p`` (N, 3) m in a camera whose MuJoCo frame is
    ``xmat`` (N, 9) at ``position`` (N, 3) m; NaN when behind it or far outside the image."""
    R = optical_rotations(xmat)  # (N, 3, 3)
    Rt = _transposed(R)
    X, Y, Z = np.matmul(Rt, (p - position)[:, :, None])[:, :, 0].T  # (N,) each
    f, cx, cy, w, h = pinhole.f, pinhole.cx, pinhole.cy, pinhole.width, pinhole.height
    with np.errstate(divide="ignore", invalid="ignore"):
        u = cx + f * X / Z
        v = cy + f * Y / Z
    seen = (Z > 1e-3) & (-w <= u) & (u <= 2 * w) & (-h <= v) & (v <= 2 * h)
    out = np.full((len(p), 2), np.nan)
    out[seen, 0] = u[seen]
    out[seen, 1] = v[seen]
    return out


def kinematic_zmp(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """The ZMPs (N, 3) m a kinematic motion needs at the rows (q (N, nq), v (N, nv), a (N, nv)),
    each as :func:`~runtime.sim.kinematic.needed_zmp` computes it (``data``: RNEA's workspace)."""
    out = np.empty((len(q), 3))
    for n in range(len(q)):
        out[n] = needed_zmp(model, data, q[n], v[n], a[n])
    return out
