"""Rules of phases run only in their phase and start again from false on entry; a part of a
condition with its own duration, and ``since(condition)``, are watched every tick whatever the
rest of the condition reads (DESIGN §3.4)."""

import math
from dataclasses import dataclass, field

import pytest

from runtime.rules import And, Call, Compare, Const, GoTo, Held, Rule, RuleEngine, SinceTrue
from runtime.rules.expr import evaluate
from runtime.rules.trackers import make_trackers

DT = 0.005


@dataclass
class State:
    """A rule state with two switches (as holding() pairs) and the time."""

    time: float = 0.0
    on: set = field(default_factory=set)

    def holding(self, gripper, obj):
        return gripper in self.on

    def time_in(self, phase):
        return 0.0

    def since(self, verb, name):
        return math.nan


def switch(name):
    return Call("holding", (name, "x"))


def fired_ticks(engine, state, schedule, phase=None):
    """Step through ``schedule`` (per tick, the set of switches on); the ticks that fired."""
    out = []
    for k, on in enumerate(schedule):
        state.time, state.on = k * DT, on
        if engine.step(state, phase):
            out.append(k)
    return out


def test_a_phase_rule_runs_only_in_its_phase_and_a_global_rule_in_every_one():
    engine = RuleEngine(
        (
            Rule(switch("a"), (GoTo("b"),), phase="first"),
            Rule(switch("a"), (GoTo("first"),)),
        )
    )
    state = State(on={"a"})
    assert [f.rule.phase for f in engine.step(state, "first")] == ["first", None]
    state.time = DT
    assert engine.step(state, "second") == []  # held true: the global rule does not fire again


def test_entering_a_phase_starts_its_rules_from_false():
    """A condition true across the entry fires again at the first tick in the phase."""
    engine = RuleEngine((Rule(switch("a"), (GoTo("next"),), phase="p"),))
    state = State(on={"a"})
    assert len(engine.step(state, "p")) == 1
    state.time = DT
    assert engine.step(state, "p") == []  # still true: no new rising edge
    engine.enter("p")
    state.time = 2 * DT
    assert len(engine.step(state, "p")) == 1


def test_a_part_with_a_duration_is_watched_while_the_rest_short_circuits():
    """``b and (a for 100 ms)``: while b is false, ``and`` never reads the part, yet its 100 ms
    are counted, so the rule fires at the tick b turns true (a held for 150 ms by then)."""
    condition = And((switch("b"), Held(switch("a"), 0.1)))
    engine = RuleEngine((Rule(condition, ()),))
    schedule = [{"a"}] * 30 + [{"a", "b"}] * 5
    assert fired_ticks(engine, State(), schedule) == [30]


def test_a_part_with_a_duration_restarts_when_it_breaks():
    engine = RuleEngine((Rule(Held(switch("a"), 0.1), ()),))
    schedule = [{"a"}] * 10 + [set()] + [{"a"}] * 25
    # 20 ticks of 5 ms are 100 ms: after the break at tick 10, the count starts at tick 11
    assert fired_ticks(engine, State(), schedule) == [31]


def test_a_rule_level_for_and_a_whole_bracketed_part_agree():
    whole = RuleEngine((Rule(switch("a"), (), hold=0.1),))
    part = RuleEngine((Rule(Held(switch("a"), 0.1), ()),))
    schedule = [{"a"}] * 12 + [set()] * 3 + [{"a"}] * 30
    assert fired_ticks(whole, State(), schedule) == fired_ticks(part, State(), schedule) == [35]


def test_since_a_condition_counts_from_its_last_rise_and_is_nan_before():
    node = SinceTrue(switch("a"))
    (tracker,), reads = make_trackers(node)
    state = State()
    for k, on in enumerate([set(), set(), {"a"}, {"a"}, set(), {"a"}, {"a"}]):
        state.time, state.on = k * DT, on
        tracker.update(state)
        value = reads[id(node)]()
        if k < 2:
            assert math.isnan(value)
        elif k < 5:
            assert value == pytest.approx((k - 2) * DT)
        else:
            assert value == pytest.approx((k - 5) * DT)
    assert evaluate(node, state, reads)[0] == pytest.approx(DT)


def test_a_comparison_with_since_before_the_event_is_false():
    rule = Rule(Compare("<", SinceTrue(switch("a")), Const(1.0)), ())
    assert fired_ticks(RuleEngine((rule,)), State(), [set()] * 5 + [{"a"}]) == [5]


def test_equal_parts_of_two_rules_keep_their_own_state():
    """Nodes compare by identity: the second rule's part starts when its phase is entered."""
    first = Rule(Held(switch("a"), 0.02), (), phase="p")
    second = Rule(Held(switch("a"), 0.02), (), phase="q")
    engine = RuleEngine((first, second))
    state = State(on={"a"})
    fired = []
    for k in range(10):
        state.time = k * DT
        phase = "p" if k < 5 else "q"
        if k == 5:
            engine.enter("q")
        fired += [(k, f.rule.phase) for f in engine.step(state, phase)]
    assert fired == [(4, "p"), (9, "q")]


def test_the_why_of_a_part_with_a_duration_says_so():
    engine = RuleEngine((Rule(Held(switch("a"), 0.01), ()),))
    state = State(on={"a"})
    firings = []
    for k in range(3):
        state.time = k * DT
        firings += engine.step(state)
    (firing,) = firings
    assert firing.why == ("(holding(a, x) for 0.01 s) is true",)


def test_a_timer_at_its_threshold_is_decided_by_the_time_not_by_rounding():
    """Ticks at k·dt differ by sums that round (1.015 − 0.015 > 1 and 1.025 − 0.025 < 1 in
    floats): a condition that became true at tick k has held 1 s exactly at tick k + 200, and
    ``(a for 1 s)`` fires there, not one tick early or late whatever the start tick."""
    from runtime.rules.trackers import elapsed

    assert 203 * DT - 3 * DT > 1.0 and 205 * DT - 5 * DT < 1.0
    assert elapsed(203 * DT, 3 * DT) == elapsed(205 * DT, 5 * DT) == 1.0
    for start in (3, 5, 10):  # start ticks whose differences round up, down, or not at all
        engine = RuleEngine((Rule(Held(switch("a"), 1.0), ()),))
        schedule = [set()] * start + [{"a"}] * 400
        assert fired_ticks(engine, State(), schedule) == [start + 200], start
