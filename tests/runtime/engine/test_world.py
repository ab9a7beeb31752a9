"""The tick's view the rules read: joint-limit predictions gathered once per tick, distances."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from runtime.engine.world import EngineWorld, _distance
from runtime.limits.joint_limits import JointLimits, approaching_limit, controlled_limits
from runtime.robots.model import load_robot

EPS = float(np.finfo(float).eps)


@pytest.fixture(scope="module")
def robot():
    return load_robot("talos")


def _world(robot, limits, q, qdot, t=0.0):
    world = EngineWorld(robot, None, {}, None, limits)
    world.refresh(t, None, {}, (), q, qdot)
    return world


def test_approaching_limit_gathers_once_per_tick_and_follows_each_refresh(robot, monkeypatch):
    limits = controlled_limits(robot)
    gathered = []
    watch = JointLimits.watch

    def counting(self, q, qdot, columns=None):
        gathered.append(columns)
        return watch(self, q, qdot, columns)

    monkeypatch.setattr(JointLimits, "watch", counting)
    q = robot.q_reference[robot.group_q("controlled")].copy()
    qdot = np.zeros(30)
    col = 14  # head_1_joint
    q[col] = limits.thresholds[1][col] - 0.1
    qdot[col] = 1.0  # at its threshold in 0.1 s
    world = _world(robot, limits, q, qdot)
    assert world.approaching_limit("neck", 0.2)
    assert not world.approaching_limit("neck", 0.05)
    assert world.approaching_limit("neck", 0.5)
    assert len(gathered) == 1  # one gather for three horizons
    assert approaching_limit(robot, limits, q, qdot, "neck", 0.2).joints == ("head_1_joint",)
    # the next tick: the neck has stopped, the answers change with it
    world.refresh(0.005, None, {}, (), q, np.zeros(30))
    gathered.clear()
    assert not world.approaching_limit("neck", 0.2)
    assert not world.approaching_limit("neck", 0.5)
    assert not world.approaching_limit("torso", 0.2)
    assert len(gathered) == 2  # the neck again, the torso


def test_distance_is_the_norm_of_the_difference(robot):
    """``distance`` (Python floats) equals numpy's ‖p − q‖ to the last bit or two over points of
    every scale (numpy's own dot may fuse its multiply-adds on a CPU with AVX-512, so the bits
    themselves are the machine's); an estimate's position is preferred to a frame of the same
    name."""
    rng = np.random.default_rng(11)
    points = rng.normal(0.0, 1.0, (20000, 2, 3)) * 10.0 ** rng.integers(-4, 3, (20000, 1, 1))
    for p, q in points:
        d = p - q
        assert math.isclose(_distance(p, q), np.linalg.norm(d), rel_tol=4 * EPS, abs_tol=0.0)
    world = EngineWorld(robot, None, {}, None, controlled_limits(robot))
    a, b = SimpleNamespace(position=points[0, 0]), SimpleNamespace(position=points[0, 1])
    world.refresh(0.0, None, {"a": a, "b": b}, (), np.zeros(30), np.zeros(30))
    assert world.distance("a", "b") == _distance(points[0, 0], points[0, 1])
    assert world.distance("a", "b") == world.distance("b", "a")


def test_holding_reads_the_ticks_grasps_and_asks_the_simulation_for_other_pairs(robot):
    """The engine's grasps of this tick answer ``holding``; a pair it lacks (an unknown name)
    goes to the simulation, which raises naming the valid ones."""
    asked = []

    class Sim:
        def holding(self, gripper, obj):
            asked.append((gripper, obj))
            raise KeyError(f"unknown gripper {gripper!r}")

    held = {("right_gripper", "ball"): False}
    world = EngineWorld(robot, Sim(), {}, None, controlled_limits(robot), held)
    assert world.holding("right_gripper", "ball") is False
    held["right_gripper", "ball"] = True  # the engine's dict, updated in place every tick
    assert world.holding("right_gripper", "ball") is True
    assert not asked
    with pytest.raises(KeyError, match="unknown gripper"):
        world.holding("left_hand", "ball")
    assert asked == [("left_hand", "ball")]


def test_error_norm_is_numpys_norm_of_the_error(robot):
    """√(e·e) with the bits of ``np.linalg.norm`` for errors of every size and scale, read from
    the tick's errors (the controller's or a rule's) before the task is asked."""
    rng = np.random.default_rng(5)
    world = EngineWorld(robot, None, {}, None, controlled_limits(robot))
    world.refresh(0.0, None, {}, (), np.zeros(30), np.zeros(30))
    for n in (1, 2, 3, 6, 12):
        e = rng.normal(0.0, 1.0, n) * 10.0 ** rng.integers(-4, 3)
        world.remember_errors({"e": e})
        assert world.error_norm("e") == np.linalg.norm(e)
