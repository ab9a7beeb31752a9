"""Rules that cannot work as written: never fire, fire only at the start, chatter, never end.

Semantics (DESIGN.md §3.2): a rule fires on the rising edge of its condition (the state
before the first tick counts as false); with ``for D`` the condition must hold for D first.
So a condition that is always true fires exactly once, at the first tick; one that is never
true never fires. A push and a pop of the same task on two thresholds of one quantity with
no gap between them switch back and forth on the noise of that quantity (chatter); a gap
(``< 0.8 * d_max`` to push, ``> d_max`` to pop) is hysteresis. The reasoning is in
:mod:`sotlang.lint.analysis`.
"""

from __future__ import annotations

import heapq
import math
import re
from collections.abc import Iterator

from sotlang import ast, checked
from sotlang.codes import define
from sotlang.diagnostics import Diagnostic
from sotlang.lint.analysis import (
    Atom,
    Conflict,
    Interval,
    conjunctions,
    constant_tests,
    never_true,
)
from sotlang.lint.base import LintContext, LintRule, register
from sotlang.signatures import CONSTRAINTS
from sotlang.spans import SourceSpan
from sotlang.units import format_quantity
from sotlang.walk import iter_nodes

__all__ = ["AlwaysTrue", "Chatter", "HoldShorterThanTick", "NeverFires", "NoWayToEnd"]


def _text(ctx: LintContext, node: object) -> str:
    """The source of a node on one line (a test written over lines, or with a comment
    inside its brackets, is shown with its white space collapsed)."""
    span = getattr(node, "span", None)
    return " ".join(ctx.module.source[span.start : span.end].split()) if span else "?"


def _why(ctx: LintContext, conflict: Conflict | None) -> str | None:
    if conflict is None:
        return None
    a = conflict.atom
    what = _text(ctx, a.label if a.interval is not None and a.key[0] != "time_to_limit" else a.test)
    if conflict.reason.startswith("contradicts") or conflict.reason.startswith("is required"):
        test = _text(ctx, a.test)
        return f"'{'not ' if a.negated else ''}{test}' {conflict.reason}"
    return f"'{what}' {conflict.reason}"


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _constant_verdict(ctx: LintContext, condition: checked.Condition, truth: bool) -> str | None:
    """``with d_max = 0.4 m (--set), 'd_max > 0.5 m' is constant false``, or None.

    Said when a verdict rests on a part of the condition that the checker folded to a
    constant: a warning, since another value of the constants (a ``--set``, a sweep) may
    make the same mission's rule useful again."""
    tests = constant_tests(condition, truth)
    if not tests:
        return None
    text = _short(ctx, tests[0])
    consts = ctx.mission.consts
    used = dict.fromkeys(n for n in _NAME.findall(_text(ctx, tests[0])) if n in consts)
    values = []
    for name in used:
        c = consts[name]
        shown = format_quantity(c.value, c.dimension)
        values.append(f"{name} = {shown}{' (--set)' if c.overridden else ''}")
    word = "true" if truth else "false"
    if not values:
        return f"{text} is always {word}"
    return f"with {', '.join(values)}, {text} is constant {word}"


@register
class NeverFires(LintRule):
    code = define(
        "W402",
        "rule-never-fires",
        "a rule's condition can never be true",
        """
        The condition is constant false, compares a quantity with a value it cannot take
        (`distance(x, x) > 0 m`, `norm(e) < 0 m`), or joins contradictory tests with `and`
        (`d < 1 m and d > 2 m`). The rule's actions never happen.""",
    )

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        for rule in ctx.mission.rules:
            impossible, atom = never_true(rule.condition)
            if not impossible:
                continue
            constant = _constant_verdict(ctx, rule.condition, False) if atom is None else None
            yield self.code(
                rule.condition.span,
                f"this rule can never fire: {constant or 'its condition is never true'}",
                note=_why(ctx, atom),
            )


@register
class AlwaysTrue(LintRule):
    code = define(
        "W403",
        "rule-always-true",
        "a rule's condition is always true",
        """
        Rules fire on the rising edge of their condition, and the state before the first tick
        counts as false: a condition that is always true fires once, at the first tick, and
        never again. Write the actions as the initial state instead (the `stack`), or test
        something that changes.""",
    )

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        for rule in ctx.mission.rules:
            impossible, atom = never_true(checked.Not(rule.condition, rule.condition.span))
            if not impossible:
                continue
            constant = _constant_verdict(ctx, rule.condition, True) if atom is None else None
            what = (
                f"{constant}, so this condition is always true"
                if constant
                else ("this condition is always true")
            )
            yield self.code(
                rule.condition.span,
                f"{what}: the rule fires once, at the first tick",
                help="put these actions in the initial state",
            )


def _thresholds(rule: checked.Rule) -> dict[object, tuple[Atom, Interval]]:
    """The range atoms of a condition that is one conjunction, by the quantity a push and a
    pop are compared on (:func:`_pair_key`)."""
    dnf = conjunctions(rule.condition)
    if dnf is None or len(dnf) != 1:
        return {}
    out: dict[object, tuple[Atom, Interval]] = {}
    for a in dnf[0]:
        if a.interval is not None:
            out.setdefault(_pair_key(a.key), (a, a.interval))
    return out


def _pair_key(key: object) -> object:
    """``approaching_limit`` of one group is one quantity whatever its margin: a push-back
    on another margin than its pop is what :func:`_limit_gap` looks at."""
    if isinstance(key, tuple) and key[:1] == ("time_to_limit",):
        return key[:2]
    return key


@register
class Chatter(LintRule):
    code = define(
        "W404",
        "push-pop-chatter",
        "push and pop of a task with no hysteresis gap",
        """
        One rule pushes a task when a quantity crosses a threshold and another pops it on the
        other side of the same threshold (`< d` to push, `> d` to pop). Noise on the
        quantity then pushes and pops the task at every crossing, and every switch shakes the
        robot (eq. 3 only smooths it). Leave a gap: push below `0.8 * d`, pop above `d`.
        On `approaching_limit` the gap must be in position, not in time: a pop on
        `approaching_limit(neck, within: 0.2 s)` and a push-back on `not
        approaching_limit(neck, within: 0.5 s)` chatter, because once the task is popped the
        joint stops at its threshold (q̇ ≈ 0), where every horizon predicts the same. Watch
        the push-back on a larger margin than the pop (`margin: 0.2` against the avoidance's
        0.1): it waits until the joint has room for what the task takes back.""",
    )

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        rules = ctx.mission.rules
        thresholds = {r.index: _thresholds(r) for r in rules}
        # (task, quantity) -> the rules that pop the task on a threshold of that quantity, in
        # file order: a push is compared only with pops on one of its own quantities.
        pops: dict[tuple[str, object], list[checked.Rule]] = {}
        for r in rules:
            for t in {t for a in r.actions if isinstance(a, checked.Pop) for t in a.tasks}:
                for key in thresholds[r.index]:
                    pops.setdefault((t, key), []).append(r)
        pushes = [(r, a.task) for r in rules for a in r.actions if isinstance(a, checked.Push)]
        margin = _mission_margin(ctx.mission)
        budget = PAIRS
        for push_rule, task in pushes:
            p = thresholds[push_rule.index]
            candidates = heapq.merge(*(pops.get((task, k), []) for k in p), key=_index)
            previous = None
            for pop_rule in candidates:  # one report per push: the first pop that chatters
                if pop_rule is previous or pop_rule is push_rule:
                    continue
                previous = pop_rule
                budget -= 1
                if budget < 0:
                    return  # a generated file: lint warns only about what it has looked at
                q = thresholds[pop_rule.index]
                common = [k for k in p if k in q]
                if any(_gap(p[k], q[k], margin) for k in common):
                    continue
                yield self._report(ctx, push_rule, pop_rule, task, p[common[0]][0], margin)
                break

    def _report(
        self,
        ctx: LintContext,
        push: checked.Rule,
        pop: checked.Rule,
        task: str,
        atom: Atom,
        margin: float,
    ) -> Diagnostic:
        said = (
            f"'{task}' is pushed when {_short(ctx, push.condition)} and popped "
            f"(line {pop.line}) when {_short(ctx, pop.condition)}"
        )
        if atom.key[0] != "time_to_limit":
            return self.code(
                push.condition.span,
                f"{said}: with no gap between the two, the task will chatter",
                help="leave a gap between the thresholds, e.g. push below 0.8 times the pop "
                "threshold",
            )
        rho = _margin_of(atom, margin)
        larger = min(rho + 0.1, 0.45)
        group = atom.key[1][1] if isinstance(atom.key[1], tuple) else atom.key[1]
        return self.code(
            push.condition.span,
            f"{said}: both watch the thresholds at margin {rho:g}, and a horizon is no gap: "
            "once the task is popped the joint slows down at its threshold (q̇ ≈ 0), where "
            "every horizon predicts the same, so the task will chatter",
            help=f"watch the push-back on a larger margin than the pop, e.g. 'not "
            f"approaching_limit({group}, within: 0.5 s, margin: {larger:g})'",
        )


def _mission_margin(mission: checked.CheckedMission) -> float:
    """ρ of the mission's ``avoid joint_limits``, which ``approaching_limit`` uses without
    its own ``margin``; the constraint's default without one (as the runtime)."""
    for c in mission.constraints:
        if c.kind == "joint_limits" and isinstance(c.args.get("margin"), float):
            return float(c.args["margin"])  # type: ignore[arg-type]
    default = CONSTRAINTS["joint_limits"].params[0].default
    return float(default) if isinstance(default, float) else 0.1


def _margin_of(atom: Atom, mission_margin: float) -> float:
    own = atom.key[2] if len(atom.key) > 2 else None
    return float(own) if isinstance(own, float) else mission_margin


def _gap(push: tuple[Atom, Interval], pop: tuple[Atom, Interval], mission_margin: float) -> bool:
    """The two tests of one quantity leave a gap (or are not opposite: no pair at all)."""
    if push[0].key[0] == "time_to_limit":
        return _limit_gap(push[0], pop[0], mission_margin)
    return not _no_gap(push[1], pop[1])


def _limit_gap(a: Atom, b: Atom, mission_margin: float) -> bool:
    """A gap in position: the test that is true when the joint has room (``not
    approaching_limit``) watches a larger margin than the one that is true near the limit.
    Tests on the same side are no push/pop pair at all."""
    if a.negated == b.negated:
        return True
    room, near = (a, b) if a.negated else (b, a)
    return _margin_of(room, mission_margin) > _margin_of(near, mission_margin)


#: Push/pop pairs the chatter check compares per file, at most (bounded work on generated
#: files with thousands of rules on one quantity).
PAIRS = 100_000


def _index(rule: checked.Rule) -> int:
    return rule.index


def _no_gap(push: Interval, pop: Interval) -> bool:
    """Opposite half-lines (one bounded above, one below) that touch or overlap."""
    opposite = (push.lo == -math.inf and pop.hi == math.inf) or (
        push.hi == math.inf and pop.lo == -math.inf
    )
    return opposite and push.closure_meets(pop)


def _short(ctx: LintContext, node: object, width: int = 60) -> str:
    text = _text(ctx, node)
    return f"'{text if len(text) <= width else text[: width - 1] + '…'}'"


@register
class NoWayToEnd(LintRule):
    code = define(
        "W405",
        "no-way-to-end",
        "no rule ever ends the mission",
        """
        A mission ends when a rule (or a phase's entry) runs `succeed` or `fail`. Without
        either it can only fail, at its time limit (`limit`, 120 s by default). Add a goal,
        and a time limit that says why, such as `when time > 60 s: fail "time out"`.""",
    )
    needs_parsed = True  # the rule that ends the mission may be a line that did not parse

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        ends = (ast.Succeed, ast.Fail)
        entries = [a for s in ctx.statements(ast.EntryStmt) for a in s.actions]
        actions = [*(a for r in ctx.rule_statements() for a in r.actions), *entries]
        if any(isinstance(a, ends) for a in actions):
            return
        header = next(ctx.statements(ast.MissionStmt), None)
        if header is None:
            return
        yield self.code(
            header.span,
            "no rule ends this mission: nothing runs 'succeed' or 'fail'",
            help="add a time limit, e.g. 'when time > 60 s: fail \"time out\"'",
        )


@register
class HoldShorterThanTick(LintRule):
    code = define(
        "W406",
        "hold-shorter-than-tick",
        "`for D` shorter than one control period",
        """
        Conditions are evaluated once per control tick, so `for D` with D shorter than the
        control period (5 ms at 200 Hz) requires nothing more than the condition itself.""",
    )

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        hz = ctx.mission.control_hz
        if hz <= 0:
            return
        dt = 1.0 / hz
        for rule, stmt in zip(ctx.mission.rules, _rule_statements(ctx), strict=False):
            if rule.hold is not None and rule.hold < dt and stmt.hold is not None:
                yield self._short(stmt.hold.span, rule.hold, dt, hz)
            for node in iter_nodes(rule.condition):  # (c for D): a part with its own duration
                if isinstance(node, checked.Held) and node.duration < dt:
                    yield self._short(node.span, node.duration, dt, hz)

    def _short(self, span: SourceSpan, hold: float, dt: float, hz: float) -> Diagnostic:
        return self.code(
            span,
            f"'for {hold * 1000:g} ms' is shorter than one control "
            f"period ({dt * 1000:g} ms at {hz:g} Hz): it has no effect",
            help="remove 'for', or hold for at least one period",
        )


def _rule_statements(ctx: LintContext) -> list[ast.Rule]:
    """The AST rule of each checked rule (same order, matched by span)."""
    by_span = {s.span: s for s in ctx.rule_statements()}
    return [by_span[r.span] for r in ctx.mission.rules]
