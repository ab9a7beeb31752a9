"""The walk task: its leg reference is checked once per reference object."""

import numpy as np
import pytest

from runtime.robots.state import KinematicState
from runtime.tasks import StaticWorld
from runtime.tasks.base import TaskError, make_task
from runtime.walking import LegReference


def test_walk_reads_each_new_reference_and_checks_it(robot):
    state = KinematicState(robot, robot.q_reference, "right")
    legs = state.group_positions("legs")
    task = make_task("walk", robot, plan="p")
    rng = np.random.default_rng(4)
    for _ in range(3):  # a new reference every tick: the error follows it
        q_ref, qd = legs + rng.normal(0, 0.1, 12), rng.normal(0, 0.5, 12)
        world = StaticWorld(legs={"p": LegReference(q_ref, qd, "right", "right")})
        e = task.error(state, world)
        assert e.tobytes() == (legs - q_ref).tobytes()
        ref = task.reference(state, world, 10.0, e)
        assert ref.tobytes() == (qd - 10.0 * e).tobytes()  # q̇* − λe, bit for bit
    bad = StaticWorld(legs={"p": LegReference(legs[:6], np.zeros(6), "right", "right")})
    with pytest.raises(TaskError, match=r"shapes q \(6,\)"):
        task.error(state, bad)
