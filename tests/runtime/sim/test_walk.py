"""Dynamic walking with the walking pattern's leg references alone (upper body at half-sitting).

A ``straight`` plan of 10 steps of 0.2 m (plus the closing step): Talos must not fall, and each
foot must land within 2 cm of its planned footprint (measured 0.1 s after touch-down).
"""

import math

import numpy as np
import pytest
from sim_helpers import half_sitting

from runtime.sim import Simulation
from runtime.walking import WalkingPattern, straight


@pytest.mark.slow
def test_walks_ten_steps_and_lands_on_the_plan(robot):
    pattern = WalkingPattern(robot, straight(length=2.0, step=0.2, period=0.8))
    assert len(pattern.steps) == 11
    sim = Simulation(robot, mode="dynamic")
    sim.reset()
    q = half_sitting(sim)
    qdot = np.zeros_like(q)
    legs = [sim.controlled.index(j) for j in robot.profile.joint_groups["legs"]]
    checks = sorted(((s.t_land + 0.1, s) for s in pattern.steps), key=lambda c: c[0])
    errors = []
    while sim.t < pattern.duration - 1e-9:
        ref = pattern.leg_reference(sim.t + sim.control_dt)
        q[legs], qdot[legs] = ref.q, ref.qdot
        sim.step(q, velocities=qdot, support=ref.support, support_foot=ref.support_foot)
        assert not sim.fell(), f"fell at t = {sim.t:.2f} s"
        while checks and sim.t >= checks[0][0] - 1e-9:
            step = checks.pop(0)[1]
            sole = sim.world.frame_pose(robot.profile.feet[step.side].frame)
            yaw = math.atan2(sole.rotation[1, 0], sole.rotation[0, 0])
            errors.append(
                (
                    math.hypot(
                        sole.translation[0] - step.pose.x, sole.translation[1] - step.pose.y
                    ),
                    abs(yaw - step.pose.yaw),
                )
            )
    assert not checks
    position, yaw = np.array(errors).T
    assert position.max() < 0.02, position
    assert yaw.max() < math.radians(3.0), yaw
    assert sim.base_pose.translation[0] > 1.9  # it really walked the 2 m
