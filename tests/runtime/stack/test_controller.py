"""The controller: eq. (4)'s joint-limit term lives in the last null space; the QP keeps bounds."""

import numpy as np
import pytest

from runtime.limits import controlled_limits, velocity_bounds
from runtime.robots.state import KinematicState
from runtime.stack import ControllerConfig, Stack, StackController, StackError
from runtime.tasks.paper import PAPER_GAINS, PAPER_STACK, paper_tasks, paper_world


@pytest.fixture(scope="module")
def scene(robot):
    state = KinematicState(robot, robot.q_reference, "right")
    ball = state.position("right_gripper") + np.array([0.3, 0.02, 0.05])
    return state, paper_world(state, ball=ball)


def test_joint_limit_term_does_not_disturb_any_task(robot, scene):
    state, world = scene
    tasks = paper_tasks(robot)
    stack = Stack(PAPER_STACK[:4])
    free = StackController(robot, tasks, PAPER_GAINS).step(stack, state, world)
    config = ControllerConfig(joint_limit_gain=2.0)
    avoid = StackController(robot, tasks, PAPER_GAINS, config).step(stack, state, world)
    assert np.abs(avoid.joint_limits).max() > 1e-3  # the shoulder rolls are in their band
    for name in stack:
        J = tasks[name].jacobian(state, world)
        np.testing.assert_allclose(J @ avoid.qdot, J @ free.qdot, atol=1e-9)
    # it moves the joints that are beyond their thresholds away from the limits
    limits = controlled_limits(robot)
    g = limits.gradient(state.q[robot.group_q("controlled")])
    assert float(g @ avoid.joint_limits) < 0.0


def test_contributions_sum_to_the_velocity(robot, scene):
    state, world = scene
    ctrl = StackController(robot, paper_tasks(robot), PAPER_GAINS)
    out = ctrl.step(Stack(PAPER_STACK), state, world)
    total = sum(out.contributions.values()) + out.joint_limits + out.continuity
    np.testing.assert_allclose(total, out.qdot, atol=1e-12)
    assert out.ranks["e_walk"] == 12 and out.ranks["e_3D"] == 1  # e_θ already fixes X_o, Y_o


def test_hqp_controller_keeps_velocity_bounds(robot, scene):
    state, world = scene
    config = ControllerConfig(solver="hqp", joint_limit_gain=1.0, smooth_rate=10.0)
    ctrl = StackController(robot, paper_tasks(robot), PAPER_GAINS, config)
    out = ctrl.step(Stack(PAPER_STACK), state, world)
    lower, upper = velocity_bounds(state.q[robot.group_q("controlled")], ctrl.limits, config.dt)
    assert np.all(out.qdot >= lower - 1e-12) and np.all(out.qdot <= upper + 1e-12)
    plain = StackController(robot, paper_tasks(robot), PAPER_GAINS, ControllerConfig(damping=0))
    unbounded = plain.step(Stack(PAPER_STACK), state, world).qdot
    assert np.any(unbounded > upper) or np.any(unbounded < lower)  # the bounds did bind


def test_unknown_tasks_in_the_stack(robot, scene):
    state, world = scene
    ctrl = StackController(robot, paper_tasks(robot), PAPER_GAINS)
    with pytest.raises(StackError, match="unknown tasks e_nope"):
        ctrl.step(Stack(("e_walk", "e_nope")), state, world)
    with pytest.raises(StackError, match="no task 'e_x'"):
        ctrl.set_gain("e_x", 1.0)


def test_the_qp_path_decomposes_eq1_only_when_asked_and_as_the_nullspace_path(robot, scene):
    state, world = scene
    tasks = paper_tasks(robot)
    hqp = ControllerConfig(solver="hqp", joint_limit_gain=1.0)
    out = StackController(robot, tasks, PAPER_GAINS, hqp).step(Stack(PAPER_STACK), state, world)
    assert out.decomposition._solution is None  # not computed for q̇
    plain = ControllerConfig(joint_limit_gain=1.0)
    ref = StackController(robot, tasks, PAPER_GAINS, plain).step(Stack(PAPER_STACK), state, world)
    for name in PAPER_STACK:
        assert out.contributions[name].tobytes() == ref.contributions[name].tobytes()
    assert out.ranks == ref.ranks
    assert out.joint_limits.tobytes() == ref.joint_limits.tobytes()


def test_repeated_ticks_with_constant_levels_match_a_fresh_controller(robot, scene):
    """The controller's SVD cache changes nothing: each tick equals a new controller's."""
    state, world = scene
    tasks = paper_tasks(robot)
    kept = StackController(robot, tasks, PAPER_GAINS)
    for _ in range(3):
        again = kept.step(Stack(PAPER_STACK), state, world)
    fresh = StackController(robot, tasks, PAPER_GAINS)
    fresh.step(Stack(PAPER_STACK), state, world)
    first = fresh.step(Stack(PAPER_STACK), state, world)
    assert again.qdot.tobytes() == first.qdot.tobytes()


class _RuleWorld:
    """A world whose rules already read some errors this tick (as the engine's does)."""

    def __init__(self, world, known):
        self._world = world
        self.known_errors = known

    def __getattr__(self, name):
        return getattr(self._world, name)


def test_errors_a_rule_read_are_reused_and_the_step_is_the_same(robot, scene):
    state, world = scene
    tasks = paper_tasks(robot)
    stack = Stack(PAPER_STACK)
    plain = StackController(robot, tasks, PAPER_GAINS).step(stack, state, world)
    known = {name: tasks[name].error(state, world) for name in ("e_3D", "e_vert", "e_chest")}
    reused = StackController(robot, tasks, PAPER_GAINS).step(stack, state, _RuleWorld(world, known))
    assert reused.qdot.tobytes() == plain.qdot.tobytes()
    assert reused.errors["e_3D"] is known["e_3D"]  # a kind that builds J from e: e reused
    assert reused.errors["e_chest"] is known["e_chest"]  # the default evaluate: error()'s e
    assert reused.errors["e_vert"] is not known["e_vert"]  # its evaluate makes its own e
    for name in stack:
        assert reused.errors[name].tobytes() == plain.errors[name].tobytes()


def test_a_gain_set_to_its_value_is_no_switch_and_another_is(robot, scene):
    state, world = scene
    ctrl = StackController(robot, paper_tasks(robot), PAPER_GAINS)
    stack = Stack(PAPER_STACK)
    assert ctrl.step(stack, state, world).switch is not None  # the first stack
    assert ctrl.step(stack, state, world).switch is None
    ctrl.set_gain("e_3D", PAPER_GAINS["e_3D"])
    assert ctrl.step(stack, state, world).switch is None
    ctrl.set_gain("e_3D", 2.0 * PAPER_GAINS["e_3D"])
    assert ctrl.step(stack, state, world).switch is not None
    assert ctrl.step(stack, state, world).switch is None
