"""The checker: a parsed mission -> a :class:`~sotlang.checked.CheckedMission` and diagnostics.

One pass over the statements in file order, after a first pass that declares every name
(so tasks, objects and plans may be used before their declaration; constants may not, E207).
Names resolve against the mission, the robot profile (``runtime.robots.profile``, PyYAML
only) and the registries (:mod:`sotlang.signatures`); units are checked and converted to SI
once. Every problem is collected. The mission is returned even when there are errors (with
the parts that did not check left out), so that the lint rules can still look at the rest;
``CheckResult.ok`` says whether it is complete and valid.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from runtime.errors import ProfileError
from runtime.robots.profile import (
    ROBOTS_ENV,
    RobotProfile,
    available_robots,
    load_profile,
    profile_dirs,
)
from sotlang import ast, checked, codes
from sotlang.calls import Binder
from sotlang.declarations import (
    check_avoid,
    check_motion,
    check_object,
    check_plan,
    check_stack,
    check_task,
)
from sotlang.diagnostic_limit import DiagnosticList
from sotlang.diagnostics import Diagnostic, has_errors
from sotlang.expressions import Expressions
from sotlang.overrides import OBJECT_ATTRIBUTES, apply_override, parse_overrides
from sotlang.paramtypes import Ref
from sotlang.parser import ParseResult
from sotlang.phase_check import check_entry, check_phase, check_phase_stack
from sotlang.phases import Blocks, phase_blocks
from sotlang.rule_check import check_rule
from sotlang.scope import Scope, suggest
from sotlang.seed import SEED_RANGE, parse_seed
from sotlang.signatures import TASK_KINDS
from sotlang.spans import SourceSpan
from sotlang.state import CheckState
from sotlang.units import FREQUENCY, NUMBER, RATE, TIME

__all__ = ["CheckResult", "check"]

_ONCE = (
    ast.MissionStmt,
    ast.RobotStmt,
    ast.ControlStmt,
    ast.CameraStmt,
    ast.SeedStmt,
    ast.LimitStmt,
    ast.ViewStmt,
    ast.StackStmt,
    ast.SmoothStmt,
)
_KEYWORD = {
    ast.MissionStmt: "mission",
    ast.RobotStmt: "robot",
    ast.ControlStmt: "control",
    ast.CameraStmt: "camera",
    ast.SeedStmt: "seed",
    ast.LimitStmt: "limit",
    ast.ViewStmt: "view",
    ast.StackStmt: "stack",
    ast.SmoothStmt: "smooth",
}


@dataclass(frozen=True)
class CheckResult:
    mission: checked.CheckedMission
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)


def check(parsed: ParseResult, overrides: Mapping[str, str] | None = None) -> CheckResult:
    """Check a parsed mission; ``overrides`` replace constants (``{"d_max": "0.7 m"}``)."""
    module = parsed.module
    diags = DiagnosticList(module.path, parsed.diagnostics)
    header = [s for s in module.statements if isinstance(s, ast.MissionStmt | ast.RobotStmt)]
    blocks = phase_blocks(module.statements)
    diags.extend(blocks.diagnostics)
    _structure(module, parsed, diags, blocks)
    profile, robot = _robot(module, parsed, diags)
    scope = Scope(profile, parsed.broken)
    exprs = Expressions(scope, diags)
    binder = Binder(scope, exprs, diags)
    exprs.bind_call = lambda fn, call: _bind_signal(binder, fn, call)
    st = CheckState(module, profile, scope, diags, exprs, binder, robot=robot)
    for h in header:
        if isinstance(h, ast.MissionStmt):
            st.name = st.name or h.name.text
    _declare(st)
    for name, (stmt, text) in parse_overrides(overrides or {}, diags).items():
        st.overrides[name] = (stmt, text)
    _unknown_overrides(st)
    for i, s in enumerate(module.statements):
        st.phase = blocks.phase_of(i)
        handler = _HANDLERS.get(type(s))
        if handler is not None:
            handler(st, s)
    st.phase = None
    mission = checked.CheckedMission(
        name=st.name,
        robot=st.robot,
        control_hz=st.control_hz,
        cameras=st.cameras,
        camera_hz=st.camera_hz,
        seed=st.seed,
        consts=MappingProxyType(st.consts),
        objects=MappingProxyType(st.objects),
        motions=MappingProxyType(st.motions),
        plans=MappingProxyType(st.plans),
        tasks=MappingProxyType(st.tasks),
        stack=st.stack,
        smooth_rate=st.smooth_rate,
        constraints=tuple(st.constraints),
        rules=tuple(st.rules),
        source=module.source,
        path=module.path,
        phases=MappingProxyType(st.phases),
        time_limit=st.time_limit,
        view=st.view,
    )
    return CheckResult(mission, diags.result())


def _bind_signal(binder: Binder, fn: Any, call: ast.Call) -> dict[str, checked.Value] | None:
    args, ok = binder.bind(fn, call)
    return args if ok else None


def _structure(
    module: ast.Module, parsed: ParseResult, diags: list[Diagnostic], blocks: Blocks
) -> None:
    """The header comes first; singletons appear once (a phase's own ``stack`` is its
    business, :mod:`sotlang.phase_check`); the file is not empty."""
    statements = module.statements
    start = SourceSpan.point(module.path)
    if not statements:
        if not parsed.diagnostics:
            diags.append(
                codes.EMPTY(
                    start,
                    "the file has no statements",
                    help="a mission starts with 'mission NAME' and 'robot NAME'",
                )
            )
        return
    missions = [s for s in statements if isinstance(s, ast.MissionStmt)]
    if not missions and "mission" not in parsed.broken_headers:
        first = statements[0].span
        diags.append(
            codes.NO_HEADER(
                SourceSpan.point(module.path, first.line, first.column, first.start),
                "the mission has no 'mission NAME' statement",
                help="start the file with 'mission <name>'",
            )
        )
    elif missions and not isinstance(statements[0], ast.MissionStmt):
        diags.append(
            codes.MISPLACED(
                missions[0].span,
                "'mission' must be the first statement",
                note=f"the first statement is at line {statements[0].span.line}",
            )
        )
    seen: dict[type, ast.Statement] = {}
    for i, s in enumerate(statements):
        if isinstance(s, ast.StackStmt) and blocks.phase_of(i) is not None:
            continue
        if isinstance(s, _ONCE):
            first_stmt = seen.get(type(s))
            if first_stmt is not None:
                kw = _KEYWORD[type(s)]
                diags.append(
                    codes.REPEATED(
                        s.span,
                        f"'{kw}' is given twice",
                        note=f"first given at line {first_stmt.span.line}",
                    )
                )
            else:
                seen[type(s)] = s


def _where_profiles_are(name: str) -> str:
    searched = [str(d) for d in profile_dirs()[:-1]]
    if searched:
        return f"no {name}.yaml in {', '.join(searched)} (a profile's file is named after it)"
    return f"a profile of your own is found with --robots DIR or ${ROBOTS_ENV}"


def _robot(
    module: ast.Module, parsed: ParseResult, diags: list[Diagnostic]
) -> tuple[RobotProfile | None, str]:
    robots = [s for s in module.statements if isinstance(s, ast.RobotStmt)]
    known = available_robots()
    if not robots:
        if module.statements and "robot" not in parsed.broken_headers:
            first = module.statements[0].span
            diags.append(
                codes.NO_ROBOT(
                    first,
                    "the mission does not say which robot it runs on",
                    help=f"add 'robot NAME'; known robots: {', '.join(known)}",
                )
            )
        return None, ""
    name = robots[0].name
    if name.text not in known:
        diags.append(
            codes.UNKNOWN_ROBOT(
                name.span,
                f"unknown robot '{name.text}'; known robots: {', '.join(known) or 'none'}",
                help=suggest(name.text, known) or _where_profiles_are(name.text),
            )
        )
        return None, name.text
    try:
        return load_profile(name.text), name.text
    except ProfileError as exc:
        diags.append(
            codes.UNKNOWN_ROBOT(
                name.span, f"the profile of robot '{name.text}' cannot be read: {exc}"
            )
        )
        return None, name.text


def _declare(st: CheckState) -> None:
    for s in st.module.statements:
        kind = ast.DECLARING.get(type(s))
        if kind is None:
            continue
        name: ast.Name = s.name  # type: ignore[union-attr]
        if st.scope.declare(kind, name, st.diags):
            if isinstance(s, ast.ConstStmt):
                st.exprs.later_consts[name.text] = name.span.line
            elif isinstance(s, ast.TaskStmt) and s.kind.func.text in TASK_KINDS:
                st.exprs.task_errors[name.text] = TASK_KINDS[s.kind.func.text].error
                st.exprs.task_kinds[name.text] = s.kind.func.text


def _unknown_overrides(st: CheckState) -> None:
    consts = st.exprs.later_consts
    objects = [s.name.text for s in st.module.statements if isinstance(s, ast.ObjectStmt)]
    for name, (stmt, text) in list(st.overrides.items()):
        if "." in name:
            obj, _, attr = name.partition(".")
            wrong = None
            if obj not in objects:
                wrong = f"--set names unknown object '{obj}'", suggest(obj, objects)
            elif attr not in OBJECT_ATTRIBUTES:
                what = ", ".join(f"{obj}.{a}" for a in OBJECT_ATTRIBUTES)
                wrong = f"--set cannot set an object's '{attr}'", f"what it can: {what}"
            if wrong is not None:
                st.diags.append(
                    codes.UNKNOWN_OVERRIDE(
                        stmt.name.span, wrong[0], help=wrong[1], source_line=text
                    )
                )
                del st.overrides[name]
            continue
        if name not in consts:
            st.diags.append(
                codes.UNKNOWN_OVERRIDE(
                    stmt.name.span,
                    f"--set names unknown constant '{name}'",
                    help=suggest(name, consts),
                    source_line=text,
                )
            )
            del st.overrides[name]


def _const(st: CheckState, s: ast.ConstStmt) -> None:
    name = s.name.text
    if st.exprs.later_consts.get(name) != s.name.span.line or name in st.consts:
        return  # not declared (duplicate or reserved): reported already
    t = st.exprs.check(s.value)
    del st.exprs.later_consts[name]
    if t is None:
        st.scope.poison(name)  # reported inside its value; its uses are not errors again
        return
    if t.dim is None or not t.constant:
        what = "a signal" if not t.constant else t.describe()
        st.diags.append(
            codes.NOT_CONSTANT(
                s.value.span, f"a constant must be a number or a quantity, not {what}"
            )
        )
        st.scope.poison(name)
        return
    value, overridden = t.value, False
    if name in st.overrides:
        ovr = apply_override(st, name, st.overrides[name], t)
        if ovr is not None:
            value, overridden = ovr, True
    if not isinstance(value, float | tuple):
        st.scope.poison(name)
        return
    st.consts[name] = checked.Const(name, value, t.dim, overridden, s.span)
    st.exprs.consts[name] = st.consts[name]


def _control(st: CheckState, s: ast.ControlStmt) -> None:
    v = st.constant(s.rate, FREQUENCY, "the control rate")
    if v is not None and _first(st, s):
        st.control_hz = v


def _camera(st: CheckState, s: ast.CameraStmt) -> None:
    refs = [st.scope.resolve(n, Ref(("camera",)), st.diags) for n in s.cameras]
    v = st.constant(s.rate, FREQUENCY, "the camera rate")
    if _first(st, s):
        st.cameras = tuple(r.name for r in refs if r is not None)
        st.camera_hz = v


def _seed(st: CheckState, s: ast.SeedStmt) -> None:
    v = st.constant(s.value, NUMBER, "the seed")
    if v is None:
        return
    written = _written_number(st, s.value)
    try:
        if written is not None:
            seed = parse_seed(written)
        elif v.is_integer() and abs(v) < 2**53:  # an expression: exact below 2**53
            seed = parse_seed(str(int(v)))
        else:
            raise ValueError(
                f"must be a whole number in {SEED_RANGE}, got {v:.17g}"
                + (": write it as a number, not an expression" if v.is_integer() else "")
            )
    except ValueError as exc:
        st.diags.append(codes.OUT_OF_RANGE(s.value.span, f"the seed {exc}"))
        return
    if _first(st, s):
        st.seed = seed


def _written_number(st: CheckState, e: ast.Expr) -> str | None:
    """The text of the plain number ``e`` stands for: a number without a unit, a negated one,
    or a constant (its ``--set`` value, else its declaration) that is one; None otherwise.
    A seed is read from it exactly, not through a float."""
    sign, seen = "", set()
    while True:
        if isinstance(e, ast.Neg):
            sign, e = ("" if sign else "-"), e.operand
        elif isinstance(e, ast.Number):
            return sign + e.text if e.unit is None else None
        elif isinstance(e, ast.Name) and e.text in st.consts and e.text not in seen:
            seen.add(e.text)
            const = st.consts[e.text]
            stmt = st.overrides[e.text][0] if const.overridden else _const_statement(st, e.text)
            if stmt is None:
                return None
            e = stmt.value
        else:
            return None


def _const_statement(st: CheckState, name: str) -> ast.ConstStmt | None:
    for s in st.module.statements:
        if isinstance(s, ast.ConstStmt) and s.name.text == name:
            return s
    return None


def _limit(st: CheckState, s: ast.LimitStmt) -> None:
    v = st.constant(s.value, TIME, "the time limit")
    if v is None:
        return
    if not v > 0:
        st.diags.append(
            codes.OUT_OF_RANGE(s.value.span, f"the time limit must be more than 0 s, got {v:g} s")
        )
    elif _first(st, s):
        st.time_limit = v


def _view(st: CheckState, s: ast.ViewStmt) -> None:
    """``view FRAME``: a frame of the robot profile (E201 with a suggestion otherwise)."""
    ref = st.scope.resolve(s.frame, Ref(("frame",)), st.diags)
    if ref is not None and _first(st, s):
        st.view = ref.name


def _stack(st: CheckState, s: ast.StackStmt) -> None:
    if st.phase is not None:
        check_phase_stack(st, s)
    elif _first(st, s):
        check_stack(st, s)


def _smooth(st: CheckState, s: ast.SmoothStmt) -> None:
    v = st.constant(s.rate, RATE, "the smoothing rate μ")
    if v is not None and _first(st, s):
        st.smooth_rate = v


def _first(st: CheckState, s: ast.Statement) -> bool:
    """True for the first statement of its kind (a repeated one is reported, not used)."""
    return st.firsts.setdefault(type(s), s) is s


_HANDLERS: dict[type, Callable[[CheckState, Any], None]] = {
    ast.ConstStmt: _const,
    ast.ControlStmt: _control,
    ast.CameraStmt: _camera,
    ast.SeedStmt: _seed,
    ast.LimitStmt: _limit,
    ast.ViewStmt: _view,
    ast.SmoothStmt: _smooth,
    ast.ObjectStmt: check_object,
    ast.MotionStmt: check_motion,
    ast.PlanStmt: check_plan,
    ast.TaskStmt: check_task,
    ast.AvoidStmt: check_avoid,
    ast.StackStmt: _stack,
    ast.Rule: check_rule,
    ast.PhaseStmt: check_phase,
    ast.EntryStmt: check_entry,
}
