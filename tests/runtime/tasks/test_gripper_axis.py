"""The gripper-axis task: evaluate's e is error()'s, bit for bit, and J is L_θ·J^local."""

import numpy as np

from runtime.robots.sampling import random_configuration
from runtime.robots.state import KinematicState
from runtime.tasks.base import make_task
from runtime.tasks.position import object_in_frame


def test_evaluate_gives_the_error_bits_and_eq_22(robot, world_around):
    task = make_task("gripper_axis", robot, gripper="right_gripper", object="cube")
    rng = np.random.default_rng(8)
    for _ in range(5):
        state = KinematicState(robot, random_configuration(robot, rng), "right")
        world = world_around(state)
        e, J = task.evaluate(state, world)
        assert e.shape == (2,)
        assert e.tobytes() == task.error(state, world).tobytes()
        X, Y, Z = object_in_frame(state, task._frame, world.object_position("cube"))
        assert e.tobytes() == np.array([X, Y]).tobytes()
        L = np.array([[-1.0, 0.0, 0.0, 0.0, -Z, Y], [0.0, -1.0, 0.0, Z, 0.0, -X]])
        np.testing.assert_array_equal(J, L @ state.jacobian(task._frame, "local"))
