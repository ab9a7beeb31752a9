"""Checking declarations against the registries: objects, motions, plans, tasks, constraints, stack.

Each ``KIND(arguments)`` is looked up in its registry (:mod:`sotlang.signatures`), unknown
kinds get "did you mean" (E202), arguments are bound and checked (:mod:`sotlang.calls`).
Gains are rates in 1/s (λ of ė* = −λe, §II-A; κ of eq. 4).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from sotlang import ast, checked, codes
from sotlang.overrides import apply_position_override
from sotlang.paramtypes import Ref
from sotlang.scope import suggest
from sotlang.signatures import CONSTRAINTS, MOTIONS, PLANS, SHAPES, TASK_KINDS, Signature
from sotlang.state import CheckState
from sotlang.targets import own_frame_point
from sotlang.units import RATE

__all__ = ["check_avoid", "check_motion", "check_object", "check_plan", "check_stack", "check_task"]

_TASK_REF = Ref(("task",))


def _lookup(
    st: CheckState, call: ast.Call, registry: dict[str, Signature], what: str
) -> Signature | None:
    sig = registry.get(call.func.text)
    if sig is None:
        hint = suggest(call.func.text, registry)
        note = None if hint else f"{what}s: {', '.join(registry)}"
        st.diags.append(
            codes.UNKNOWN_KIND(
                call.func.span, f"unknown {what} '{call.func.text}'", help=hint, note=note
            )
        )
    return sig


def _bind(
    st: CheckState, call: ast.Call, registry: dict[str, Signature], what: str
) -> tuple[str, MappingProxyType[str, checked.Value]] | None:
    sig = _lookup(st, call, registry, what)
    if sig is None:
        return None
    args, ok = st.binder.bind(sig, call)
    return (sig.name, MappingProxyType(args)) if ok else None


def check_object(st: CheckState, s: ast.ObjectStmt) -> None:
    bound = _bind(st, s.shape, SHAPES, "object shape")
    if bound is None:
        return
    args = bound[1]
    key = f"{s.name.text}.at"
    if key in st.overrides:  # --set OBJECT.at: where it starts, as a sweep's --vary does
        at = apply_position_override(st, key, st.overrides[key])
        if at is None:
            return
        args = MappingProxyType({**args, "at": at})
    st.objects[s.name.text] = checked.Object(s.name.text, bound[0], args, s.span)


def check_motion(st: CheckState, s: ast.MotionStmt) -> None:
    target = st.scope.resolve(s.name, Ref(("object",)), st.diags)
    bound = _bind(st, s.motion, MOTIONS, "motion")
    if target is None or bound is None:
        return
    first = st.motions.get(target.name)
    if first is not None:
        st.diags.append(
            codes.DUPLICATE(
                s.name.span,
                f"object '{target.name}' already has a motion, at line {first.span.line}",
                help="an object moves in one way; keep one 'motion' statement",
            )
        )
        return
    st.motions[target.name] = checked.Motion(target.name, bound[0], bound[1], s.span)


def check_plan(st: CheckState, s: ast.PlanStmt) -> None:
    bound = _bind(st, s.plan, PLANS, "walking plan")
    if bound is not None:
        st.plans[s.name.text] = checked.Plan(s.name.text, bound[0], bound[1], s.span)


def _gain(st: CheckState, gain: ast.Expr | None, owner: str, span: ast.Call) -> float | None:
    if gain is None:
        st.diags.append(
            codes.NO_GAIN(
                span.span, f"{owner} has no gain", help="add 'gain <rate>', e.g. 'gain 2 /s'"
            )
        )
        return None
    return st.constant(gain, RATE, "a gain")


def check_task(st: CheckState, s: ast.TaskStmt) -> None:
    bound = _bind(st, s.kind, TASK_KINDS, "task kind")  # type: ignore[arg-type]
    gain = _gain(st, s.gain, f"task '{s.name.text}'", s.kind)
    if bound is None or gain is None:
        return
    if bound[0] == "posture" and not _posture_fits(st, s.kind, bound[1]):
        return
    own = own_frame_point(bound[0], bound[1], st.profile)
    if own is not None:
        point, frame = own
        st.diags.append(
            codes.TARGET_IN_OWN_FRAME(
                point.span,
                f"the target is a point of '{frame}', the frame this task moves: "
                "its error never changes",
                help="give the point in another frame (e.g. 'in: waist') or in the world",
            )
        )
        return
    kind = TASK_KINDS[bound[0]]
    st.tasks[s.name.text] = checked.Task(s.name.text, kind.name, bound[1], gain, kind.error, s.span)


def _posture_fits(st: CheckState, call: ast.Call, args: Mapping[str, checked.Value]) -> bool:
    """A posture target given per joint has one angle for each joint of the group."""
    group, target = args.get("group"), args.get("target")
    if st.profile is None or not isinstance(group, checked.Ref) or not isinstance(target, tuple):
        return True
    joints = st.profile.joint_groups[group.name]
    if len(target) == len(joints):
        return True
    where = next(
        (
            a
            for i, a in enumerate(call.args)
            if (a.keyword and a.keyword.text == "target") or i == 1
        ),
        call,
    )
    st.diags.append(
        codes.TUPLE_SIZE(
            where.span,
            f"joint group '{group.name}' has {len(joints)} joints, the target gives "
            f"{len(target)} angles",
            note=f"{group.name}: {', '.join(joints)}",
            help="give one angle for every joint, or a single angle for all",
        )
    )
    return False


def check_avoid(st: CheckState, s: ast.AvoidStmt) -> None:
    bound = _bind(st, s.constraint, CONSTRAINTS, "constraint")
    gain = _gain(st, s.gain, f"constraint '{s.constraint.func.text}'", s.constraint)
    if bound is None or gain is None:
        return
    st.constraints.append(checked.Constraint(bound[0], bound[1], gain, s.span))


def check_stack(st: CheckState, s: ast.StackStmt) -> None:
    st.stack = stack_names(st, s)


def stack_names(st: CheckState, s: ast.StackStmt) -> tuple[str, ...]:
    """The tasks of a ``stack`` line that resolve (the others are reported)."""
    names = []
    for n in s.tasks:
        ref = st.scope.resolve(n, _TASK_REF, st.diags)
        if ref is not None:
            names.append(ref.name)
    return tuple(names)
