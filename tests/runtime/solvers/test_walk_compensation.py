"""Paper eq. (7)-(12): with (e_walk, e_up) in the stack, eq. (1) gives the legs the walk's
velocity and the upper body exactly the compensating law of eq. (8)."""

import numpy as np
import pytest

from runtime.robots.model import load_robot
from runtime.robots.sampling import random_configuration
from runtime.robots.state import KinematicState
from runtime.solvers import nullspace_solve
from runtime.tasks import StaticWorld, make_task
from runtime.walking import LegReference


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


UPPER_TASKS = {
    "center": {"object": "ball", "camera": "left"},
    "gripper_axis": {"gripper": "right_gripper", "object": "ball"},
    "position": {"frame": "right_gripper", "target": "ball"},
}


@pytest.mark.parametrize("foot", ["left", "right"])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("kind", sorted(UPPER_TASKS))
def test_stack_walk_then_up_equals_eq_8(robot, kind, seed, foot):
    rng = np.random.default_rng(seed)
    q = random_configuration(robot, seed, spread=0.3)
    state = KinematicState(robot, q, foot)
    cam = state.placement("left")
    ball = cam.translation + cam.rotation @ np.array([0.05, 0.1, 0.9])
    legs = LegReference(
        state.group_positions("legs") + rng.normal(0, 0.02, 12), rng.normal(0, 0.5, 12), foot, foot
    )
    world = StaticWorld({"ball": ball}, {"path": legs})
    walk = make_task("walk", robot, plan="path")
    up = make_task(kind, robot, **UPPER_TASKS[kind])
    e_w, J_w = walk.evaluate(state, world)
    e_u, J_u = up.evaluate(state, world)
    v_w = walk.reference(state, world, 10.0, e_w)  # ė*_walk, with the pattern's feed-forward
    v_u = up.reference(state, world, 3.0, e_u)

    qdot = nullspace_solve([(J_w, v_w), (J_u, v_u)])

    leg, upper = slice(0, 12), slice(12, 30)
    np.testing.assert_allclose(qdot[leg], v_w, atol=1e-10)  # q̇_leg = ė_walk, eq. (12)
    eq8 = np.linalg.pinv(J_u[:, upper]) @ (v_u - J_u[:, leg] @ qdot[leg])
    np.testing.assert_allclose(qdot[upper], eq8, atol=1e-9)
    # the upper-body task gets exactly its reference although the legs move under it
    assert np.abs(J_u[:, leg] @ qdot[leg]).max() > 1e-3
    np.testing.assert_allclose(J_u @ qdot, v_u, atol=1e-9)
