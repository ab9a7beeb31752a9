"""The checked mission: the checker's output and the compiler's input.

A tree of frozen dataclasses in which

* every value is in SI units (m, rad, s, Hz for the control and camera rates, 1/s for gains
  and the smoothing rate μ) and is a ``float``, a ``tuple`` of floats, a ``str``, a ``bool``,
  ``None`` (a default the runtime decides, e.g. the feet's width) or a :class:`Ref`;
* every reference is resolved: a :class:`Ref` says which namespace it names (``task``,
  ``object``, ``plan`` of the mission; ``group``, ``frame``, ``gripper``, ``camera`` of the
  robot profile; ``color`` of ``runtime.colors``);
* a relative target is a value of its own: :class:`Offset` (an object plus a world offset),
  :class:`FramePoint` (a point of a robot frame), :class:`Word` (``initial``, ``entry``);
* arguments are keyed by parameter name, defaults filled in (:mod:`sotlang.signatures`);
* every node keeps the :class:`SourceSpan` it comes from (for the compiler's diagnostics and
  the ``why`` of events), excluded from equality.

Conditions are expression trees over signals (:class:`Signal`: ``distance``, ``norm``,
``time``, ``approaching_limit``, ``holding``, ``visible``, ``finished``, ``active``) and
:class:`Literal` constants (folded: ``0.8 * d_max`` is one literal, whose span still shows
the text). Evaluating one is a bounded walk of a finite tree: no loops, no calls out.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from sotlang.spans import SourceSpan
from sotlang.units import Dimension

__all__ = [
    "Action",
    "ActionEvent",
    "Arith",
    "BoolOp",
    "CheckedMission",
    "Close",
    "Compare",
    "Condition",
    "Const",
    "Constraint",
    "Fail",
    "FramePoint",
    "GoTo",
    "Held",
    "Literal",
    "Log",
    "Motion",
    "Neg",
    "Not",
    "Object",
    "Offset",
    "Open",
    "Phase",
    "Plan",
    "Pop",
    "PopBest",
    "Push",
    "Ref",
    "Rule",
    "SetGain",
    "Signal",
    "Since",
    "Succeed",
    "Task",
    "Value",
    "Word",
]


@dataclass(frozen=True)
class Ref:
    """A resolved name: ``Ref("frame", "right_shoulder")``, ``Ref("object", "ball")``."""

    kind: str
    name: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Offset:
    """``ball + (0, 0, 10) cm``: the object's estimated position plus ``offset`` (3,) m, world."""

    object: Ref
    offset: tuple[float, float, float]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class FramePoint:
    """``point((0.3, -0.2, 0) m, in: waist)``: ``point`` (3,) m in the axes of a robot frame."""

    frame: Ref
    point: tuple[float, float, float]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Word:
    """A word that means a value in its place: ``initial``, ``entry`` (posture targets)."""

    word: str
    span: SourceSpan = field(compare=False, repr=False)


Value = float | tuple[float, ...] | str | bool | Ref | Offset | FramePoint | Word | None


@dataclass(frozen=True)
class Const:
    name: str
    value: float | tuple[float, ...]
    dimension: Dimension
    overridden: bool  # set by ``--set NAME=VALUE`` / ``load(overrides=...)``
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Object:
    name: str
    shape: str  # a key of signatures.SHAPES
    args: Mapping[str, Value]  # e.g. radius 0.04, color Ref("color", "red"), at (x, y, z)
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Motion:
    object: str
    kind: str  # a key of signatures.MOTIONS
    args: Mapping[str, Value]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Plan:
    name: str
    kind: str  # a key of signatures.PLANS
    args: Mapping[str, Value]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Task:
    name: str
    kind: str  # a key of signatures.TASK_KINDS
    args: Mapping[str, Value]
    gain: float  # λ, 1/s
    error: Dimension  # the dimension of the task's error (norm(task) has it)
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Constraint:
    kind: str  # a key of signatures.CONSTRAINTS
    args: Mapping[str, Value]  # joint_limits: margin ρ
    gain: float  # κ, 1/s
    span: SourceSpan = field(compare=False, repr=False)


# --- conditions -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Literal:
    value: float | bool
    dimension: Dimension | None  # None for a truth value
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Signal:
    """A value read from the running mission each tick."""

    function: str  # a key of signatures.FUNCTIONS
    args: Mapping[str, Value]
    dimension: Dimension | None  # None for a truth value
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Arith:
    op: str  # + - * /
    left: Condition
    right: Condition
    dimension: Dimension
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Neg:
    operand: Condition
    dimension: Dimension
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Compare:
    op: str  # < <= > >= == !=
    left: Condition
    right: Condition
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class BoolOp:
    op: str  # and | or
    operands: tuple[Condition, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Not:
    operand: Condition
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Held:
    """``(operand for duration)``: true once ``operand`` has been true for ``duration`` s
    without a break (counted from the first tick it is evaluated on: the rule's phase's entry,
    or the start)."""

    operand: Condition
    duration: float  # s
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class ActionEvent:
    """An action as the event of ``since``: ``push``/``pop`` a task, ``close``/``open`` a
    gripper."""

    verb: str  # push | pop | close | open
    name: str  # the task or the gripper
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Since:
    """``since(event)``, s: the time since the event last happened — an action (a task entered
    or left the stack, a gripper was commanded) or a condition that became true. Before the
    event has happened, every comparison with it is false."""

    event: ActionEvent | Condition
    span: SourceSpan = field(compare=False, repr=False)


Condition = Literal | Signal | Arith | Neg | Compare | BoolOp | Not | Held | Since


# --- actions --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Push:
    """Push ``task`` just below ``after``, just above ``before``, or at the lowest priority."""

    task: str
    after: str | None
    before: str | None
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Pop:
    tasks: tuple[str, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class PopBest:
    tasks: tuple[str, ...]  # candidates; the one that best frees the predicted limit goes
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Close:
    gripper: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Open:
    gripper: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class SetGain:
    task: str
    gain: float  # 1/s
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Succeed:
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Fail:
    reason: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class Log:
    message: str
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class GoTo:
    """Leave the current phase and enter ``phase`` (applied after the tick's other actions)."""

    phase: str
    span: SourceSpan = field(compare=False, repr=False)


Action = Push | Pop | PopBest | Close | Open | SetGain | Succeed | Fail | Log | GoTo


@dataclass(frozen=True)
class Rule:
    """``when condition [for hold]: actions``, fired on the condition's rising edge."""

    index: int  # 0-based, in file order (the order rules are evaluated)
    line: int  # its first source line (events.jsonl's ``rule``)
    condition: Condition
    hold: float | None  # seconds the condition must hold continuously before firing
    actions: tuple[Action, ...]
    text: str  # the rule's source text
    span: SourceSpan = field(compare=False, repr=False)
    phase: str | None = None  # the phase it belongs to; None: it holds in every phase


@dataclass(frozen=True)
class Phase:
    """``phase NAME`` ... ``end``: the stack it runs (None: the stack stays as it is on
    entry), the actions done on each entry, in order; its rules carry its name."""

    name: str
    stack: tuple[str, ...] | None  # highest priority first
    entry: tuple[Action, ...]
    span: SourceSpan = field(compare=False, repr=False)


@dataclass(frozen=True)
class CheckedMission:
    name: str
    robot: str
    control_hz: float  # default 200 Hz
    cameras: tuple[str, ...]  # the cameras that are rendered, e.g. ("left", "right")
    camera_hz: float | None  # None when no camera statement
    seed: int  # default 0
    consts: Mapping[str, Const]
    objects: Mapping[str, Object]
    motions: Mapping[str, Motion]  # by object name
    plans: Mapping[str, Plan]
    tasks: Mapping[str, Task]  # in declaration order
    stack: tuple[str, ...]  # initial stack, highest priority first
    smooth_rate: float | None  # μ of eq. (2)-(3), 1/s; None: no smoothing term
    constraints: tuple[Constraint, ...]
    rules: tuple[Rule, ...]
    source: str = field(compare=False, repr=False)
    path: str = field(default="<string>", compare=False)
    phases: Mapping[str, Phase] = field(default_factory=dict)  # in file order; the first starts
    time_limit: float | None = None  # s, the mission's `limit`; None: the runtime's default
    view: str | None = None  # the frame of the mission's `view`; None: the runtime chooses

    @property
    def control_period(self) -> float:
        """dt = 1 / control rate, s."""
        return 1.0 / self.control_hz
