"""Types, units and constant folding of expressions.

:meth:`Expressions.check` gives a :class:`Typed` for an AST expression, or ``None`` when it
reported why it cannot. Constant sub-expressions are folded once, in SI (``0.8 * d_max`` is
one :class:`~sotlang.checked.Literal` of 0.52 m whose span shows the text); signals
(``distance(...)``, ``time``...) are allowed only when ``signals`` is on (rule conditions).
Dimensions follow the algebra of :class:`~sotlang.units.Dimension`: ``+ -`` and comparisons
need equal dimensions, ``* /`` multiply them.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from sotlang import ast, checked, codes
from sotlang.diagnostics import Diagnostic
from sotlang.paramtypes import Ref
from sotlang.scope import Scope, a_kind, suggest
from sotlang.signatures import FUNCTIONS, TARGETS, TASK_ERROR, TASK_KINDS
from sotlang.unit_help import NormContext, UnitHelp, unknown_unit_help
from sotlang.units import (
    ATOMS,
    NUMBER,
    TIME,
    Dimension,
    UnitError,
    format_quantity,
    parse_unit,
)

__all__ = ["Expressions", "Typed", "article"]

Number = float | tuple[float, ...]


@dataclass(frozen=True)
class Typed:
    """A checked expression: a quantity (``dim``, tuple ``size``), a truth value, or a string.

    ``value`` is the constant value when there is one; ``node`` the checked tree (conditions).
    """

    dim: Dimension | None  # None: a truth value or a string
    size: int | None
    value: Number | bool | str | None
    node: checked.Condition | None
    is_string: bool = False

    @property
    def is_bool(self) -> bool:
        return self.dim is None and not self.is_string

    @property
    def constant(self) -> bool:
        return self.value is not None

    @property
    def scalar(self) -> float:
        """The constant scalar value (only for constant scalar quantities)."""
        return float(self.value) if isinstance(self.value, int | float) else math.nan

    def describe(self) -> str:
        if self.is_string:
            return "a string"
        if self.dim is None:
            return "a truth value"
        if self.size is not None:
            return f"a tuple of {self.size} {self.dim.name}s"
        return article(self.dim.name)


def article(noun: str) -> str:
    """``an angle``, ``a length``."""
    return f"{'an' if noun[:1] in 'aeiou' else 'a'} {noun}"


_ARITH: dict[str, Callable[[float, float], float]] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "/": operator.truediv,
}
_COMPARE: dict[str, Callable[[float, float], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}


class Expressions:
    """Checks expressions against one mission's scope and its constants (SI values)."""

    def __init__(self, scope: Scope, diags: list[Diagnostic]) -> None:
        self.scope = scope
        self.diags = diags
        self.consts: dict[str, checked.Const] = {}
        self.later_consts: dict[str, int] = {}  # declared further down: name -> line
        self.task_errors: dict[str, Dimension] = {}
        self.task_kinds: dict[str, str] = {}  # task -> its kind, for E301's help
        self.norm_compared: NormContext | None = None  # set while a norm's threshold is checked
        self.signals = False
        self.bind_call: Callable[..., dict[str, checked.Value] | None] | None = None

    def check(self, e: ast.Expr, signals: bool = False) -> Typed | None:
        previous, self.signals = self.signals, signals
        try:
            return _CHECKS[type(e)](self, e)
        finally:
            self.signals = previous

    def sub(self, e: ast.Expr) -> Typed | None:
        return _CHECKS[type(e)](self, e)

    def error(
        self, code: codes.Code, e: ast.Expr | ast.Unit, message: str, **kw: str | None
    ) -> None:
        self.diags.append(code(e.span, message, **kw))

    # --- leaves -----------------------------------------------------------------------------

    def unit(self, u: ast.Unit | None, before: str = "") -> tuple[Dimension, float] | None:
        if u is None:
            return NUMBER, 1.0
        try:
            return parse_unit(u.text)
        except UnitError as err:
            hint = f"did you mean '{err.suggestion}'?" if err.suggestion else None
            named = u.text in self.consts or u.text in self.later_consts
            known = unknown_unit_help(
                UnitHelp(err.atom, u.text, before, self._focal_lengths(), self.norm_compared)
            )
            if known is not None:
                hint = known
            elif named or (hint is None and "/" not in u.text):  # '0.8 d_max': a product
                product = f"{before} * {u.text}" if before else f"* {u.text}"
                hint = (
                    f"a name right after a number is read as a unit; to multiply, write '{product}'"
                )
                if not named:
                    hint = f"units are {', '.join(ATOMS)}; {hint}"
            elif hint is None:  # 'mm/q': a unit, with a part that is none
                hint = f"units are {', '.join(ATOMS)}, divided as in 'm/s' or '/s'"
            self.error(codes.UNKNOWN_UNIT, u, f"unknown unit '{err.atom}'", help=hint)
            return None

    def _focal_lengths(self) -> dict[str, float]:
        profile = self.scope.profile
        return {n: c.focal_px for n, c in profile.cameras.items()} if profile else {}

    def number(self, e: ast.Number) -> Typed | None:
        u = self.unit(e.unit, e.text)
        if u is None:
            return None
        dim, factor = u
        v = e.value * factor
        if not math.isfinite(v):
            self.error(codes.OUT_OF_RANGE, e, f"the number {e.text} is too large")
            return None
        return Typed(dim, None, v, checked.Literal(v, dim, e.span))

    def tuple_(self, e: ast.Tuple) -> Typed | None:
        items = [self.sub(i) for i in e.items]
        if any(i is None for i in items):
            return None
        typed = [i for i in items if i is not None]
        for item, t in zip(e.items, typed, strict=True):
            if t.dim is None or t.size is not None:
                self.error(
                    codes.BAD_OPERATION,
                    item,
                    f"a tuple holds numbers or quantities, not {t.describe()}",
                )
                return None
            if not t.constant:
                self.error(codes.NOT_CONSTANT, item, "the components of a tuple are constants")
                return None
        u = self.unit(e.unit)
        if u is None:
            return None
        dim, factor = u
        if e.unit is not None:
            for item, t in zip(e.items, typed, strict=True):
                if t.dim != NUMBER:
                    self.error(
                        codes.TUPLE_UNIT,
                        item,
                        f"this component is {t.describe()}, inside a tuple in '{e.unit.text}'",
                        help="give the unit once, after the tuple, or on every component",
                    )
                    return None
        else:
            dims = {t.dim for t in typed}
            if len(dims) > 1:
                shown = ", ".join(sorted(d.name for d in dims if d is not None))
                self.error(codes.DIMENSION, e, f"the components of this tuple mix {shown}")
                return None
            dim = typed[0].dim or NUMBER if typed else NUMBER
        values = tuple(t.scalar * factor for t in typed)
        return Typed(dim, len(values), values, None)

    def string(self, e: ast.String) -> Typed:
        return Typed(None, None, e.value, None, is_string=True)

    def name(self, e: ast.Name) -> Typed | None:
        text = e.text
        fn = FUNCTIONS.get(text)
        if fn is not None and fn.bare:
            return self.signal(e, fn.name, {}, fn.returns)
        if text in self.consts:
            c = self.consts[text]
            if isinstance(c.value, tuple):
                return Typed(c.dimension, len(c.value), c.value, None)
            return Typed(c.dimension, None, c.value, checked.Literal(c.value, c.dimension, e.span))
        if text in self.later_consts:
            self.error(
                codes.USED_BEFORE,
                e,
                f"constant '{text}' is used before its declaration "
                f"at line {self.later_consts[text]}",
                help="move the 'const' above its first use",
            )
            return None
        if text in self.scope.broken:
            return None
        kinds = self.scope.kinds_of(text)
        if kinds:
            self.error(codes.WRONG_KIND, e, f"expected a value, but '{text}' is {a_kind(kinds[0])}")
            return None
        hint = self.scope.suggest(
            text,
            ("values", self.signals),
            len(self.consts),
            lambda: [*self.consts, *(["time"] if self.signals else [])],
        )
        self.error(codes.UNKNOWN_NAME, e, f"unknown constant '{text}'", help=hint)
        return None

    # --- signals ----------------------------------------------------------------------------

    def signal(
        self, e: ast.Expr, name: str, args: dict[str, checked.Value], returns: Dimension | str
    ) -> Typed | None:
        if not self.signals:
            self.error(
                codes.NOT_CONSTANT,
                e,
                f"'{name}' is a signal of the running mission; only rule conditions may use it",
            )
            return None
        dim: Dimension | None
        if returns == TASK_ERROR:
            task = args.get("task")
            dim = self.task_errors.get(task.name) if isinstance(task, checked.Ref) else None
            if dim is None:
                return None  # the task did not check: already reported
        else:
            dim = returns if isinstance(returns, Dimension) else None
        return Typed(dim, None, None, checked.Signal(name, MappingProxyType(args), dim, e.span))

    def call(self, e: ast.Call) -> Typed | None:
        fn = FUNCTIONS.get(e.func.text)
        if fn is None and e.func.text in TARGETS:
            self.error(
                codes.TARGET_NOT_ACCEPTED,
                e,
                f"'{e.func.text}(...)' is a target of tasks, not a value",
                help="write it as the target of position() or gripper_axis(), e.g. "
                "'position(right_gripper, point((0.3, -0.2, 0) m, in: waist))'",
            )
            return None
        if fn is None:
            what = "a task kind" if e.func.text in TASK_KINDS else None
            self.error(
                codes.UNKNOWN_FUNCTION,
                e.func,
                f"unknown function '{e.func.text}'"
                + (f": '{e.func.text}' is {what}, declared with 'task'" if what else ""),
                help=None if what else suggest(e.func.text, FUNCTIONS),
            )
            return None
        if fn.bare:
            self.error(
                codes.UNKNOWN_FUNCTION,
                e,
                f"'{fn.name}' is a signal, not a function",
                help=f"write '{fn.name}' without brackets",
            )
            return None
        if not self.signals:
            return self.signal(e, fn.name, {}, fn.returns)
        assert self.bind_call is not None  # set by the checker
        args = self.bind_call(fn, e)
        if args is None:
            return None
        return self.signal(e, fn.name, args, fn.returns)

    # --- operators --------------------------------------------------------------------------

    def neg(self, e: ast.Neg) -> Typed | None:
        t = self.sub(e.operand)
        if t is None:
            return None
        if t.dim is None:
            self.error(codes.BAD_OPERATION, e, f"'-' applies to quantities, not to {t.describe()}")
            return None
        if isinstance(t.value, tuple):
            return Typed(t.dim, t.size, tuple(-v for v in t.value), None)
        if t.constant:
            v = -t.scalar
            return Typed(t.dim, None, v, checked.Literal(v, t.dim, e.span))
        assert t.node is not None
        return Typed(t.dim, None, None, checked.Neg(t.node, t.dim, e.span))

    def binop(self, e: ast.BinOp) -> Typed | None:
        left, right = self.sub(e.left), self.sub(e.right)
        if left is None or right is None:
            return None
        for side, t in ((e.left, left), (e.right, right)):
            if t.dim is None or t.size is not None:
                self.error(
                    codes.BAD_OPERATION,
                    side,
                    f"'{e.op}' applies to scalar quantities, not to {t.describe()}",
                )
                return None
        assert left.dim is not None and right.dim is not None
        if e.op in "+-":
            if left.dim != right.dim:
                self.error(
                    codes.DIMENSION,
                    e,
                    f"cannot {'add' if e.op == '+' else 'subtract'} "
                    f"{left.describe()} and {right.describe()}",
                )
                return None
            dim = left.dim
        else:
            dim = left.dim * right.dim if e.op == "*" else left.dim / right.dim
        if left.constant and right.constant:
            if e.op == "/" and right.value == 0:
                self.error(codes.OUT_OF_RANGE, e.right, "division by zero")
                return None
            v = _ARITH[e.op](left.scalar, right.scalar)
            if not math.isfinite(v):
                self.error(codes.OUT_OF_RANGE, e, "the result of this operation is too large")
                return None
            return Typed(dim, None, v, checked.Literal(v, dim, e.span))
        assert left.node is not None and right.node is not None
        return Typed(dim, None, None, checked.Arith(e.op, left.node, right.node, dim, e.span))

    def compare(self, e: ast.Compare) -> Typed | None:
        left = self.sub(e.left)
        previous, self.norm_compared = self.norm_compared, self._norm_of(e.left)
        try:
            right = self.sub(e.right)
        finally:
            self.norm_compared = previous
        if left is None or right is None:
            return None
        for side, t in ((e.left, left), (e.right, right)):
            if t.dim is None or t.size is not None:
                self.error(
                    codes.BAD_OPERATION,
                    side,
                    f"'{e.op}' compares scalar quantities, not {t.describe()}",
                )
                return None
        if left.dim != right.dim:
            hint = None
            for t, other in ((left, right), (right, left)):
                if t.dim == NUMBER and t.constant and other.dim is not None:
                    shown = format_quantity(t.scalar, other.dim)
                    hint = f"give the threshold a unit, e.g. '{shown}'"
            self.error(
                codes.DIMENSION,
                e,
                f"cannot compare {left.describe()} with {right.describe()}",
                help=hint,
            )
            return None
        if left.constant and right.constant:
            v = _COMPARE[e.op](left.scalar, right.scalar)
            return Typed(None, None, v, checked.Literal(v, None, e.span))
        assert left.node is not None and right.node is not None
        return Typed(None, None, None, checked.Compare(e.op, left.node, right.node, e.span))

    def _norm_of(self, e: ast.Expr) -> NormContext | None:
        """``norm(TASK)`` of a declared task, for the help of a unit its threshold gets wrong."""
        if not (isinstance(e, ast.Call) and e.func.text == "norm" and len(e.args) == 1):
            return None
        arg = e.args[0].value
        kind = self.task_kinds.get(arg.text) if isinstance(arg, ast.Name) else None
        return NormContext(arg.text, kind) if isinstance(arg, ast.Name) and kind else None

    def truth(self, e: ast.Expr) -> Typed | None:
        t = self.sub(e)
        if t is not None and not t.is_bool:
            self.error(
                codes.NOT_BOOLEAN,
                e,
                f"expected a condition, found {t.describe()}",
                help="compare it with a threshold, e.g. '< 0.1 m'" if t.dim is not None else None,
            )
            return None
        return t

    def boolop(self, e: ast.BoolOp) -> Typed | None:
        parts = [self.truth(o) for o in e.operands]
        if any(p is None for p in parts):
            return None
        typed = [p for p in parts if p is not None]
        if all(p.constant for p in typed):
            v = all(p.value for p in typed) if e.op == "and" else any(p.value for p in typed)
            return Typed(None, None, v, checked.Literal(v, None, e.span))
        nodes = tuple(p.node for p in typed if p.node is not None)
        return Typed(None, None, None, checked.BoolOp(e.op, nodes, e.span))

    def held(self, e: ast.Held) -> Typed | None:
        """``(condition for D)``: a truth value, never constant (it depends on how long)."""
        t = self.truth(e.operand)
        d = self.sub(e.duration)
        if t is None or d is None:
            return None
        if not d.constant or d.dim != TIME or d.size is not None:
            what = "a signal" if not d.constant else d.describe()
            self.error(
                codes.DIMENSION if d.constant else codes.NOT_CONSTANT,
                e.duration,
                f"the duration after 'for' must be a constant time, found {what}",
                help="e.g. '(distance(a, b) < 0.1 m for 500 ms)'",
            )
            return None
        if d.scalar < 0:
            self.error(codes.OUT_OF_RANGE, e.duration, "the duration after 'for' must be ≥ 0 s")
            return None
        if not self.signals:
            self.error(codes.NOT_CONSTANT, e, "'for' on a condition belongs in a rule")
            return None
        node = t.node if t.node is not None else checked.Literal(bool(t.value), None, e.span)
        return Typed(None, None, None, checked.Held(node, d.scalar, e.span))

    def since(self, e: ast.Since) -> Typed | None:
        """``since(EVENT)``: a time, read each tick (so only in rule conditions)."""
        if not self.signals:
            self.error(
                codes.NOT_CONSTANT,
                e,
                "'since' is a signal of the running mission; only rule conditions may use it",
            )
            return None
        event = e.event
        if isinstance(event, ast.EventAction):
            ref = self.scope.resolve(event.name, _EVENT_REFS[event.verb], self.diags)
            if ref is None:
                return None
            node: checked.Condition = checked.Since(
                checked.ActionEvent(event.verb, ref.name, event.span), e.span
            )
            return Typed(TIME, None, None, node)
        if isinstance(event, ast.Name) and event.text not in self.consts:
            self.error(
                codes.NOT_BOOLEAN,
                event,
                f"since(...) takes an event, and '{event.text}' is none",
                help=_since_help(event.text, self.scope.kinds_of(event.text)),
            )
            return None
        t = self.truth(event)
        if t is None:
            return None
        inner = t.node if t.node is not None else checked.Literal(bool(t.value), None, event.span)
        return Typed(TIME, None, None, checked.Since(inner, e.span))

    def not_(self, e: ast.Not) -> Typed | None:
        t = self.truth(e.operand)
        if t is None:
            return None
        if t.constant:
            return Typed(None, None, not t.value, checked.Literal(not t.value, None, e.span))
        assert t.node is not None
        return Typed(None, None, None, checked.Not(t.node, e.span))


_CHECKS: dict[type, Callable[[Expressions, Any], Typed | None]] = {
    ast.Number: Expressions.number,
    ast.Tuple: Expressions.tuple_,
    ast.String: Expressions.string,
    ast.Name: Expressions.name,
    ast.Call: Expressions.call,
    ast.Neg: Expressions.neg,
    ast.BinOp: Expressions.binop,
    ast.Compare: Expressions.compare,
    ast.BoolOp: Expressions.boolop,
    ast.Not: Expressions.not_,
    ast.Held: Expressions.held,
    ast.Since: Expressions.since,
}


def _since_help(name: str, kinds: list[str]) -> str:
    """What to write instead of ``since(name)``."""
    if "phase" in kinds:
        return f"the time spent in a phase is 'time_in({name})'"
    if "task" in kinds:
        return f"'since(push {name})' or 'since(pop {name})': when it entered or left the stack"
    if "gripper" in kinds:
        return f"'since(close {name})' or 'since(open {name})': when it was commanded"
    return (
        "an event is 'push T', 'pop T', 'close G', 'open G' (an action), or a condition such "
        "as 'holding(right_gripper, ball)' (the time since it became true)"
    )


_EVENT_REFS = {
    "push": Ref(("task",)),
    "pop": Ref(("task",)),
    "close": Ref(("gripper",)),
    "open": Ref(("gripper",)),
}
"""The namespace of the name after each verb of ``since(VERB NAME)``."""
