"""The continuity term of eq. (3): q̇ does not jump at a push, and the closed form of DESIGN §6."""

import math

import numpy as np
import pytest

from runtime.robots.state import KinematicState
from runtime.robots.support import integrate_support_fixed
from runtime.stack import ControllerConfig, Stack, StackController
from runtime.tasks import StaticWorld, make_task
from runtime.tasks.paper import PAPER_GAINS, paper_tasks, paper_world


def closed_form(e0, lam, mu, t):
    return e0 * (mu * math.exp(-lam * t) - lam * math.exp(-mu * t)) / (mu - lam)


@pytest.mark.parametrize("solver", ["nullspace", "hqp"])
def test_error_follows_the_second_order_closed_form_for_a_constant_jacobian(robot, solver):
    """A posture task (constant J) pushed on a robot at rest:
    e(t) = e0 (μe^{−λt} − λe^{−μt})/(μ − λ)."""
    lam, mu, dt = 3.0, 10.0, 1e-3
    task = make_task("posture", robot, group="right_arm", target=0.0)
    config = ControllerConfig(solver=solver, damping=0.0, smooth_rate=mu, dt=dt)
    ctrl = StackController(robot, {"arm": task}, {"arm": lam}, config)
    stack = Stack(("arm",))
    q = robot.q_reference.copy()
    data = robot.create_data()
    e0 = None
    worst = 0.0
    for k in range(800):
        t = k * dt
        state = KinematicState(robot, q, "right", data)
        out = ctrl.step(stack, state, StaticWorld(time=t))
        if e0 is None:
            e0 = out.errors["arm"].copy()
            np.testing.assert_allclose(out.qdot, 0.0, atol=1e-12)  # no jump from rest
        expected = np.array([closed_form(x, lam, mu, t) for x in e0])
        worst = max(worst, float(np.abs(out.errors["arm"] - expected).max()))
        q = integrate_support_fixed(robot, q, out.qdot, dt, "right")
    # Euler integration at 1 kHz: a few 1e-3 of e0 at most
    assert worst < 5e-3 * float(np.abs(e0).max())


def run_paper(robot, mu, solver="nullspace", ticks=6, push_at=3):
    tasks = paper_tasks(robot)
    ctrl = StackController(
        robot,
        tasks,
        PAPER_GAINS,
        ControllerConfig(solver=solver, smooth_rate=mu, joint_limit_gain=1.0),
    )
    stack = Stack(("e_walk", "e_chest", "e_G", "e_theta", "e_vert"))
    q = robot.q_reference.copy()
    state0 = KinematicState(robot, q, "right")
    ball = state0.position("right_gripper") + np.array([0.25, -0.05, 0.1])
    world = paper_world(state0, ball=ball)
    out = []
    dt = 0.005
    for k in range(ticks):
        if k == push_at:
            stack = stack.push("e_3D", after="e_theta").stack
        state = KinematicState(robot, q, "right")
        w = type(world)(world.objects, world.legs, time=k * dt)
        res = ctrl.step(stack, state, w)
        out.append(res)
        q = integrate_support_fixed(robot, q, res.qdot, dt, "right")
    return out


@pytest.mark.parametrize("solver", ["nullspace", "hqp"])
def test_no_velocity_jump_when_e3d_is_pushed(robot, solver):
    smooth = run_paper(robot, mu=10.0, solver=solver)
    raw = run_paper(robot, mu=None, solver=solver)
    jump_smooth = np.abs(smooth[3].qdot - smooth[2].qdot).max()
    jump_raw = np.abs(raw[3].qdot - raw[2].qdot).max()
    assert smooth[3].switch is not None and smooth[3].switch.after[-2] == "e_3D"
    assert jump_raw > 0.05  # pushing e_3D changes the arm's velocity at once without smoothing
    assert jump_smooth < 1e-9  # the continuity term removes it exactly at τ
    # the smoothing decays: after τ the law converges to the new stack's
    assert np.abs(smooth[5].continuity).max() < np.abs(smooth[3].continuity).max()


def test_switch_records_tau_and_the_task_velocities_before(robot):
    out = run_paper(robot, mu=10.0)
    sw = out[3].switch
    assert sw.time == pytest.approx(3 * 0.005)
    assert sw.before == ("e_walk", "e_chest", "e_G", "e_theta", "e_vert")
    assert set(sw.errors) == set(sw.after)
    np.testing.assert_allclose(sw.jump, out[2].qdot - (out[3].qdot - out[3].continuity))
    assert out[4].switch is None
    assert out[0].switch is not None and out[0].switch.before == ()  # the start is a switch too


def test_a_gain_change_is_smoothed_too(robot):
    task = make_task("posture", robot, group="torso", target=0.3)
    ctrl = StackController(robot, {"c": task}, {"c": 1.0}, ControllerConfig(smooth_rate=20.0))
    state = KinematicState(robot, robot.q_reference, "left")
    first = ctrl.step(Stack(("c",)), state, StaticWorld(time=0.0))
    ctrl.set_gain("c", 5.0)
    second = ctrl.step(Stack(("c",)), state, StaticWorld(time=0.005))
    assert second.switch is not None
    np.testing.assert_allclose(second.qdot, first.qdot, atol=1e-12)
