"""The ZMP of the multibody model, from inverse dynamics (Pinocchio's RNEA).

With the robot's motion (q, v, a), the recursive Newton-Euler algorithm gives the free-flyer
"joint" wrench (f, n): the total contact wrench the ground must supply (gravity included),
expressed in the base frame about the base origin. In the world, about the point o = (0, 0, z₀)
of the ground plane z = z₀::

    f_w = R f,     n_o = R n + (p_base − o) × f_w

and the ZMP on the ground is where the horizontal moment vanishes (Vukobratović; Kajita 2003, §IV)::

    p_x = −n_o,y / f_w,z,     p_y = n_o,x / f_w,z

This is the ZMP the real (multibody) robot produces when it moves as planned; Kajita's second
preview stage feeds its difference from the cart-table ZMP back into the CoM reference.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["finite_difference_acceleration", "multibody_zmp"]


def multibody_zmp(
    model: pin.Model,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ground_z: float = 0.0,
) -> np.ndarray:
    """The multibody ZMP (T, 2) (m) of the motion q (T, nq), v (T, nv), a (T, nv)."""
    data = model.createData()
    out = np.empty((q.shape[0], 2))
    o = np.array([0.0, 0.0, ground_z])
    for k in range(q.shape[0]):
        tau = pin.rnea(model, data, q[k], v[k], a[k])
        base = pin.XYZQUATToSE3(q[k, :7])  # rnea does not update data.oMi
        R = base.rotation  # (3, 3)
        fx, fy, fz = R.dot(tau[:3]).tolist()  # scalars as floats: the same IEEE arithmetic
        rx, ry, rz = (base.translation - o).tolist()
        n = R.dot(tau[3:6]).tolist()
        nx = n[0] + ry * fz - rz * fy  # n + r × f, the x and y rows
        ny = n[1] + rz * fx - rx * fz
        out[k] = (-ny / fz, nx / fz)
    return out


def finite_difference_acceleration(v: np.ndarray, dt: float) -> np.ndarray:
    """a (T, nv) from v (T, nv) sampled every dt (s): central differences, one-sided at the
    ends. For a free-flyer base v holds the body twist, and a its time derivative, as RNEA
    expects."""
    return np.gradient(v, dt, axis=0)
