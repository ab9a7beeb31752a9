"""The formatter: one canonical layout for every mission (``sotlang fmt``).

Rules, all applied to the syntax tree so that the meaning cannot change:

* one statement per line, at the left margin; canonical spacing: ``a < b``, ``f(a, k: v)``,
  ``(x, y, z) m``, a space between a number and its unit (``10 /s``, ``4 cm``); numbers keep
  the digits they were written with; only the brackets precedence needs are kept;
* the statements of a phase, between ``phase NAME`` and ``end``, are indented by four spaces
  (comments among them too);
* consecutive ``task`` declarations are aligned, as in the showcase: names padded to the
  longest, ``gain`` in one column four spaces after the longest declaration;
* comments stay where they were: a comment on its own line stays on its own line; a comment
  after a statement stays after it, in its column when the statement leaves room (at least
  two spaces), else two spaces after it; a statement with comments *inside* it (split over
  lines) is kept as written;
* runs of blank lines become one blank line; none at the start or the end; one final newline.

``format_module(parse(fmt(x))) == fmt(x)`` (idempotent) and ``parse(fmt(x)) == parse(x)``
up to spans (a test checks both over every mission and over generated ones).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sotlang import ast

__all__ = ["format_expr", "format_module", "format_statement"]

_GAIN_GAP = 4  # spaces between the longest aligned task declaration and its gain
_PHASE_INDENT = " " * 4  # the statements of a phase, between `phase NAME` and `end`


# --- expressions ----------------------------------------------------------------------------


def _string(value: str) -> str:
    escaped = (
        value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    )
    return f'"{escaped}"'


def _unit(u: ast.Unit | None) -> str:
    return f" {u.text}" if u is not None else ""


def _args(args: tuple[ast.Argument, ...]) -> str:
    def one(a: ast.Argument) -> str:
        value = format_expr(a.value)
        return f"{a.keyword.text}: {value}" if a.keyword is not None else value

    return ", ".join(one(a) for a in args)


def _render(e: ast.Expr) -> tuple[str, int]:
    """Text of ``e`` and its precedence (1 loosest: or ... 8 tightest: atoms)."""
    if isinstance(e, ast.BoolOp):
        level = 1 if e.op == "or" else 2
        return f" {e.op} ".join(_sub(o, level + 1) for o in e.operands), level
    if isinstance(e, ast.Not):
        return f"not {_sub(e.operand, 3)}", 3
    if isinstance(e, ast.Compare):
        return f"{_sub(e.left, 5)} {e.op} {_sub(e.right, 5)}", 4
    if isinstance(e, ast.BinOp):
        level = 5 if e.op in "+-" else 6
        return f"{_sub(e.left, level)} {e.op} {_sub(e.right, level + 1)}", level
    if isinstance(e, ast.Neg):
        inner = _sub(e.operand, 7)
        return ("-" + (f"({inner})" if inner.startswith("-") else inner)), 7
    if isinstance(e, ast.Number):
        return e.text + _unit(e.unit), 8
    if isinstance(e, ast.Tuple):
        items = ", ".join(format_expr(i) for i in e.items) + ("," if len(e.items) == 1 else "")
        return f"({items}){_unit(e.unit)}", 8
    if isinstance(e, ast.Call):
        return f"{e.func.text}({_args(e.args)})", 8
    if isinstance(e, ast.String):
        return _string(e.value), 8
    if isinstance(e, ast.Held):
        return f"({format_expr(e.operand)} for {_sub(e.duration, 5)})", 8
    if isinstance(e, ast.Since):
        event = e.event
        if isinstance(event, ast.EventAction):
            return f"since({event.verb} {event.name.text})", 8
        return f"since({format_expr(event)})", 8
    return e.text, 8


def _sub(e: ast.Expr, needed: int) -> str:
    text, level = _render(e)
    return f"({text})" if level < needed else text


def format_expr(e: ast.Expr) -> str:
    return _render(e)[0]


# --- statements -----------------------------------------------------------------------------


def _action(a: ast.Action) -> str:
    if isinstance(a, ast.Push):
        anchor = f" {a.relation} {a.anchor.text}" if a.anchor is not None else ""
        return f"push {a.task.text}{anchor}"
    if isinstance(a, ast.Pop):
        return "pop " + ", ".join(t.text for t in a.tasks)
    if isinstance(a, ast.PopBest):
        return "pop best of (" + ", ".join(t.text for t in a.tasks) + ")"
    if isinstance(a, ast.Close | ast.Open):
        return f"{type(a).__name__.lower()} {a.gripper.text}"
    if isinstance(a, ast.SetGain):
        return f"set gain {a.task.text} = {format_expr(a.value)}"
    if isinstance(a, ast.Fail):
        return f"fail {_string(a.reason.value)}"
    if isinstance(a, ast.Log):
        return f"log {_string(a.message.value)}"
    if isinstance(a, ast.GoTo):
        return f"go to {a.phase.text}"
    return "succeed"


def _gain(g: ast.Expr | None) -> str:
    return f" gain {format_expr(g)}" if g is not None else ""


def _rule(s: ast.Rule) -> str:
    hold = f" for {format_expr(s.hold)}" if s.hold is not None else ""
    return f"when {format_expr(s.condition)}{hold}: " + ", ".join(_action(a) for a in s.actions)


_STATEMENTS: dict[type, Callable[[Any], str]] = {
    ast.MissionStmt: lambda s: f"mission {s.name.text}",
    ast.RobotStmt: lambda s: f"robot {s.name.text}",
    ast.ControlStmt: lambda s: f"control {format_expr(s.rate)}",
    ast.CameraStmt: lambda s: (
        "camera " + ", ".join(c.text for c in s.cameras) + f" at {format_expr(s.rate)}"
    ),
    ast.SeedStmt: lambda s: f"seed {format_expr(s.value)}",
    ast.LimitStmt: lambda s: f"limit {format_expr(s.value)}",
    ast.ViewStmt: lambda s: f"view {s.frame.text}",
    ast.ConstStmt: lambda s: f"const {s.name.text} = {format_expr(s.value)}",
    ast.ObjectStmt: lambda s: f"object {s.name.text} = {format_expr(s.shape)}",
    ast.MotionStmt: lambda s: f"motion {s.name.text} = {format_expr(s.motion)}",
    ast.PlanStmt: lambda s: f"plan {s.name.text} = {format_expr(s.plan)}",
    ast.TaskStmt: lambda s: f"task {s.name.text} = {format_expr(s.kind)}{_gain(s.gain)}",
    ast.StackStmt: lambda s: "stack " + " > ".join(t.text for t in s.tasks),
    ast.SmoothStmt: lambda s: f"smooth {format_expr(s.rate)}",
    ast.AvoidStmt: lambda s: f"avoid {format_expr(s.constraint)}{_gain(s.gain)}",
    ast.Rule: _rule,
    ast.PhaseStmt: lambda s: f"phase {s.name.text}",
    ast.EntryStmt: lambda s: "on entry: " + ", ".join(_action(a) for a in s.actions),
    ast.EndStmt: lambda s: "end",
}


def format_statement(s: ast.Statement) -> str:
    """One statement on one line, canonical spacing, no alignment."""
    return _STATEMENTS[type(s)](s)


# --- the file -------------------------------------------------------------------------------


@dataclass
class _Item:
    first: int  # first source line
    last: int  # last source line
    code: str  # the line(s) to write, without the trailing comment
    statement: ast.Statement | None = None
    comment: ast.Comment | None = None  # a trailing comment
    verbatim: bool = False


def _items(module: ast.Module) -> list[_Item]:
    src = module.source
    comments = sorted(module.comments, key=lambda c: c.span.start)
    items: list[_Item] = []
    ci = 0
    for s in module.statements:
        span = s.span
        while ci < len(comments) and comments[ci].span.start < span.start:
            c = comments[ci]
            items.append(_Item(c.span.line, c.span.line, c.text.rstrip()))
            ci += 1
        inside = []
        while ci < len(comments) and comments[ci].span.start < span.end:
            inside.append(comments[ci])
            ci += 1
        trailing = None
        if ci < len(comments) and comments[ci].span.line == span.end_line:
            trailing = comments[ci]
            ci += 1
        if inside:
            end = trailing.span.end if trailing else span.end
            lines = [ln.rstrip() for ln in src[span.start : end].replace("\r\n", "\n").split("\n")]
            items.append(_Item(span.line, span.end_line, "\n".join(lines), s, verbatim=True))
        else:
            items.append(_Item(span.line, span.end_line, format_statement(s), s, trailing))
    for c in comments[ci:]:
        items.append(_Item(c.span.line, c.span.line, c.text.rstrip()))
    return items


def _align_tasks(items: list[_Item]) -> None:
    """Align each run of task declarations not separated by a blank line or another statement.

    Comment lines between two tasks do not break the run.
    """
    run: list[tuple[_Item, ast.TaskStmt]] = []

    def flush() -> None:
        if len(run) >= 2:
            width = max(len(t.name.text) for _, t in run)
            heads = [f"task {t.name.text:<{width}} = {format_expr(t.kind)}" for _, t in run]
            column = max(len(h) for h in heads) + _GAIN_GAP
            for (item, t), head in zip(run, heads, strict=True):
                gain = "" if t.gain is None else f"gain {format_expr(t.gain)}"
                item.code = f"{head:<{column}}{gain}" if gain else head
        run.clear()

    previous: _Item | None = None
    for item in items:
        task = item.statement if isinstance(item.statement, ast.TaskStmt) else None
        if item.verbatim:
            task = None
        gap = previous is not None and item.first > previous.last + 1
        if gap or (item.statement is not None and task is None):
            flush()
        if task is not None:
            run.append((item, task))
        previous = item
    flush()


def _indent(items: list[_Item]) -> list[str]:
    """The indentation of each item: inside a phase (after ``phase``, up to its ``end``)."""
    depth = 0
    out = []
    for item in items:
        if isinstance(item.statement, ast.EndStmt):
            depth = max(0, depth - 1)
        out.append(_PHASE_INDENT * depth)
        if isinstance(item.statement, ast.PhaseStmt):
            depth += 1
    return out


def format_module(module: ast.Module) -> str:
    """The canonical text of a whole (syntactically valid) module."""
    items = _items(module)
    _align_tasks(items)
    out: list[str] = []
    previous: _Item | None = None
    for item, indent in zip(items, _indent(items), strict=True):
        if previous is not None and item.first > previous.last + 1:
            out.append("")
        line = indent + item.code
        if item.comment is not None:
            column = item.comment.span.column - 1
            pad = column - len(line) if column - len(line) >= 2 else 2
            line = f"{line}{' ' * pad}{item.comment.text.rstrip()}"
        out.append(line)
        previous = item
    return "\n".join(out) + "\n" if out else ""
