"""The rules engine: which rules fire on this tick (DESIGN.md §3.2).

- Rules are evaluated every control tick, in file order, all on the same state.
- A rule fires on the *rising edge* of its condition: false on the previous tick, true now. The
  state before the first tick counts as false, so a condition already true at t = 0 fires at once.
- With ``for D`` the condition must have held continuously for D seconds: the rule fires once, on
  the tick where the held duration reaches D; it fires again only after the condition was false.

The engine returns the firings; the caller applies their actions together afterwards, so that file
order never changes what a condition sees.

Conditions are compiled once (:mod:`runtime.rules.compiled`); the facts that made a condition
true (*why*) are formatted by :func:`~runtime.rules.expr.evaluate` only when its rule fires.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from runtime.rules.actions import Action
from runtime.rules.compiled import Condition, compile_condition
from runtime.rules.expr import Expr, RuleState, evaluate

__all__ = ["Firing", "Rule", "RuleEngine"]

_TIME_EPS = 1e-9  # s: tolerance on the hold duration, so that 20 ticks of 5 ms count as 100 ms


@dataclass(frozen=True)
class Rule:
    """``when condition [for hold]: actions``; ``line`` is the source line (1-based) for the log."""

    condition: Expr
    actions: tuple[Action, ...]
    hold: float | None = None  # s
    line: int = 0
    text: str = ""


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


@dataclass
class RuleEngine:
    """Keeps, for each rule, whether its condition held and since when."""

    rules: tuple[Rule, ...]
    _edges: list[_Edge] = field(init=False)
    _tests: list[Condition] = field(init=False)
    _checks: tuple[tuple[Rule, _Edge, Condition], ...] = field(init=False)

    def __post_init__(self) -> None:
        self._edges = [_Edge() for _ in self.rules]
        self._tests = [compile_condition(rule.condition) for rule in self.rules]
        self._checks = tuple(zip(self.rules, self._edges, self._tests, strict=True))

    def step(self, state: RuleState) -> list[Firing]:
        """Evaluate every rule on ``state`` (at ``state.time``) and return those that fire now."""
        t = state.time
        firings: list[Firing] = []
        for rule, edge, test in self._checks:
            if not test(state):
                if edge.was_true:  # an edge that was false already holds (False, None, False)
                    edge.was_true, edge.true_since, edge.fired = False, None, False
                continue
            if not edge.was_true:
                edge.was_true, edge.true_since, edge.fired = True, t, False
            elif edge.fired:
                continue  # held true and fired already: nothing more until it turns false
            assert edge.true_since is not None
            held = t - edge.true_since
            if not edge.fired and (rule.hold is None or held + _TIME_EPS >= rule.hold):
                edge.fired = True
                why = evaluate(rule.condition, state)[1]  # the same reads: the same facts
                shown = why if rule.hold is None else (*why, f"held for {held:.3g} s")
                firings.append(Firing(rule, shown))
        return firings
