"""The tick's own arithmetic: the commanded joints integrate the solver's q̇ and stay in range."""

from __future__ import annotations

import numpy as np
from engine_plans import look_plan

from runtime.engine import RunOptions
from runtime.engine.engine import Engine


def test_q_ref_integrates_qdot_clipped_to_the_joint_range(tmp_path):
    """q_ref ← clip(q_ref + dt·q̇, lo, hi), np.clip's numbers bit for bit; a reference pushed
    past a limit comes back to it."""
    options = RunOptions(
        out=tmp_path, mode="kinematic", perception="oracle", video=False, frames=False
    )
    engine = Engine.build(look_plan(), options)
    lo, hi = engine.c.joint_range
    for k in range(20):
        if k == 10:
            engine.q_ref = engine.q_ref.copy()
            engine.q_ref[3] = hi[3] + 0.5  # past the upper limit
        before = engine.q_ref.copy()
        engine.tick()
        qdot = engine.last_result.qdot
        expected = np.clip(before + engine.dt * qdot, lo, hi)
        assert engine.q_ref.tobytes() == expected.tobytes()
        assert engine.q_ref is not before and engine.qdot is qdot
        if k == 10:
            assert engine.q_ref[3] == hi[3]


class _HeldPort:
    """A robot port made by hand: it counts the reads, keeps the commands, and passes them
    on only when told to."""

    def __init__(self, port, forward: bool) -> None:
        self.port, self.forward = port, forward
        self.reads, self.commands = 0, []

    def read(self):
        self.reads += 1
        return self.port.read()

    def capture(self, cameras):
        return self.port.capture(cameras)

    def send(self, command):
        self.commands.append(command)
        if self.forward:
            self.port.send(command)


def test_an_engine_runs_on_parts_made_by_hand_and_reaches_the_robot_through_its_port(tmp_path):
    """Engine(plan, components, options): a port of one's own is the engine's only way to the
    robot: a port that keeps the commands leaves the simulation where it was."""
    import dataclasses

    from runtime.engine.setup import build_components

    options = RunOptions(
        out=tmp_path, mode="kinematic", perception="oracle", video=False, frames=False
    )
    for forward in (True, False):
        components = build_components(look_plan(), options)
        port = _HeldPort(components.port, forward)
        engine = Engine(look_plan(), dataclasses.replace(components, port=port), options)
        q0 = components.sim.q.copy()
        for _ in range(5):
            engine.tick()
        engine.close()
        assert port.reads == 6 and len(port.commands) == 5  # one read before the first tick
        assert [c.t for c in port.commands] == [k * engine.dt for k in range(5)]
        moved = np.abs(components.sim.q - q0).max()
        assert (moved > 0.0) == forward, moved
