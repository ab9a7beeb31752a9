"""Mission text -> syntax tree (:mod:`sotlang.ast`), with every syntax error as a diagnostic.

Steps: split into logical lines (:mod:`sotlang.lines`), parse each with the one LALR parser
(:mod:`sotlang.grammar`), check the nesting depth of its lark tree without recursion, then
build the frozen AST. A line that does not parse is reported (:mod:`sotlang.syntax_errors`)
and left out; the name it declares, if one can be read, is returned in ``broken`` so that
the checker does not report it again as unknown wherever it is used.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from lark import Token, Tree
from lark.exceptions import UnexpectedInput

from sotlang import ast, codes
from sotlang.diagnostic_limit import DiagnosticList
from sotlang.diagnostics import Diagnostic, Severity
from sotlang.grammar import parser
from sotlang.lines import split_lines
from sotlang.spans import LineIndex, SourceSpan
from sotlang.syntax_errors import explain

__all__ = ["MAX_DEPTH", "ParseResult", "parse"]

#: Deepest nesting of an expression (operators, calls, brackets) the parser accepts.
MAX_DEPTH = 100

_DECLARED = re.compile(r"(const|object|motion|plan|task|phase)\s+([A-Za-z_][A-Za-z0-9_]*)")
_HEADER = re.compile(r"(mission|robot)\b")


@dataclass(frozen=True)
class ParseResult:
    module: ast.Module
    diagnostics: tuple[Diagnostic, ...]
    broken: frozenset[str]  # names declared by statements that did not parse
    broken_headers: frozenset[str]  # "mission"/"robot" statements that did not parse


def parse(text: str, path: str = "<string>") -> ParseResult:
    """Parse a whole mission text. Never raises on any ``str``."""
    index = LineIndex(text, path)
    split = split_lines(text, index)
    diags = DiagnosticList(path, split.diagnostics)
    statements: list[ast.Statement] = []
    broken: set[str] = set()
    headers: set[str] = set()
    for line in split.lines:
        chunk = text[line.start : line.end]
        stmt = _parse_line(chunk, line.start, index, diags) if line.ok else None
        if stmt is not None:
            statements.append(stmt)
            continue
        if m := _DECLARED.match(chunk):
            broken.add(m.group(2))
        if m := _HEADER.match(chunk):
            headers.add(m.group(1))
    comments = tuple(
        ast.Comment(text[a:b].rstrip("\r"), index.span(a, b)) for a, b in split.comments
    )
    module = ast.Module(path, tuple(statements), comments, text)
    return ParseResult(module, diags.result(), frozenset(broken), frozenset(headers))


def _parse_line(
    chunk: str, base: int, index: LineIndex, diags: DiagnosticList
) -> ast.Statement | None:
    try:
        tree = parser().parse(chunk)
    except UnexpectedInput as exc:  # every syntax code is an error
        diags.add(Severity.ERROR, partial(_syntax_error, exc, chunk, base, index))
        return None
    depth = _depth(tree)
    if depth > MAX_DEPTH:
        diags.append(
            codes.TOO_DEEP(
                index.span(base, base + len(chunk)),
                f"this statement nests {depth} levels deep; the limit is {MAX_DEPTH}",
                help="split the expression with 'const' declarations",
            )
        )
        return None
    builder = _Builder(index, base, diags)
    return builder.statement(tree)


def _syntax_error(exc: UnexpectedInput, chunk: str, base: int, index: LineIndex) -> Diagnostic:
    p = explain(exc, chunk)
    span = index.span(base + p.offset, base + p.offset + p.length)
    return p.code(span, p.message, help=p.help)


def _depth(tree: Tree) -> int:
    """Nesting depth of a lark tree, counting each operator of a flat sum or product."""
    deepest = 0
    stack: list[tuple[Any, int]] = [(tree, 1)]
    while stack:
        node, d = stack.pop()
        if not isinstance(node, Tree):
            continue
        if node.data in ("sum", "product"):
            d += len(node.children) // 2
        deepest = max(deepest, d)
        stack.extend((c, d + 1) for c in node.children)
    return deepest


def _decode(raw: str) -> str:
    """Decode the escapes of a string literal (without its quotes)."""
    return re.sub(r"\\(.)", lambda m: {"n": "\n", "t": "\t"}.get(m.group(1), m.group(1)), raw)


class _Builder:
    """Builds AST nodes from one logical line's lark tree (offsets shifted by ``base``)."""

    def __init__(self, index: LineIndex, base: int, diags: list[Diagnostic]) -> None:
        self.index = index
        self.base = base
        self.diags = diags

    def span(self, node: Tree | Token) -> SourceSpan:
        if isinstance(node, Token):
            a, b = node.start_pos or 0, node.end_pos or 0
        else:
            a, b = node.meta.start_pos, node.meta.end_pos
        return self.index.span(self.base + a, self.base + b)

    def name(self, tok: Any) -> ast.Name:
        return ast.Name(str(tok), self.span(tok))

    def names(self, children: list[Any]) -> tuple[ast.Name, ...]:
        return tuple(self.name(c) for c in children if isinstance(c, Token) and c.type == "NAME")

    # --- expressions ------------------------------------------------------------------------

    def expr(self, t: Tree) -> ast.Expr:
        return _EXPRESSIONS[str(t.data)](self, t)

    def number(self, t: Any) -> ast.Number:
        num, unit = t.children
        u = ast.Unit(str(unit), self.span(unit)) if unit is not None else None
        return ast.Number(float(num), u, str(num), self.span(t))

    def tuple_(self, t: Tree) -> ast.Tuple:
        items = tuple(self.expr(c) for c in t.children if isinstance(c, Tree))
        last = t.children[-1]
        unit = ast.Unit(str(last), self.span(last)) if isinstance(last, Token) else None
        return ast.Tuple(items, unit, self.span(t))

    def call(self, t: Tree) -> ast.Call:
        func, *rest = t.children
        args = []
        for a in rest:
            if a is None:
                continue
            if a.data == "keyword":
                key, value = a.children
                args.append(ast.Argument(self.name(key), self.expr(value), self.span(a)))
            else:
                args.append(ast.Argument(None, self.expr(a), self.span(a)))
        return ast.Call(self.name(func), tuple(args), self.span(t))

    def chain(self, t: Tree) -> ast.Expr:
        """A flat ``a op b op c`` of a sum or product, as left-associative BinOps."""
        c = t.children
        left = self.expr(c[0])
        for i in range(1, len(c), 2):
            right = self.expr(c[i + 1])
            left = ast.BinOp(str(c[i].children[0]), left, right, left.span.to(right.span))
        return left

    def compare(self, t: Tree) -> ast.Compare:
        left, op, right = t.children
        return ast.Compare(str(op.children[0]), self.expr(left), self.expr(right), self.span(t))

    def held(self, t: Tree) -> ast.Held:
        operand, duration = t.children
        return ast.Held(self.expr(operand), self.expr(duration), self.span(t))

    def since(self, t: Tree) -> ast.Since:
        (event,) = t.children
        if isinstance(event, Tree) and event.data == "event_action":
            verb, name = event.children
            action = ast.EventAction(str(verb), self.name(name), self.span(event))
            return ast.Since(action, self.span(t))
        return ast.Since(self.expr(event), self.span(t))

    # --- statements -------------------------------------------------------------------------

    def statement(self, t: Tree) -> ast.Statement:
        return _STATEMENTS[str(t.data)](self, t, t.children, self.span(t))

    def rule(self, c: list[Any], s: SourceSpan) -> ast.Rule:
        condition = self.expr(c[0])
        hold = self.expr(c[1].children[0]) if c[1] is not None else None
        if isinstance(hold, ast.BoolOp) and not isinstance(hold.operands[0], _TRUTHS):
            condition, hold = self.for_not_last(c[1], condition, hold)
        return ast.Rule(condition, hold, self.actions(c[2]), s)

    def for_not_last(
        self, tree: Tree, condition: ast.Expr, hold: ast.BoolOp
    ) -> tuple[ast.Expr, ast.Expr]:
        """``when a for 1 s and b``: the duration is ``1 s``, and ``and b`` is misplaced.

        One error at ``for``; the rule is then checked as ``a and b for 1 s``, so that a
        mistake elsewhere in it is still reported (and nothing twice)."""
        duration, rest = hold.operands[0], hold.operands[1:]

        def source(start: int, end: int) -> str:  # on one line, even if written over several
            return " ".join(self.index.text[start:end].split())

        written = source(self.span(tree).start, duration.span.end)  # 'for 1 s'
        after = source(duration.span.end, hold.span.end)  # 'and time > 2 s'
        whole = source(condition.span.start, condition.span.end)
        self.diags.append(
            codes.FOR_NOT_LAST(
                self.span(tree).to(duration.span),
                f"'for DURATION' ends the condition and must come last, but '{after}' "
                f"follows '{written}'",
                help=f"move '{written}' to the end, 'when {whole} {after} {written}: ...', "
                f"or, to give only '{whole}' the duration, bracket it with it: "
                f"'when ({whole} {written}) {after}: ...'",
                note="outside brackets, 'for' applies to the whole condition",
            )
        )
        joined = ast.BoolOp(hold.op, (condition, *rest), condition.span.to(hold.span))
        return joined, duration

    def actions(self, t: Tree) -> tuple[ast.Action, ...]:
        out: list[ast.Action] = []
        for c in t.children:
            if isinstance(c, Token):  # a bare name after a comma: one more task to pop
                prev = out[-1] if out else None
                if isinstance(prev, ast.Pop):
                    tasks = (*prev.tasks, self.name(c))
                    out[-1] = ast.Pop(tasks, prev.span.to(self.span(c)))
                else:
                    self.diags.append(
                        codes.SYNTAX(
                            self.span(c),
                            f"expected an action after ',', found '{c}'",
                            help="only 'pop' takes several tasks: 'pop a, b'",
                        )
                    )
                continue
            out.append(_ACTIONS[str(c.data)](self, c, c.children, self.span(c)))
        return tuple(out)


_EXPRESSIONS: dict[str, Callable[[_Builder, Tree], ast.Expr]] = {
    "number": _Builder.number,
    "tuple": _Builder.tuple_,
    "call": _Builder.call,
    "name": lambda b, t: b.name(t.children[0]),
    "string": lambda b, t: ast.String(_decode(str(t.children[0])[1:-1]), b.span(t)),
    "neg": lambda b, t: ast.Neg(b.expr(t.children[0]), b.span(t)),
    "not_op": lambda b, t: ast.Not(b.expr(t.children[0]), b.span(t)),
    "sum": _Builder.chain,
    "product": _Builder.chain,
    "comparison": _Builder.compare,
    "held": _Builder.held,
    "since": _Builder.since,
    "and_test": lambda b, t: ast.BoolOp("and", tuple(b.expr(c) for c in t.children), b.span(t)),
    "or_test": lambda b, t: ast.BoolOp("or", tuple(b.expr(c) for c in t.children), b.span(t)),
}

_Build = Callable[[_Builder, Tree, list[Any], SourceSpan], Any]
_TRUTHS = (ast.BoolOp, ast.Compare, ast.Not)  # an operand that is a condition, not a duration


def _gain(b: _Builder, g: Tree | None) -> ast.Expr | None:
    return b.expr(g.children[0]) if g is not None else None


_STATEMENTS: dict[str, _Build] = {
    "mission": lambda b, t, c, s: ast.MissionStmt(b.name(c[0]), s),
    "robot": lambda b, t, c, s: ast.RobotStmt(b.name(c[0]), s),
    "control": lambda b, t, c, s: ast.ControlStmt(b.expr(c[0]), s),
    "camera": lambda b, t, c, s: ast.CameraStmt(b.names(c[:-1]), b.expr(c[-1]), s),
    "seed": lambda b, t, c, s: ast.SeedStmt(b.expr(c[0]), s),
    "limit": lambda b, t, c, s: ast.LimitStmt(b.expr(c[0]), s),
    "view": lambda b, t, c, s: ast.ViewStmt(b.name(c[0]), s),
    "const": lambda b, t, c, s: ast.ConstStmt(b.name(c[0]), b.expr(c[1]), s),
    "object": lambda b, t, c, s: ast.ObjectStmt(b.name(c[0]), b.call(c[1]), s),
    "motion": lambda b, t, c, s: ast.MotionStmt(b.name(c[0]), b.call(c[1]), s),
    "plan": lambda b, t, c, s: ast.PlanStmt(b.name(c[0]), b.call(c[1]), s),
    "task": lambda b, t, c, s: ast.TaskStmt(b.name(c[0]), b.call(c[1]), _gain(b, c[2]), s),
    "stack": lambda b, t, c, s: ast.StackStmt(b.names(c), s),
    "smooth": lambda b, t, c, s: ast.SmoothStmt(b.expr(c[0]), s),
    "avoid": lambda b, t, c, s: ast.AvoidStmt(b.call(c[0]), _gain(b, c[1]), s),
    "rule": lambda b, t, c, s: b.rule(c, s),
    "phase": lambda b, t, c, s: ast.PhaseStmt(b.name(c[0]), s),
    "entry": lambda b, t, c, s: ast.EntryStmt(b.actions(c[0]), s),
    "end": lambda b, t, c, s: ast.EndStmt(s),
}


def _push(b: _Builder, t: Tree, c: list[Any], s: SourceSpan) -> ast.Push:
    anchor = c[1]
    if anchor is None:
        return ast.Push(b.name(c[0]), None, None, s)
    relation, target = anchor.children
    return ast.Push(b.name(c[0]), str(relation), b.name(target), s)


_ACTIONS: dict[str, _Build] = {
    "push": _push,
    "pop": lambda b, t, c, s: ast.Pop(b.names(c), s),
    "pop_best": lambda b, t, c, s: ast.PopBest(b.names(c), s),
    "close": lambda b, t, c, s: ast.Close(b.name(c[0]), s),
    "open": lambda b, t, c, s: ast.Open(b.name(c[0]), s),
    "set_gain": lambda b, t, c, s: ast.SetGain(b.name(c[0]), b.expr(c[1]), s),
    "succeed": lambda b, t, c, s: ast.Succeed(s),
    "fail": lambda b, t, c, s: ast.Fail(ast.String(_decode(str(c[0])[1:-1]), b.span(c[0])), s),
    "log": lambda b, t, c, s: ast.Log(ast.String(_decode(str(c[0])[1:-1]), b.span(c[0])), s),
    "go": lambda b, t, c, s: ast.GoTo(b.name(c[0]), s),
}
