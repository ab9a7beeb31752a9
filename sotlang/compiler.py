"""The compiler: a checked mission becomes the runtime's :class:`~runtime.engine.MissionPlan`.

The only module that knows both sides (DESIGN.md §2). Values are already in SI and references
resolved (:mod:`sotlang.checked`); compiling is a change of vocabulary — ``Ref`` to names,
relative targets to :mod:`runtime.tasks.targets` values, condition trees to :mod:`runtime.rules`
expressions, actions to runtime actions — plus the checks only the runtime can make, each
reported at its span before anything runs: the control rate against the simulation's physics
step (E702), the cameras a stereo pair (E705), each task built on the robot's model (E701),
each walking plan constructed (E701, or E703 when it is too long) and its walking pattern built
with the leg IK over the whole plan (E704 when the legs cannot follow it; the run reuses the
pattern), from the initial posture and, for a plan that may start later, from the stance a plan
ends in (``runtime.engine.setup.chain_posture``). Importing this module loads the runtime
(numpy, Pinocchio): the lint path never does.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from runtime import rules as rt
from runtime.engine.plan import (
    JointLimitPlan,
    MissionPlan,
    MotionPlan,
    ObjectPlan,
    PhasePlan,
    TaskPlan,
    WalkPlanSpec,
)
from runtime.errors import RuntimeFault
from runtime.tasks import targets
from runtime.walking.registry import plan_from_args
from sotlang import ast
from sotlang import checked as ck
from sotlang.codes import (
    CONTROL_RATE,
    OUT_OF_REACH,
    PLAN_TOO_LONG,
    RUNTIME_REFUSED,
    STEREO_PAIR,
    Code,
)
from sotlang.diagnostics import Diagnostic, attach_source
from sotlang.errors import MissionError
from sotlang.parser import parse
from sotlang.signatures import FUNCTIONS
from sotlang.spans import SourceSpan

__all__ = ["compile_mission"]

DEFAULT_CAMERA_HZ = 30.0  # the paper's camera rate (§IV), when the mission names no camera rate


def default_cameras(robot: str) -> tuple[str, ...]:
    """The cameras of a mission without a ``camera`` line: the first two its robot's profile
    lists (its stereo pair; all it has if fewer, which E705 then refuses)."""
    from runtime.robots.profile import load_profile

    try:
        return tuple(load_profile(robot).cameras)[:2]
    except RuntimeFault:  # an unknown robot: the checker reported it
        return ()


def compile_mission(mission: ck.CheckedMission, *, validate: bool = True) -> MissionPlan:
    """The runtime plan of ``mission``; :class:`MissionError` lists what the runtime refuses."""
    plan = MissionPlan(
        name=mission.name,
        robot=mission.robot,
        control_hz=mission.control_hz,
        cameras=mission.cameras or default_cameras(mission.robot),
        camera_hz=mission.camera_hz or DEFAULT_CAMERA_HZ,
        seed=mission.seed,
        objects=tuple(_object(o) for o in mission.objects.values()),
        motions={name: _motion(m) for name, m in mission.motions.items()},
        plans={
            name: WalkPlanSpec(name, p.kind, _args(p.args)) for name, p in mission.plans.items()
        },
        tasks={
            name: TaskPlan(name, t.kind, _args(t.args), t.gain) for name, t in mission.tasks.items()
        },
        stack=mission.stack,
        rules=tuple(_rule(r) for r in mission.rules),
        smooth_rate=mission.smooth_rate,
        joint_limits=_joint_limits(mission.constraints),
        source_path=mission.path,
        phases={name: _phase(p) for name, p in mission.phases.items()},
        time_limit=mission.time_limit,
        view=mission.view,
    )
    if validate:
        problems = _validate(mission, plan)
        if problems:
            raise MissionError(mission.path, attach_source(problems, mission.source, mission.path))
    return plan


# --- values ---------------------------------------------------------------------------------


_WORDS: dict[str, Any] = {"initial": targets.INITIAL, "entry": targets.ENTRY}  # POSTURE_WORDS
_VALUES: dict[type, Callable[[Any], Any]] = {
    ck.Ref: lambda v: v.name,
    ck.Offset: lambda v: targets.ObjectPoint(v.object.name, v.offset),
    ck.FramePoint: lambda v: targets.FramePoint(v.frame.name, v.point),
    ck.Word: lambda v: _WORDS[v.word],
}


def _value(v: ck.Value) -> Any:
    """The runtime's value: a name for a reference, a runtime target for a relative one."""
    convert = _VALUES.get(type(v))
    return v if convert is None else convert(v)


def _args(args: Mapping[str, ck.Value]) -> dict[str, Any]:
    """Arguments by name, references as names; ``None`` (the runtime's default) left out."""
    return {k: _value(v) for k, v in args.items() if v is not None}


def _object(o: ck.Object) -> ObjectPlan:
    at = o.args["at"]
    assert isinstance(at, tuple)
    return ObjectPlan(o.name, float(o.args["radius"]), str(_value(o.args["color"])), at)  # type: ignore[arg-type]


def _motion(m: ck.Motion) -> MotionPlan:
    args = _args(m.args)
    return MotionPlan(m.kind, float(args.get("speed", 0.0)), float(args.get("within", 0.0)))


def _joint_limits(constraints: tuple[ck.Constraint, ...]) -> JointLimitPlan | None:
    for c in constraints:
        if c.kind == "joint_limits":
            return JointLimitPlan(float(c.args["margin"]), c.gain)  # type: ignore[arg-type]
    return None


# --- conditions -----------------------------------------------------------------------------


def _signal(s: ck.Signal) -> rt.Call:
    """The runtime's call, arguments in signature order; a trailing argument left to the
    runtime (``None``, e.g. ``approaching_limit``'s ``margin``) is not passed."""
    args = [_value(s.args[p.name]) for p in FUNCTIONS[s.function].params]
    while args and args[-1] is None:
        args.pop()
    return rt.Call(s.function, tuple(args))


_CONDITIONS: dict[type, Callable[[Any], rt.Expr]] = {
    ck.Literal: lambda c: rt.Const(c.value),
    ck.Signal: _signal,
    ck.Arith: lambda c: rt.BinOp(c.op, _condition(c.left), _condition(c.right)),
    ck.Neg: lambda c: rt.BinOp("-", rt.Const(0.0), _condition(c.operand)),
    ck.Compare: lambda c: rt.Compare(c.op, _condition(c.left), _condition(c.right)),
    ck.BoolOp: lambda c: (rt.And if c.op == "and" else rt.Or)(
        tuple(_condition(o) for o in c.operands)
    ),
    ck.Not: lambda c: rt.Not(_condition(c.operand)),
    ck.Held: lambda c: rt.Held(_condition(c.operand), c.duration),
    ck.Since: lambda c: _since(c),
}


def _since(c: ck.Since) -> rt.Expr:
    """``since(push e_3D)`` is a signal of the engine's event times; ``since(condition)`` a
    stateful part the rules engine keeps."""
    if isinstance(c.event, ck.ActionEvent):
        return rt.Call("since", (c.event.verb, c.event.name))
    return rt.SinceTrue(_condition(c.event))


def _condition(c: ck.Condition) -> rt.Expr:
    return _CONDITIONS[type(c)](c)


def _limit_watch(c: ck.Condition) -> tuple[str, float] | None:
    """(group, horizon) of the condition's first ``approaching_limit``, for ``pop best of``."""
    match c:
        case ck.Signal(function="approaching_limit", args=args):
            return str(_value(args["group"])), float(args["within"])  # type: ignore[arg-type]
        case ck.Arith(left=a, right=b) | ck.Compare(left=a, right=b):
            return _limit_watch(a) or _limit_watch(b)
        case ck.BoolOp(operands=operands):
            return next((w for w in map(_limit_watch, operands) if w), None)
        case ck.Not(operand=o) | ck.Neg(operand=o):
            return _limit_watch(o)
    return None


# --- actions --------------------------------------------------------------------------------


def _pop_best(a: ck.PopBest, rule: ck.Rule) -> rt.PopBestOf:
    watch = _limit_watch(rule.condition)
    if watch is None:
        return rt.PopBestOf(a.tasks)
    group, horizon = watch
    return rt.PopBestOf(a.tasks, horizon=horizon, group=group)


_ACTIONS: dict[type, Callable[[Any, ck.Rule], rt.Action]] = {
    ck.Push: lambda a, r: rt.Push(a.task, after=a.after, before=a.before),
    ck.Pop: lambda a, r: rt.Pop(a.tasks),
    ck.PopBest: _pop_best,
    ck.Close: lambda a, r: rt.Close(a.gripper),
    ck.Open: lambda a, r: rt.Open(a.gripper),
    ck.SetGain: lambda a, r: rt.SetGain(a.task, a.gain),
    ck.Succeed: lambda a, r: rt.Succeed(),
    ck.Fail: lambda a, r: rt.Fail(a.reason),
    ck.Log: lambda a, r: rt.Log(a.message),
    ck.GoTo: lambda a, r: rt.GoTo(a.phase),
}


def _rule(r: ck.Rule) -> rt.Rule:
    actions = tuple(_ACTIONS[type(a)](a, r) for a in r.actions)
    return rt.Rule(
        _condition(r.condition), actions, hold=r.hold, line=r.line, text=r.text, phase=r.phase
    )


def _phase(p: ck.Phase) -> PhasePlan:
    """A phase: its stack and its entry actions (``pop best of`` in an entry watches no limit:
    there is no condition to take the group from)."""
    no_rule = ck.Rule(0, p.span.line, ck.Literal(True, None, p.span), None, (), "", p.span)
    entry = tuple(_ACTIONS[type(a)](a, no_rule) for a in p.entry)
    text = f"phase {p.name}: on entry: " + ", ".join(a.text() for a in entry) if entry else ""
    return PhasePlan(p.name, p.stack, entry, p.span.line, text)


# --- what only the runtime can check --------------------------------------------------------


def _refusal_code(exc: RuntimeFault) -> Code:
    """The stable code of a runtime refusal, by the kind of error (the first that matches)."""
    from runtime.engine.setup import RateError
    from runtime.walking.errors import PlanTooLong, ReachError

    codes: tuple[tuple[type[RuntimeFault], Code], ...] = (
        (RateError, CONTROL_RATE),
        (PlanTooLong, PLAN_TOO_LONG),
        (ReachError, OUT_OF_REACH),
    )
    return next((code for kind, code in codes if isinstance(exc, kind)), RUNTIME_REFUSED)


def _validate(mission: ck.CheckedMission, plan: MissionPlan) -> list[Diagnostic]:
    """What the runtime would refuse, at spans: the control rate against the physics step, every
    task built on the robot model, every walking plan built into its pattern (the leg IK over
    the whole plan, at the control rate, from the posture the run starts in) — which the run
    then reuses."""
    from runtime.engine.setup import (
        chain_posture,
        chained_plans,
        deferred_plans,
        initial_posture,
        physics_steps,
        walking_provider,
    )
    from runtime.robots.model import load_robot
    from runtime.run_options import RunOptions
    from runtime.tasks.base import make_task

    problems: list[Diagnostic] = _cameras(mission, plan)
    try:
        physics_steps(plan.control_hz, RunOptions.physics_dt)
        rate_ok = True
    except RuntimeFault as exc:
        problems.append(_refusal_code(exc)(_span_of(mission, ast.ControlStmt), str(exc)))
        rate_ok = False
    robot = load_robot(plan.robot)
    for name, task in plan.tasks.items():
        try:
            make_task(task.kind, robot, **dict(task.args))
        except RuntimeFault as exc:
            problems.append(RUNTIME_REFUSED(mission.tasks[name].span, f"task {name}: {exc}"))
    q0 = initial_posture(robot)
    failed = set()
    later = deferred_plans(plan)  # built where a push finds the robot: only their arguments
    for name, spec in plan.plans.items():
        try:
            if rate_ok and name not in later:  # a pattern at a refused rate would tell nothing
                walking_provider(robot, spec, q0, plan.control_dt)
            else:
                plan_from_args(spec.kind, dict(spec.args), robot.profile.walking.step_width)
        except RuntimeFault as exc:
            failed.add(name)
            span = mission.plans[name].span
            problems.append(_refusal_code(exc)(span, f"plan {name}: {exc}"))
    chained = sorted(chained_plans(plan) - failed) if rate_ok and not failed else []
    q_chain = chain_posture(robot, q0) if chained else q0
    for name in chained:
        try:
            walking_provider(robot, plan.plans[name], q_chain, plan.control_dt)
        except RuntimeFault as exc:
            span = mission.plans[name].span
            message = f"plan {name}, walked after another plan: {exc}"
            problems.append(_refusal_code(exc)(span, message))
    return problems


def _cameras(mission: ck.CheckedMission, plan: MissionPlan) -> list[Diagnostic]:
    """The perception triangulates each object from two different cameras
    (:class:`runtime.perception.base.Perception` refuses fewer; the same camera twice gives
    a singular triangulation)."""
    if len(set(plan.cameras)) >= 2 and len(set(plan.cameras)) == len(plan.cameras):
        return []
    named = ", ".join(plan.cameras)
    why = "a camera named twice" if len(set(plan.cameras)) < len(plan.cameras) else "one camera"
    return [
        STEREO_PAIR(
            _span_of(mission, ast.CameraStmt),
            f"the cameras '{named}' are {why}: the perception triangulates each object from "
            "two different cameras",
            help="name two cameras of the robot, e.g. "
            f"'camera {', '.join(default_cameras(plan.robot)) or 'left, right'} at 30 Hz'",
        )
    ]


def _span_of(
    mission: ck.CheckedMission, kind: type[ast.ControlStmt | ast.CameraStmt]
) -> SourceSpan:
    """The span of the first statement of ``kind`` (the checked mission keeps its values only),
    or of the first line when the mission has none (the default)."""
    module = parse(mission.source, mission.path).module
    stmt = next((s for s in module.statements if isinstance(s, kind)), None)
    return stmt.span if stmt is not None else SourceSpan.point(mission.path)
