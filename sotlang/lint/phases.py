"""Lint rules on phases: one never entered, one with no way out, a stack never run.

A mission with phases starts in its first phase; ``go to P`` (in a rule of a phase, or in a
rule outside every phase, which holds in all) is the only way into another. So a phase that no
``go to`` of a phase the run can reach names is dead (W420: reachability from the first phase,
so a phase that only goes to itself, or two that only go to each other, are found); a phase
whose own rules and the mission's global rules have no ``go to`` elsewhere, no ``succeed`` and
no ``fail`` — and whose entry does not end the mission — can only end at the time limit
(W421). When the first phase has its own ``stack``, the mission's top-level ``stack`` is
replaced before the first tick (W422).
"""

from __future__ import annotations

from collections.abc import Iterator

from sotlang import ast, checked
from sotlang.codes import define
from sotlang.diagnostics import Diagnostic
from sotlang.lint.base import LintContext, LintRule, register

__all__ = ["NeverEntered", "NoWayOut", "TopStackReplaced"]

_ENDS = (checked.Succeed, checked.Fail)


def _targets(rules: tuple[checked.Rule, ...]) -> set[str]:
    return {a.phase for r in rules for a in r.actions if isinstance(a, checked.GoTo)}


def _phase_statement(ctx: LintContext, name: str) -> ast.PhaseStmt | None:
    return next((s for s in ctx.statements(ast.PhaseStmt) if s.name.text == name), None)


@register
class NeverEntered(LintRule):
    code = define(
        "W420",
        "phase-never-entered",
        "a phase that no `go to` enters",
        """
        A mission starts in its first phase and enters another only by a `go to` that names
        it, in a rule of a phase the run can reach (or a rule outside every phase). A later
        phase that no such rule names never runs: its stack, its entry actions and its
        rules are dead. Add the transition (`when CONDITION: go to NAME`) or remove the
        phase.""",
    )
    needs_complete = True

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        phases = list(ctx.mission.phases)
        if not phases:
            return
        reached = _reachable(ctx.mission, phases[0])
        for name in phases[1:]:
            stmt = _phase_statement(ctx, name)
            if name not in reached and stmt is not None:
                named = name in _targets(ctx.mission.rules)
                why = (
                    f"the only 'go to {name}' are in phases never entered themselves"
                    if named
                    else f"no rule says 'go to {name}'"
                )
                yield self.code(
                    stmt.name.span,
                    f"phase '{name}' is never entered: {why}",
                    help=f"the mission starts in '{phases[0]}'; add a rule 'when ...: go to "
                    f"{name}' to a phase that runs before it",
                )


def _reachable(mission: checked.CheckedMission, first: str) -> set[str]:
    """The phases a run can enter from ``first``: by the ``go to`` of each entered phase's own
    rules, and of the rules outside every phase (which hold in each)."""
    everywhere = _targets(tuple(r for r in mission.rules if r.phase is None))
    reached, todo = {first}, [first]
    while todo:
        phase = todo.pop()
        own = _targets(tuple(r for r in mission.rules if r.phase == phase))
        for target in (own | everywhere) - reached:
            reached.add(target)
            todo.append(target)
    return reached


@register
class NoWayOut(LintRule):
    code = define(
        "W421",
        "phase-no-way-out",
        "a phase with no `go to`, `succeed` or `fail` that can leave it",
        """
        Once entered, a phase runs until one of its rules, or a rule outside every phase,
        goes to another phase or ends the mission (or its entry actions end it). A phase with
        none of those runs until the time limit, which ends the run in failure. Add the rule
        that says when the phase is done.""",
    )
    needs_complete = True

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        mission = ctx.mission
        global_rules = tuple(r for r in mission.rules if r.phase is None)
        if any(isinstance(a, _ENDS) for r in global_rules for a in r.actions):
            return  # a rule of every phase ends the mission
        leaves_everywhere = _targets(global_rules)
        for name, phase in mission.phases.items():
            own = tuple(r for r in mission.rules if r.phase == name)
            out = (_targets(own) | leaves_everywhere) - {name}
            ends = any(isinstance(a, _ENDS) for r in own for a in r.actions)
            ends = ends or any(isinstance(a, _ENDS) for a in phase.entry)
            stmt = _phase_statement(ctx, name)
            if not out and not ends and stmt is not None:
                yield self.code(
                    stmt.name.span,
                    f"phase '{name}' has no way out: none of its rules goes to another phase, "
                    "succeeds or fails",
                    help="add a rule such as 'when ...: go to NEXT' or 'when ...: succeed', "
                    "and one for when it takes too long: "
                    f"'when time_in({name}) > 20 s: fail \"...\"'",
                )


@register
class TopStackReplaced(LintRule):
    code = define(
        "W422",
        "top-stack-replaced",
        "a top-level `stack` that the first phase's own `stack` replaces at once",
        """
        The mission starts in its first phase; when that phase has a `stack` of its own, it
        is the stack of the first tick, and the top-level `stack` never runs. Remove one of
        them (a phase without `stack` keeps the stack it is entered with).""",
    )
    needs_complete = True

    def check(self, ctx: LintContext) -> Iterator[Diagnostic]:
        first = next(iter(ctx.mission.phases.values()), None)
        if first is None or first.stack is None:
            return
        top = next((s for s in ctx.statements(ast.StackStmt) if ctx.phase_of(s) is None), None)
        if top is not None:
            yield self.code(
                top.span,
                f"this stack never runs: the mission starts in phase '{first.name}', whose "
                "own 'stack' replaces it before the first tick",
                help=f"remove this line, or the 'stack' of phase '{first.name}'",
            )
