"""The state of a condition's stateful parts: ``(term for D)`` and ``since(term)``.

A part with a duration must watch its term on every tick, not only on the ticks where the rest
of the condition reads it (``a and (b for 1 s)`` does not read ``b`` while ``a`` is false, but
``b``'s second must still be counted). So the rules engine updates each tracker of a rule, inner
parts first, before it tests the rule's condition, which then only reads the trackers' values.
A tracker is reset when its rule's phase is entered: the state before the entry counts as
false, as the state before the first tick does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

from runtime.rules.compiled import Condition, compile_condition
from runtime.rules.expr import (
    And,
    BinOp,
    Compare,
    Expr,
    Held,
    Not,
    Or,
    RuleState,
    SinceTrue,
    Stateful,
    Value,
)

__all__ = ["TIME_EPS", "Tracker", "elapsed", "make_trackers", "stateful_nodes"]

TIME_EPS = 1e-9  # s: tolerance on a held duration, so that 20 ticks of 5 ms count as 100 ms


def elapsed(now: float, then: float) -> float:
    """``now − then`` (s) rounded to the nanosecond. Ticks are at t = k·dt, whose differences
    carry the rounding of the products (1.505 − 0.505 is 1.0000000000000002): unrounded, a
    timer compared with its threshold (``since(...) > 1 s``) would be decided by that noise,
    one tick early or late depending on when its event happened."""
    return round(now - then, 9)


def stateful_nodes(expr: Expr) -> Iterator[Stateful]:
    """The stateful parts of a condition, each after the stateful parts inside it."""
    match expr:
        case Held(term) | SinceTrue(term):
            yield from stateful_nodes(term)
            yield expr
        case BinOp(_, left, right) | Compare(_, left, right):
            yield from stateful_nodes(left)
            yield from stateful_nodes(right)
        case And(terms) | Or(terms):
            for t in terms:
                yield from stateful_nodes(t)
        case Not(term):
            yield from stateful_nodes(term)


class Tracker:
    """One stateful part: its term (compiled), what it remembers, and its current value."""

    def __init__(self, node: Stateful, term: Condition) -> None:
        self.node = node
        self.term = term
        self.value: Value = False if isinstance(node, Held) else math.nan
        self._since: float | None = None  # Held: true since; SinceTrue: last rise
        self._was = False  # SinceTrue: the term's value on the last update

    def update(self, state: RuleState) -> None:
        t = state.time
        now = bool(self.term(state))
        if isinstance(self.node, Held):
            if not now:
                self._since, self.value = None, False
                return
            if self._since is None:
                self._since = t
            self.value = elapsed(t, self._since) + TIME_EPS >= self.node.duration
            return
        if now and not self._was:
            self._since = t
        self._was = now
        self.value = math.nan if self._since is None else elapsed(t, self._since)

    def read(self) -> Value:
        return self.value

    def reset(self) -> None:
        self._since, self._was = None, False
        self.value = False if isinstance(self.node, Held) else math.nan


def make_trackers(
    condition: Expr,
) -> tuple[tuple[Tracker, ...], dict[int, Callable[[], Value]]]:
    """The trackers of a condition (inner parts first) and the reads its compiled form and
    :func:`~runtime.rules.expr.evaluate` take."""
    reads: dict[int, Callable[[], Value]] = {}
    trackers = []
    for node in stateful_nodes(condition):
        tracker = Tracker(node, compile_condition(node.term, reads))
        reads[id(node)] = tracker.read
        trackers.append(tracker)
    return tuple(trackers), reads
