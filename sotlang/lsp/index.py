"""What the editor features need to know about one analysed text, as small plain values.

Built once per analysed version from lint's own syntax tree and checked mission
(:func:`sotlang.api.analyse_text`), in the worker process that analysed it, and sent to the
server: the declarations (name, kind, where, the statement, a summary of its value in SI),
every use of a declared name, and the outline for document symbols. Hover, completion, go to
definition, references and symbols answer from the last index of a document (offsets into the
text of the version it was built from), so that no request waits for a parse.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass

from sotlang import ast, checked
from sotlang.phases import phase_blocks
from sotlang.units import RATE, format_quantity

__all__ = ["Index", "Outline", "Symbol", "build_index"]


@dataclass(frozen=True)
class Symbol:
    """A declared name: its kind, its offsets, its statement's offsets and text, its value."""

    name: str
    kind: str  # task | object | plan | const | phase
    start: int
    end: int
    statement: tuple[int, int]
    text: str  # the declaring statement as written (its first 400 characters)
    value: str = ""  # what the checker made of it, in SI: "0.8 m", "posture, gain 5 /s"


@dataclass(frozen=True)
class Outline:
    """One entry of the document's outline (a statement), with the entries inside it."""

    label: str
    kind: str  # mission | const | object | motion | plan | task | stack | avoid | rule | phase
    start: int
    end: int
    name_start: int
    name_end: int
    children: tuple[Outline, ...] = ()


@dataclass(frozen=True)
class Index:
    robot: str | None
    symbols: dict[str, Symbol]  # the first declaration of each name, in file order
    references: dict[str, tuple[tuple[int, int], ...]]  # uses of each declared name
    outline: tuple[Outline, ...]
    stack: tuple[str, ...] = ()  # the initial stack, highest priority first

    def names(self, kind: str) -> list[str]:
        return [s.name for s in self.symbols.values() if s.kind == kind]


EMPTY = Index(None, {}, {}, ())


#: The field types of the tree that never hold a name (the annotations are strings).
_PLAIN = frozenset(
    {"str", "str | None", "int", "float", "SourceSpan", "String", "Unit | None"}
    | {"tuple[Comment, ...]"}
)
#: Names that are not references: the kind or function of a call, a keyword argument's name.
_NOT_REFERENCES = {(ast.Call, "func"), (ast.Argument, "keyword")}
_VISIT: dict[type, tuple[str, ...]] = {}


def _fields(kind: type) -> tuple[str, ...]:
    """The fields of a node type that may hold a name (a long mission has many nodes: this
    is asked once per type, not once per node)."""
    found = _VISIT.get(kind)
    if found is None:
        found = tuple(
            f.name
            for f in dataclasses.fields(kind)
            if str(f.type) not in _PLAIN and (kind, f.name) not in _NOT_REFERENCES
        )
        _VISIT[kind] = found
    return found


def _names(node: object) -> Iterator[ast.Name]:
    """Every name a node refers to: not keyword-argument names, not the names of calls."""
    stack = [node]
    while stack:
        n = stack.pop()
        kind = type(n)
        if kind is ast.Name:
            yield n  # type: ignore[misc]
        elif kind is tuple:
            stack.extend(reversed(n))  # type: ignore[call-overload]
        elif dataclasses.is_dataclass(n):
            stack.extend(getattr(n, f) for f in _fields(kind))


def _value(kind: str, name: str, mission: checked.CheckedMission | None) -> str:
    if mission is None:
        return ""
    if kind == "const" and name in mission.consts:
        c = mission.consts[name]
        return format_quantity(c.value, c.dimension) + (" (--set)" if c.overridden else "")
    if kind == "task" and name in mission.tasks:
        t = mission.tasks[name]
        return f"{t.kind}, gain {format_quantity(t.gain, RATE)}, error in {t.error.name}"
    if kind == "object" and name in mission.objects:
        o = mission.objects[name]
        motion = mission.motions.get(name)
        return o.shape + (f", moving: {motion.kind}" if motion else "")
    if kind == "plan" and name in mission.plans:
        return mission.plans[name].kind
    if kind == "phase" and name in mission.phases:
        stack = mission.phases[name].stack
        return "stack " + " > ".join(stack) if stack else "keeps the stack it is entered with"
    return ""


def _label(s: ast.Statement, source: str) -> tuple[str, str, ast.Name | None] | None:
    """(label, kind, the name to select) of a statement shown in the outline, or None."""
    kind = ast.DECLARING.get(type(s))
    if kind is not None:
        name = s.name  # type: ignore[union-attr]
        return name.text, kind, name
    if isinstance(s, ast.MissionStmt):
        return f"mission {s.name.text}", "mission", s.name
    if isinstance(s, ast.MotionStmt):
        return f"motion {s.name.text}", "motion", s.name
    if isinstance(s, ast.StackStmt):
        return "stack " + " > ".join(n.text for n in s.tasks), "stack", None
    if isinstance(s, ast.AvoidStmt):
        return f"avoid {s.constraint.func.text}", "avoid", s.constraint.func
    if isinstance(s, ast.Rule):
        text = " ".join(source[s.span.start : s.span.end].split())
        return (text if len(text) <= 80 else text[:79] + "…"), "rule", None
    if isinstance(s, ast.EntryStmt):
        return "on entry", "rule", None
    return None


def _outline(module: ast.Module) -> tuple[Outline, ...]:
    blocks = phase_blocks(module.statements)
    top: list[Outline] = []
    inner: list[Outline] = []
    phase: ast.PhaseStmt | None = None

    def close(end: int) -> None:
        nonlocal phase, inner
        if phase is not None:
            n = phase.name
            top.append(
                Outline(
                    n.text, "phase", phase.span.start, end, n.span.start, n.span.end, tuple(inner)
                )
            )
        phase, inner = None, []

    for i, s in enumerate(module.statements):
        if isinstance(s, ast.PhaseStmt):
            close(s.span.start)
            phase = s
            continue
        if isinstance(s, ast.EndStmt):
            close(s.span.end)
            continue
        if phase is not None and blocks.phase_of(i) != phase.name.text:
            close(s.span.start)
        found = _label(s, module.source)
        if found is None:
            continue
        label, kind, name = found
        span = name.span if name is not None else s.span
        entry = Outline(label, kind, s.span.start, s.span.end, span.start, span.end)
        (inner if phase is not None else top).append(entry)
    close(len(module.source))
    return tuple(top)


def build_index(module: ast.Module, mission: checked.CheckedMission | None) -> Index:
    """The index of one parsed (and, as far as it went, checked) mission."""
    source = module.source
    symbols: dict[str, Symbol] = {}
    declared_at: set[int] = set()
    robot = None
    for s in module.statements:
        if isinstance(s, ast.RobotStmt) and robot is None:
            robot = s.name.text
        kind = ast.DECLARING.get(type(s))
        if kind is None:
            continue
        name: ast.Name = getattr(s, "name")  # noqa: B009 - every declaring statement has one
        declared_at.add(name.span.start)
        if name.text not in symbols:
            text = source[s.span.start : min(s.span.end, s.span.start + 400)]
            symbols[name.text] = Symbol(
                name.text,
                kind,
                name.span.start,
                name.span.end,
                (s.span.start, s.span.end),
                text,
                _value(kind, name.text, mission),
            )
    refs: dict[str, list[tuple[int, int]]] = {}
    for s in module.statements:
        if isinstance(s, ast.MissionStmt | ast.RobotStmt):
            continue
        for n in _names(s):
            if n.text in symbols and n.span.start not in declared_at:
                refs.setdefault(n.text, []).append((n.span.start, n.span.end))
    stack = mission.stack if mission is not None else ()
    return Index(
        robot,
        symbols,
        {k: tuple(sorted(v)) for k, v in refs.items()},
        _outline(module),
        stack,
    )
