"""Phases as blocks: which statements of a mission belong to which phase.

The parser reads one statement per logical line, so ``phase NAME`` ... ``end`` is a block only
once the statements are read in order. :func:`phase_blocks` does that once, for the checker,
the lint rules and the formatter alike: each statement gets the phase it is in (``None``
outside any), and what breaks the block structure is reported:

* a ``phase`` inside another one, an ``end`` with no phase to close, a phase with no ``end``
  (E120) — the reading goes on as if the phase had been closed there, so that one slip does not
  turn the rest of the file into errors;
* a statement in the wrong place (E121): a phase holds only its ``stack``, its ``on entry``
  actions and its ``when`` rules; declarations and the header stay outside, and ``on entry``
  belongs inside.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sotlang import ast, codes
from sotlang.diagnostics import Diagnostic

__all__ = ["IN_PHASE", "Blocks", "phase_blocks"]

IN_PHASE = (ast.StackStmt, ast.Rule, ast.EntryStmt)
"""The statements a phase holds (besides its own ``phase`` and ``end``)."""

_WORD = {
    ast.MissionStmt: "'mission'",
    ast.RobotStmt: "'robot'",
    ast.ControlStmt: "'control'",
    ast.CameraStmt: "'camera'",
    ast.SeedStmt: "'seed'",
    ast.LimitStmt: "'limit'",
    ast.ViewStmt: "'view'",
    ast.ConstStmt: "a 'const' declaration",
    ast.ObjectStmt: "an 'object' declaration",
    ast.MotionStmt: "a 'motion' declaration",
    ast.PlanStmt: "a 'plan' declaration",
    ast.TaskStmt: "a 'task' declaration",
    ast.SmoothStmt: "'smooth'",
    ast.AvoidStmt: "'avoid'",
}


@dataclass(frozen=True)
class Blocks:
    """``owner[i]``: the phase statement i belongs to (a ``phase`` and its ``end`` belong to
    their phase), or None outside every phase."""

    owner: tuple[str | None, ...]
    diagnostics: tuple[Diagnostic, ...]

    def phase_of(self, index: int) -> str | None:
        return self.owner[index]


def phase_blocks(statements: Sequence[ast.Statement]) -> Blocks:
    """The phase of every statement, and the block errors (E120, E121)."""
    owner: list[str | None] = []
    diags: list[Diagnostic] = []
    opened: ast.PhaseStmt | None = None
    for s in statements:
        if isinstance(s, ast.PhaseStmt):
            if opened is not None:
                diags.append(
                    codes.PHASE_BLOCK(
                        s.span,
                        f"phase '{s.name.text}' starts inside phase '{opened.name.text}'",
                        help=f"close '{opened.name.text}' with 'end' before this line; "
                        "phases do not nest",
                    )
                )
            opened = s
            owner.append(s.name.text)
            continue
        if isinstance(s, ast.EndStmt):
            if opened is None:
                diags.append(
                    codes.PHASE_BLOCK(
                        s.span,
                        "'end' with no phase to close",
                        help="a block starts with 'phase NAME' and ends with 'end'",
                    )
                )
                owner.append(None)
            else:
                owner.append(opened.name.text)
                opened = None
            continue
        here = opened.name.text if opened is not None else None
        owner.append(here)
        if here is not None and not isinstance(s, IN_PHASE):
            diags.append(
                codes.NOT_IN_PHASE(
                    s.span,
                    f"{_WORD.get(type(s), 'this statement')} goes outside phases, but it is "
                    f"inside phase '{here}'",
                    help="a phase holds its 'stack', 'on entry' and 'when' lines; move this "
                    f"line above 'phase {here}' or below its 'end'",
                )
            )
        elif here is None and isinstance(s, ast.EntryStmt):
            diags.append(
                codes.NOT_IN_PHASE(
                    s.span,
                    "'on entry' belongs inside a phase: it says what to do when that phase "
                    "is entered",
                    help="put it between 'phase NAME' and 'end'; to act at the start of the "
                    "mission, put it in the first phase",
                )
            )
    if opened is not None:
        diags.append(
            codes.PHASE_BLOCK(
                opened.span,
                f"phase '{opened.name.text}' has no 'end'",
                help="close it with a line 'end' after its last statement",
            )
        )
    return Blocks(tuple(owner), tuple(diags))
