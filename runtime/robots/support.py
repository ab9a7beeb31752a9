"""Moving the controlled joints while the support sole stays where it is on the ground.

This is the motion the support-fixed Jacobians of :mod:`runtime.robots.state` linearise: the
joint angles change and the free-flyer base is re-placed so that the support sole keeps its world
pose. The kinematic simulation mode and the finite-difference tests both use it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel
from runtime.robots.state import SupportFoot, controlled_v

__all__ = ["integrate_support_fixed", "place_base_on_support"]


def place_base_on_support(
    robot: RobotModel,
    q: np.ndarray,
    support_foot: SupportFoot,
    sole_in_world: pin.SE3,
    data: pin.Data | None = None,
) -> np.ndarray:
    """Return q (nq,) with the base moved so the ``support_foot`` sole is at ``sole_in_world``.

    The joint angles are kept; only the base position (m) and quaternion (x, y, z, w) change:
    ``oMb' = oMs* · (oMs)⁻¹ · oMb`` with ``oMs`` the sole pose that ``q`` gives. ``data``: a
    ``pin.Data`` to compute into (scratch; creating one costs ~0.2 ms).
    """
    data = robot.create_data() if data is None else data
    pin.framesForwardKinematics(robot.model, data, q)
    sole = robot.frame_id(robot.profile.feet[support_foot].frame)
    oMb = pin.XYZQUATToSE3(q[:7])
    oMb_new = sole_in_world * data.oMf[sole].inverse() * oMb
    out = np.array(q, dtype=float)
    out[:7] = pin.SE3ToXYZQUAT(oMb_new)
    return out


def integrate_support_fixed(
    robot: RobotModel,
    q: np.ndarray,
    qdot: np.ndarray,
    dt: float,
    support_foot: SupportFoot,
    data: pin.Data | None = None,
) -> np.ndarray:
    """Configuration (nq,) after moving the controlled joints at ``qdot`` (nc,) rad/s for ``dt`` s.

    The support sole keeps its world pose; joints outside the controlled group do not move.
    Exact for any step (the base is re-placed, not integrated), so it does not drift. ``data``:
    a scratch ``pin.Data`` (it is overwritten).
    """
    data = robot.create_data() if data is None else data
    pin.framesForwardKinematics(robot.model, data, q)
    sole_pose = data.oMf[robot.frame_id(robot.profile.feet[support_foot].frame)].copy()
    v = np.zeros(robot.nv)
    v[controlled_v(robot)] = qdot
    moved = pin.integrate(robot.model, q, v * dt)  # joint angles move; base moves in its frame
    return place_base_on_support(robot, moved, support_foot, sole_pose, data)
