"""The rules engine: which rules fire on this tick (DESIGN.md §3.2).

- Rules are evaluated every control tick, in file order, all on the same state.
- A rule fires on the *rising edge* of its condition: false on the previous tick, true now. The
  state before the first tick counts as false, so a condition already true at t = 0 fires at once.
- With ``for D`` the condition must have held continuously for D seconds: the rule fires once, on
  the tick where the held duration reaches D; it fires again only after the condition was false.
- A rule of a phase is evaluated only while its phase is the current one; entering the phase
  resets its edge and its stateful parts (``(c for D)``, ``since(c)``,
  :mod:`runtime.rules.trackers`), so the state before the entry counts as false. A rule of no
  phase holds in every phase.

The engine returns the firings; the caller applies their actions together afterwards, so that file
order never changes what a condition sees.

Conditions are compiled once (:mod:`runtime.rules.compiled`); the facts that made a condition
true (*why*) are formatted by :func:`~runtime.rules.expr.evaluate` only when its rule fires.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from runtime.rules.actions import Action
from runtime.rules.compiled import Condition, compile_condition
from runtime.rules.expr import Expr, Reads, RuleState, evaluate
from runtime.rules.trackers import TIME_EPS, Tracker, elapsed, make_trackers

__all__ = ["Firing", "Rule", "RuleEngine"]


@dataclass(frozen=True)
class Rule:
    """``when condition [for hold]: actions``; ``line`` is the source line (1-based) for the log;
    ``phase`` the phase it belongs to (None: every phase)."""

    condition: Expr
    actions: tuple[Action, ...]
    hold: float | None = None  # s
    line: int = 0
    text: str = ""
    phase: str | None = None


@dataclass(frozen=True)
class Firing:
    """A rule that fired on this tick, with the facts that made its condition true."""

    rule: Rule
    why: tuple[str, ...]


@dataclass
class _Edge:
    was_true: bool = False
    true_since: float | None = None
    fired: bool = False


class _Check(NamedTuple):
    """A rule with its edge, its compiled test, its stateful parts and their reads."""

    rule: Rule
    edge: _Edge
    test: Condition
    trackers: tuple[Tracker, ...]
    reads: Reads


@dataclass
class RuleEngine:
    """Keeps, for each rule, whether its condition held and since when."""

    rules: tuple[Rule, ...]
    _edges: list[_Edge] = field(init=False)
    _checks: tuple[_Check, ...] = field(init=False)

    def __post_init__(self) -> None:
        self._edges = [_Edge() for _ in self.rules]
        checks = []
        for rule, edge in zip(self.rules, self._edges, strict=True):
            trackers, reads = make_trackers(rule.condition)
            test = compile_condition(rule.condition, reads)
            checks.append(_Check(rule, edge, test, trackers, reads))
        self._checks = tuple(checks)

    def enter(self, phase: str) -> None:
        """``phase`` is entered: its rules start again from false (edges and stateful parts)."""
        for check in self._checks:
            if check.rule.phase == phase:
                edge = check.edge
                edge.was_true, edge.true_since, edge.fired = False, None, False
                for tracker in check.trackers:
                    tracker.reset()

    def step(self, state: RuleState, phase: str | None = None) -> list[Firing]:
        """Evaluate the rules of ``phase`` and of no phase on ``state`` (at ``state.time``) and
        return those that fire now."""
        t = state.time
        firings: list[Firing] = []
        for rule, edge, test, trackers, reads in self._checks:
            if rule.phase is not None and rule.phase != phase:
                continue
            for tracker in trackers:
                tracker.update(state)
            if not test(state):
                if edge.was_true:  # an edge that was false already holds (False, None, False)
                    edge.was_true, edge.true_since, edge.fired = False, None, False
                continue
            if not edge.was_true:
                edge.was_true, edge.true_since, edge.fired = True, t, False
            elif edge.fired:
                continue  # held true and fired already: nothing more until it turns false
            assert edge.true_since is not None
            held = elapsed(t, edge.true_since)
            if not edge.fired and (rule.hold is None or held + TIME_EPS >= rule.hold):
                edge.fired = True
                why = evaluate(rule.condition, state, reads)[1]  # the same reads: the same facts
                shown = why if rule.hold is None else (*why, f"held for {held:.3g} s")
                firings.append(Firing(rule, shown))
        return firings
