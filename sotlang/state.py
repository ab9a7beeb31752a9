"""What the checker accumulates while it reads a mission, shared by its statement handlers."""

from __future__ import annotations

from dataclasses import dataclass, field

from runtime.robots.profile import RobotProfile
from sotlang import ast, checked, codes
from sotlang.calls import Binder
from sotlang.diagnostics import Diagnostic
from sotlang.expressions import Expressions, article
from sotlang.scope import Scope
from sotlang.units import Dimension, dimension_help

__all__ = ["CheckState"]


@dataclass
class CheckState:
    module: ast.Module
    profile: RobotProfile | None
    scope: Scope
    diags: list[Diagnostic]
    exprs: Expressions
    binder: Binder
    name: str = ""
    robot: str = ""
    control_hz: float = 200.0
    cameras: tuple[str, ...] = ()
    camera_hz: float | None = None
    seed: int = 0
    smooth_rate: float | None = None
    stack: tuple[str, ...] = ()
    consts: dict[str, checked.Const] = field(default_factory=dict)
    objects: dict[str, checked.Object] = field(default_factory=dict)
    motions: dict[str, checked.Motion] = field(default_factory=dict)
    plans: dict[str, checked.Plan] = field(default_factory=dict)
    tasks: dict[str, checked.Task] = field(default_factory=dict)
    constraints: list[checked.Constraint] = field(default_factory=list)
    rules: list[checked.Rule] = field(default_factory=list)
    rule_count: int = 0
    overrides: dict[str, tuple[ast.ConstStmt, str]] = field(default_factory=dict)
    firsts: dict[type, object] = field(default_factory=dict)  # first statement of each type
    time_limit: float | None = None  # s, the mission's `limit`
    view: str | None = None  # the frame of the mission's `view`
    phase: str | None = None  # the phase of the statement being checked (None: outside)
    phases: dict[str, checked.Phase] = field(default_factory=dict)  # in file order

    def text(self, span_start: int, span_end: int) -> str:
        return self.module.source[span_start:span_end]

    def constant(self, e: ast.Expr, dim: Dimension, what: str) -> float | None:
        """A constant scalar of dimension ``dim`` (SI), or None (reported)."""
        t = self.exprs.check(e)
        if t is None:
            return None
        if not t.constant:
            self.diags.append(codes.NOT_CONSTANT(e.span, f"{what} must be a constant"))
            return None
        if t.dim != dim or t.size is not None:
            hint = None
            if t.dim is not None and t.size is None:
                written = e.text if isinstance(e, ast.Number) else f"{t.scalar:.6g}"
                hint = dimension_help(written, t.scalar, t.dim, dim)
            elif t.size is not None:
                hint = f"{what} is one value, not a tuple"
            self.diags.append(
                codes.DIMENSION(
                    e.span, f"{what} must be {article(dim.name)}, found {t.describe()}", help=hint
                )
            )
            return None
        return t.scalar
