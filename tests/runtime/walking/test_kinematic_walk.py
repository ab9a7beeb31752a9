"""Talos walks a straight plan kinematically: leg references integrated, support sole fixed.

Each tick (dt = 5 ms): q_leg ← q_leg + dt (q̇_leg* + λ (q_leg* − q_leg)) with λ = 10 /s (the
walk task, eq. 5-6, alone), then the base is placed so that the support sole keeps its world
pose (when the support foot changes, the new one is frozen where it is). The upper body stays at
half-sitting. The feet must end where the plan put them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel
from runtime.walking import WalkingPattern

LAMBDA = 10.0  # 1/s


def _walk(pattern: WalkingPattern, robot: RobotModel) -> dict[str, Any]:
    model, data = robot.model, robot.create_data()
    legs = robot.group_q("legs")
    sole = {s: robot.frame_id(f"{s}_sole") for s in ("left", "right")}
    q = robot.q_reference.copy()
    pin.framesForwardKinematics(model, data, q)
    current = pattern.leg_reference(0.0).support_foot
    anchor = data.oMf[sole[current]].copy()
    landed: dict[int, np.ndarray] = {}
    worst_joint, dt = 0.0, pattern.dt
    n = pattern.t.size + 100  # and 0.5 s past the end of the plan
    for k in range(n):
        ref = pattern.leg_reference(k * dt)
        if ref.support_foot != current:  # the new support sole stays where it is now
            pin.framesForwardKinematics(model, data, q)
            current, anchor = ref.support_foot, data.oMf[sole[ref.support_foot]].copy()
        worst_joint = max(worst_joint, float(np.abs(q[legs] - ref.q).max()))
        q[legs] += dt * (ref.qdot + LAMBDA * (ref.q - q[legs]))
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3.Identity())
        pin.framesForwardKinematics(model, data, q)
        base = anchor * data.oMf[sole[current]].inverse()
        q[:7] = pin.SE3ToXYZQUAT(base)
        t_next = (k + 1) * dt
        for i, st in enumerate(pattern.steps):
            if i not in landed and t_next >= st.t_land:
                pin.framesForwardKinematics(model, data, q)
                landed[i] = data.oMf[sole[st.side]].translation.copy()
    pin.framesForwardKinematics(model, data, q)
    feet = {s: data.oMf[sole[s]].copy() for s in sole}
    com = pin.centerOfMass(model, data, q).copy()
    return {"feet": feet, "com": com, "landed": landed, "worst_joint": worst_joint}


def test_kinematic_walk_lands_every_step_where_the_plan_says(
    straight_pattern: WalkingPattern, robot: RobotModel
) -> None:
    p = straight_pattern
    out = _walk(p, robot)
    # q̇_leg* is the rate over the next tick, so Euler integration tracks the table exactly
    assert out["worst_joint"] < 1e-6  # rad
    landed = out["landed"]
    assert isinstance(landed, dict) and len(landed) == len(p.steps)
    for i, st in enumerate(p.steps):
        where = landed[i]
        assert np.linalg.norm(where[:2] - st.pose.xy) < 1e-3, (i, where, st.pose)
        assert abs(where[2] - p.feet[st.side].position[0, 2]) < 1e-3  # on the ground
    feet = out["feet"]
    assert isinstance(feet, dict)
    last = {st.side: st.pose for st in p.steps[-2:]}
    for side, M in feet.items():
        assert np.linalg.norm(M.translation[:2] - last[side].xy) < 1e-3
        roll, pitch, yaw = pin.rpy.matrixToRpy(M.rotation)
        assert max(abs(roll), abs(pitch), abs(yaw - last[side].yaw)) < 0.01  # flat, heading
    com = out["com"]
    assert isinstance(com, np.ndarray)
    assert np.linalg.norm(com - p.com[-1]) < 1e-3  # the full-model CoM ends as planned
