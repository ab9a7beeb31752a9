"""Rules fire on rising edges, debounce with `for`, and all see the same state (DESIGN §3.2)."""

from dataclasses import dataclass, field

import pytest

from runtime.rules import (
    And,
    BinOp,
    Call,
    Compare,
    Const,
    Not,
    Or,
    Pop,
    Push,
    Rule,
    RuleEngine,
    Succeed,
)
from runtime.rules.expr import evaluate


@dataclass
class FakeState:
    time: float = 0.0
    distances: dict = field(default_factory=dict)
    norms: dict = field(default_factory=dict)
    held: set = field(default_factory=set)

    def distance(self, a, b):
        return self.distances[(a, b)]

    def error_norm(self, task):
        return self.norms[task]

    def approaching_limit(self, group, within):
        return False

    def holding(self, gripper, obj):
        return (gripper, obj) in self.held

    def visible(self, obj, camera):
        return True

    def finished(self, plan):
        return False

    def active(self, task):
        return True


def near(d):
    return Compare("<", Call("distance", ("right_shoulder", "ball")), Const(d))


def run(engine, state, values, dt=0.005):
    """Step the engine through distances; return the tick indices where something fired."""
    fired = []
    for k, v in enumerate(values):
        state.time = k * dt
        state.distances[("right_shoulder", "ball")] = v
        if engine.step(state):
            fired.append(k)
    return fired


def test_rising_edge_fires_once_per_crossing():
    engine = RuleEngine((Rule(near(0.5), (Push("e_3D"),)),))
    fired = run(engine, FakeState(), [0.9, 0.6, 0.4, 0.3, 0.6, 0.4, 0.45])
    assert fired == [2, 5]


def test_true_on_first_tick_fires_because_the_state_before_counts_as_false():
    engine = RuleEngine((Rule(near(0.5), (Push("e_3D"),)),))
    assert run(engine, FakeState(), [0.1, 0.1]) == [0]


def test_for_duration_needs_continuous_hold():
    # 100 ms at 5 ms ticks: the condition true from tick 1 fires at tick 21, not before.
    rule = Rule(near(0.5), (Succeed(),), hold=0.1)
    engine = RuleEngine((rule,))
    values = [0.9] + [0.1] * 10 + [0.9] + [0.1] * 25
    fired = run(engine, FakeState(), values)
    assert fired == [12 + 20]


def test_for_duration_fires_once_until_released():
    engine = RuleEngine((Rule(near(0.5), (Succeed(),), hold=0.01),))
    fired = run(engine, FakeState(), [0.1] * 10 + [0.9] + [0.1] * 5)
    assert fired == [2, 13]


def test_rules_see_the_same_state_in_one_tick():
    # Both rules are evaluated before any action is applied: the caller gets both firings.
    state = FakeState(distances={("right_shoulder", "ball"): 0.3})
    engine = RuleEngine(
        (Rule(near(0.5), (Push("e_3D"),), line=1), Rule(near(0.4), (Pop(("e_3D",)),), line=2))
    )
    firings = engine.step(state)
    assert [f.rule.line for f in firings] == [1, 2]


def test_why_names_the_values_and_thresholds():
    state = FakeState(distances={("right_shoulder", "ball"): 0.497})
    cond = Compare(
        "<", Call("distance", ("right_shoulder", "ball")), BinOp("*", Const(0.8), Const(0.65))
    )
    value, why = evaluate(cond, state)
    assert value is True
    assert why == ("distance(right_shoulder, ball) = 0.497 < 0.52",)


def test_and_or_not_short_circuit_and_explain():
    state = FakeState(norms={"e_3D": 0.004}, held={("right_gripper", "ball")})
    small = Compare("<", Call("norm", ("e_3D",)), Const(0.01))
    holding = Call("holding", ("right_gripper", "ball"))
    assert evaluate(And((small, holding)), state) == (
        True,
        ("norm(e_3D) = 0.004 < 0.01", "holding(right_gripper, ball) is true"),
    )
    value, why = evaluate(And((Not(holding), small)), state)
    assert value is False and why == ("holding(right_gripper, ball) is true",)
    value, why = evaluate(Or((Not(holding), small)), state)
    assert value is True and why == ("norm(e_3D) = 0.004 < 0.01",)


def test_division_by_zero_does_not_raise():
    value, _ = evaluate(Compare("<", BinOp("/", Const(1.0), Const(0.0)), Const(1.0)), FakeState())
    assert value is False


def test_unknown_signal_lists_the_known_ones():
    with pytest.raises(ValueError, match="signals: time, distance"):
        Call("teleport", ())
