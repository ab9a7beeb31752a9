"""The paper's whole stack in closed loop (kinematic, support foot fixed): every task converges,
the gripper reaches the ball, and the joints stay inside their limits, with either solver."""

import numpy as np
import pytest

from runtime.limits import controlled_limits
from runtime.robots.state import KinematicState
from runtime.robots.support import integrate_support_fixed
from runtime.stack import ControllerConfig, Stack, StackController
from runtime.tasks import StaticWorld
from runtime.tasks.paper import PAPER_GAINS, PAPER_STACK, paper_tasks
from runtime.walking import LegReference


@pytest.mark.parametrize("solver", ["nullspace", "hqp"])
def test_paper_stack_converges_and_reaches_the_ball(robot, solver):
    config = ControllerConfig(solver=solver, smooth_rate=10.0, joint_limit_gain=1.0)
    ctrl = StackController(robot, paper_tasks(robot), PAPER_GAINS, config)
    q = robot.q_reference.copy()
    start = KinematicState(robot, q, "right")
    ball = start.position("right_shoulder") + np.array([0.45, -0.1, -0.1])
    legs = start.group_positions("legs")
    world_legs = {"path": LegReference(legs, np.zeros(12), "double", "right")}
    stack = Stack(PAPER_STACK)
    dt = 0.005
    data, scratch = robot.create_data(), robot.create_data()
    limits = controlled_limits(robot)
    first = None
    for k in range(700):
        state = KinematicState(robot, q, "right", data)
        out = ctrl.step(stack, state, StaticWorld({"ball": ball}, world_legs, time=k * dt))
        first = first or {n: float(np.linalg.norm(e)) for n, e in out.errors.items()}
        q = integrate_support_fixed(robot, q, out.qdot, dt, "right", scratch)
        qc = q[robot.group_q("controlled")]
        assert np.all(qc >= limits.lower - 1e-9) and np.all(qc <= limits.upper + 1e-9)
    last = {n: float(np.linalg.norm(e)) for n, e in out.errors.items()}
    assert first["e_G"] > 1.0 and first["e_3D"] > 0.5  # far from every goal at the start
    for name in ("e_G", "e_theta", "e_3D", "e_chest"):
        assert last[name] < 1e-3, (name, last[name])
    assert last["e_vert"] < 5e-3
    grip = KinematicState(robot, q, "right").position("right_gripper")
    assert np.linalg.norm(grip - ball) < 1e-3
