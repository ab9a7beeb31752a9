"""The syntax tree of a mission file: frozen dataclasses, each with a :class:`SourceSpan`.

The tree mirrors the text (sotlang/parser.py builds it from the lark tree); meaning (names,
units, types) is the checker's job. Spans are excluded from equality (``compare=False``), so
two trees are equal when they say the same thing, wherever it was written: the formatter's
round-trip test compares ``parse(fmt(x))`` with ``parse(x)`` this way. Parentheses leave no
node; the formatter puts back the ones that precedence needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sotlang.spans import SourceSpan

__all__ = [
    "DECLARING",
    "Action",
    "Argument",
    "AvoidStmt",
    "BinOp",
    "BoolOp",
    "Call",
    "CameraStmt",
    "Close",
    "Comment",
    "Compare",
    "ConstStmt",
    "ControlStmt",
    "EndStmt",
    "EntryStmt",
    "EventAction",
    "Expr",
    "Fail",
    "GoTo",
    "Held",
    "LimitStmt",
    "Log",
    "MissionStmt",
    "Module",
    "MotionStmt",
    "Name",
    "Neg",
    "Not",
    "Number",
    "ObjectStmt",
    "Open",
    "PhaseStmt",
    "PlanStmt",
    "Pop",
    "PopBest",
    "Push",
    "RobotStmt",
    "Rule",
    "SeedStmt",
    "SetGain",
    "Since",
    "SmoothStmt",
    "StackStmt",
    "Statement",
    "String",
    "Succeed",
    "TaskStmt",
    "Tuple",
    "Unit",
    "ViewStmt",
]


# --- leaves ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Name:
    """An identifier: a declared name or a reference (resolved by the checker)."""

    text: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Unit:
    """A unit as written after a number or a tuple: ``cm``, ``/s``, ``cm/s``."""

    text: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Number:
    """A number with an optional unit: ``0.65 m``, ``10 /s``, ``0.1``.

    ``text`` is the number as written (kept by the formatter); equality is on ``value``.
    """

    value: float
    unit: Unit | None
    text: str = field(compare=False)
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Tuple:
    """``(x, y, z) unit``: one unit for every component, or none."""

    items: tuple[Expr, ...]
    unit: Unit | None
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class String:
    """A double-quoted string; ``value`` has its escapes (``\\"``, ``\\\\``) decoded."""

    value: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Argument:
    """One argument of a call, positional (``keyword`` None) or ``keyword: value``."""

    keyword: Name | None
    value: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Call:
    """``name(arg, key: value, ...)``: a task kind, shape, motion, plan, constraint or function."""

    func: Name
    args: tuple[Argument, ...]
    span: SourceSpan = field(compare=False, repr=False)


# --- operators ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Neg:
    operand: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Not:
    operand: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class BinOp:
    """Arithmetic: ``op`` is one of ``+ - * /``; left-associative."""

    op: str
    left: Expr
    right: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Compare:
    """``left op right`` with ``op`` in ``< <= > >= == !=``; comparisons do not chain."""

    op: str
    left: Expr
    right: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class BoolOp:
    """``a and b and c`` or ``a or b``: one flat node per run of the same operator."""

    op: str
    operands: tuple[Expr, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Held:
    """``(operand for duration)``: true once the bracketed condition has held for the duration."""

    operand: Expr
    duration: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class EventAction:
    """``push T``, ``pop T``, ``close G``, ``open G`` as the event of ``since(...)``."""

    verb: str
    name: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Since:
    """``since(EVENT)``: seconds since an action happened or a condition became true."""

    event: EventAction | Expr
    span: SourceSpan = field(compare=False, repr=False)


Expr = Name | Number | Tuple | String | Call | Neg | Not | BinOp | Compare | BoolOp | Held | Since


# --- actions of rules -----------------------------------------------------------------------


@dataclass(frozen=True)
class Push:
    """``push task [after|before anchor]``; without an anchor, at the lowest priority."""

    task: Name
    relation: str | None  # "after" | "before" | None
    anchor: Name | None
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Pop:
    tasks: tuple[Name, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class PopBest:
    """``pop best of (a, b, ...)``: the task whose removal best frees the predicted limit."""

    tasks: tuple[Name, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Close:
    gripper: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Open:
    gripper: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class SetGain:
    task: Name
    value: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Succeed:
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Fail:
    reason: String
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Log:
    message: String
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class GoTo:
    """``go to PHASE``: leave the current phase and enter PHASE."""

    phase: Name
    span: SourceSpan = field(compare=False, repr=False)


Action = Push | Pop | PopBest | Close | Open | SetGain | Succeed | Fail | Log | GoTo


# --- statements -----------------------------------------------------------------------------


@dataclass(frozen=True)
class MissionStmt:
    name: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class RobotStmt:
    name: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class ControlStmt:
    rate: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class CameraStmt:
    cameras: tuple[Name, ...]
    rate: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class SeedStmt:
    value: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class LimitStmt:
    """``limit 60 s``: the mission's time limit."""

    value: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class ViewStmt:
    """``view right_gripper``: the video's camera watches the robot from that frame's side."""

    frame: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class ConstStmt:
    name: Name
    value: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class ObjectStmt:
    name: Name
    shape: Call
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class MotionStmt:
    name: Name  # the object that moves
    motion: Call
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class PlanStmt:
    name: Name
    plan: Call
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class TaskStmt:
    name: Name
    kind: Call
    gain: Expr | None
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class StackStmt:
    tasks: tuple[Name, ...]  # highest priority first
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class SmoothStmt:
    rate: Expr
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class AvoidStmt:
    constraint: Call
    gain: Expr | None
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Rule:
    """``when condition [for hold]: action, ...``"""

    condition: Expr
    hold: Expr | None
    actions: tuple[Action, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class PhaseStmt:
    """``phase NAME``: the statements up to the next ``end`` belong to this phase."""

    name: Name
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class EntryStmt:
    """``on entry: action, ...`` inside a phase: done each time the phase is entered."""

    actions: tuple[Action, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class EndStmt:
    """``end``: closes the phase opened last."""

    span: SourceSpan = field(compare=False, repr=False)


Statement = (
    MissionStmt
    | RobotStmt
    | ControlStmt
    | CameraStmt
    | SeedStmt
    | LimitStmt
    | ViewStmt
    | ConstStmt
    | ObjectStmt
    | MotionStmt
    | PlanStmt
    | TaskStmt
    | StackStmt
    | SmoothStmt
    | AvoidStmt
    | Rule
    | PhaseStmt
    | EntryStmt
    | EndStmt
)

#: The statements that declare a name of the mission, and the kind of name each declares
#: (the checker's scope and the language server's index both read it).
DECLARING: dict[type, str] = {
    ConstStmt: "const",
    ObjectStmt: "object",
    PlanStmt: "plan",
    TaskStmt: "task",
    PhaseStmt: "phase",
}


@dataclass(frozen=True)
class Comment:
    """``# text`` (``text`` includes the ``#``)."""

    text: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Module:
    """A whole mission file: its statements in order, and its comments."""

    path: str
    statements: tuple[Statement, ...]
    comments: tuple[Comment, ...]
    source: str = field(compare=False, repr=False)
