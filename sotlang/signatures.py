"""Typed signatures: the language's registry of what a mission can call.

Task kinds (``task e = KIND(...)``), functions of conditions, object shapes, motions,
walking plans, constraints, and the targets a task argument may be besides a name or a
constant (``point(...)``, the posture words ``initial`` and ``entry``). The runtime registers
its implementations under the same names and parameter names; a test checks both registries
agree. Every parameter has a
name, a type (:mod:`sotlang.paramtypes`), optionally a default (in SI units; ``None`` where the
runtime computes it from the robot, e.g. the feet's width at the initial posture) and a
range. Arguments are positional or keyword. ``docs/signatures.md`` is generated from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sotlang.paramtypes import (
    ANY_SIZE,
    InFrame,
    Offset,
    OneOf,
    ParamType,
    Quantity,
    Range,
    Ref,
    Word,
)
from sotlang.units import ANGLE, LENGTH, NUMBER, SPEED, TIME, Dimension

__all__ = [
    "BOOL",
    "CONSTRAINTS",
    "FUNCTIONS",
    "MOTIONS",
    "PLANS",
    "POSTURE_WORDS",
    "REQUIRED",
    "SHAPES",
    "TARGETS",
    "TASK_ERROR",
    "TASK_KINDS",
    "Function",
    "Param",
    "Signature",
    "TaskKind",
]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED = _Required()
BOOL = "bool"  # the result type of truth-valued functions
TASK_ERROR = "task error"  # norm(task): the dimension of that task's error


@dataclass(frozen=True)
class Param:
    name: str
    type: ParamType
    default: object = REQUIRED  # an SI value, None (the runtime decides), or REQUIRED
    range: Range | None = None
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass(frozen=True)
class Signature:
    name: str
    params: tuple[Param, ...]
    doc: str

    def param(self, name: str) -> Param | None:
        return next((p for p in self.params if p.name == name), None)

    def __str__(self) -> str:
        def one(p: Param) -> str:
            return f"{p.name}: {p.type.name}" + ("" if p.required else " = …")

        return f"{self.name}({', '.join(one(p) for p in self.params)})"


@dataclass(frozen=True)
class TaskKind(Signature):
    error: Dimension = NUMBER  # the dimension of the task's error e (what norm() returns)
    rows: str = ""  # the dimension of e, as documentation ("3", "len(group)")
    #: e is an image point in normalised coordinates (x/Z, y/Z): a threshold of its norm
    #: written in pixels is that number divided by the focal length (E301's help).
    image: bool = False


@dataclass(frozen=True)
class Function(Signature):
    returns: Dimension | str = BOOL  # a Dimension, BOOL, or TASK_ERROR
    bare: bool = False  # written without brackets (``time``)
    nonnegative: bool = False  # its value is never below zero (used by lint)

    def __str__(self) -> str:
        return self.name if self.bare else super().__str__()


def _q(dim: Dimension, size: int | None = None) -> Quantity:
    return Quantity(dim, size)


POSITIVE = Range(low=0.0, low_open=True)
NONNEGATIVE = Range(low=0.0)
_GROUP, _FRAME, _GRIPPER = Ref(("group",)), Ref(("frame",)), Ref(("gripper",))
_OBJECT, _CAMERA, _PLAN, _TASK = Ref(("object",)), Ref(("camera",)), Ref(("plan",)), Ref(("task",))
_WHERE = Ref(("frame", "object"))
# a point a task reaches for: an object, a world point, an object ± an offset, a point of a frame
_POINT = OneOf((_OBJECT, Quantity(LENGTH, 3), Offset(), InFrame()))

#: Words a posture target may be, and what each means (docs, messages).
POSTURE_WORDS: dict[str, str] = {
    "initial": "the group's posture at the start of the mission (the robot's initial posture)",
    "entry": "the group's posture when the task enters the stack, taken again at each entry: "
    "hold where you are",
}


def _kind(
    name: str, error: Dimension, rows: str, doc: str, *params: Param, image: bool = False
) -> TaskKind:
    return TaskKind(name, params, doc, error, rows, image)


TASK_KINDS: dict[str, TaskKind] = {
    k.name: k
    for k in (
        _kind(
            "walk",
            ANGLE,
            "12",
            "e_walk = q_leg − q_leg*(t − t₀): the legs follow the walking pattern of the plan "
            "(eq. 5–6) from t₀, the tick the task enters the stack (0 in the initial stack), "
            "from where the feet are then, so plans walked one after the other chain. A stack "
            "holds one walk task: another one pushed while it stays is refused (the events log "
            "says so); popping it stops the plan, which then is not `finished`.",
            Param("plan", _PLAN, doc="the walking plan"),
        ),
        _kind(
            "posture",
            ANGLE,
            "joints of the group",
            "e = q_group − target; a single angle applies to every joint of the group.",
            Param("group", _GROUP),
            Param(
                "target",
                OneOf((_q(ANGLE), _q(ANGLE, ANY_SIZE), Word(tuple(POSTURE_WORDS)))),
                default=0.0,
                doc="one angle for every joint, or one per joint; `initial`: "
                + POSTURE_WORDS["initial"]
                + "; `entry`: "
                + POSTURE_WORDS["entry"],
            ),
        ),
        _kind(
            "position",
            LENGTH,
            "3",
            "e = p_frame − p_target; with a gripper and an object (or an object ± an offset), "
            "e_3D of eq. 23, in the gripper's axes. A target that moves with the robot "
            "(`point(..., in: FRAME)`) has its motion in J: J = J_frame − J_target.",
            Param("frame", Ref(("frame", "gripper"))),
            Param(
                "target",
                _POINT,
                doc="an object, a world point, an object ± a world offset, or a point of a "
                "robot frame (moving with it; the error then takes the world form)",
            ),
        ),
        _kind(
            "orientation",
            ANGLE,
            "3",
            "e = log(R*ᵀ R): the frame's orientation towards roll-pitch-yaw angles in the world.",
            Param("frame", _FRAME),
            Param(
                "target", _q(ANGLE, 3), default=(0.0, 0.0, 0.0), doc="roll, pitch, yaw in the world"
            ),
        ),
        _kind(
            "com",
            LENGTH,
            "2 or 3",
            "e = c − c*: the centre of mass (x, y) or (x, y, z) in the world.",
            Param(
                "target",
                OneOf((_q(LENGTH, 2), _q(LENGTH, 3))),
                default=None,
                doc="default: the centre of mass at the start",
            ),
        ),
        _kind(
            "center",
            NUMBER,
            "2",
            "e_G = (x, y): the object's image point in normalised "
            "coordinates of the camera, regulated to the image centre (eq. 14–17).",
            Param(
                "object",
                _OBJECT,
                doc="an object, not an offset or a point: the camera centres what it sees",
            ),
            Param("camera", _CAMERA),
            image=True,
        ),
        _kind(
            "gripper_axis",
            LENGTH,
            "2",
            "e_θ = (X_o, Y_o): the object's (or the target point's) coordinates in the "
            "gripper frame across its opening axis (eq. 19–22); a target that moves with the "
            "robot adds its motion seen in the gripper frame to J.",
            Param("gripper", _GRIPPER),
            Param(
                "object",
                _POINT,
                doc="an object, or any point a position target may be: the opening axis "
                "points at it",
            ),
        ),
        _kind(
            "vertical",
            NUMBER,
            "3 (rank 2)",
            "e_vert = y_rh − y_ref with y_ref = z_rh × a: the plane (x_rh, z_rh) of the gripper "
            "kept in a plane that contains the world axis a (eq. 24–25).",
            Param("gripper", _GRIPPER),
            Param("axis", _q(NUMBER, 3), default=(0.0, 0.0, 1.0), doc="a, in the world (vertical)"),
            Param("normal", _q(NUMBER, 3), default=None, doc="a fixed y_ref; default: z_rh × a"),
        ),
    )
}


def _fn(name: str, returns: Dimension | str, doc: str, *params: Param, **kw: bool) -> Function:
    return Function(name, params, doc, returns, **kw)


FUNCTIONS: dict[str, Function] = {
    f.name: f
    for f in (
        _fn(
            "distance",
            LENGTH,
            "Distance between two frames or objects (objects: their estimated position).",
            Param("a", _WHERE),
            Param("b", _WHERE),
            nonnegative=True,
        ),
        _fn(
            "norm",
            TASK_ERROR,
            "‖e‖ of a task's error, in the dimension of that error.",
            Param("task", _TASK),
            nonnegative=True,
        ),
        _fn("time", TIME, "Time since the start of the mission.", bare=True, nonnegative=True),
        _fn(
            "approaching_limit",
            BOOL,
            "A joint of the group is beyond its activation threshold (ρ of §II-D) now, or will "
            "be within the given time by linear prediction q + q̇·T.",
            Param("group", _GROUP),
            Param("within", _q(TIME), range=POSITIVE),
            Param(
                "margin",
                _q(NUMBER),
                default=None,
                range=Range(0.0, 0.5, high_open=True),
                doc="ρ of the thresholds, at ρ·range from each limit; default: the margin of "
                "`avoid joint_limits` (0.1 without it). A push-back on a larger margin than "
                "its pop waits until the joint has room: a hysteresis in position",
            ),
        ),
        _fn(
            "holding",
            BOOL,
            "The gripper is closed on the object.",
            Param("gripper", _GRIPPER),
            Param("object", _OBJECT),
        ),
        _fn(
            "visible",
            BOOL,
            "The camera sees the object (segmented in its last image).",
            Param("object", _OBJECT),
            Param("camera", _CAMERA),
        ),
        _fn(
            "finished",
            BOOL,
            "A walk of the plan has reached its end: its walk task entered the stack and the "
            "robot walked the last step and settled. False before the task is pushed and after "
            "a walk cut short by a pop; it stays true once the task is popped, until the plan "
            "is pushed again. Always true for `stand()`.",
            Param("plan", _PLAN),
        ),
        _fn("active", BOOL, "The task is in the stack.", Param("task", _TASK)),
        _fn(
            "time_in",
            TIME,
            "Time since the phase was last entered, while it is the current phase; 0 while it "
            "is not.",
            Param("phase", Ref(("phase",))),
            nonnegative=True,
        ),
    )
}

SHAPES: dict[str, Signature] = {
    "sphere": Signature(
        "sphere",
        (
            Param(
                "radius",
                _q(LENGTH),
                range=Range(low=0.001),
                doc="from 1 mm: a smaller ball is below the simulator's smallest inertia",
            ),
            Param("color", Ref(("color",))),
            Param("at", _q(LENGTH, 3), doc="start position in the world"),
        ),
        "A ball of a named colour (runtime.colors).",
    ),
}

MOTIONS: dict[str, Signature] = {
    "drift": Signature(
        "drift",
        (
            Param("speed", _q(SPEED), range=NONNEGATIVE),
            Param("within", _q(LENGTH), range=NONNEGATIVE, doc="radius around the start"),
        ),
        "A random walk at the given speed, kept within a ball around the start position, "
        "until the object is grasped.",
    ),
    "still": Signature("still", (), "The object does not move."),
}

# Ranges as runtime.walking.plans accepts them, so that lint refuses what a plan refuses. What
# the robot's legs can follow (a long step at a slow period, a wide stance) depends on the robot
# and on the combination: the compiler builds each plan's walking pattern before a run (E704),
# and bounds its duration (E703).
_STEP = (
    Param("step", _q(LENGTH), range=Range(0.0, 0.5, low_open=True), doc="step length"),
    Param("period", _q(TIME), range=Range(0.2, 5.0, low_open=True), doc="duration of one step"),
    Param(
        "width",
        _q(LENGTH),
        default=None,
        range=Range(0.0, 0.6, low_open=True),
        doc="lateral distance between the feet; default: as at the start",
    ),
    Param("height", _q(LENGTH), default=0.05, range=Range(0.0, 0.3), doc="swing-foot height"),
    Param(
        "double_support",
        _q(NUMBER),
        default=0.2,
        range=Range(0.0, 0.9, low_open=True),
        doc="fraction of a period on both feet",
    ),
)

_REACH = (
    " Before a run the compiler also checks that the plan lasts at most 300 s (E703) and "
    "that the robot's legs can follow it: its walking pattern is built with the leg IK over "
    "the whole plan (E704). The envelope measured on each robot is in its profile: on Talos "
    "at the default gait, steps up to 0.24 m work at every period, 0.37 m at 0.8 s "
    "(runtime/robots/talos.yaml)."
)

PLANS: dict[str, Signature] = {
    "straight": Signature(
        "straight",
        (
            Param("length", _q(LENGTH), range=Range(0.0, 100.0, low_open=True)),
            *_STEP,
        ),
        "Walk straight ahead." + _REACH,
    ),
    "arc": Signature(
        "arc",
        (
            Param("radius", _q(LENGTH), range=Range(0.0, 1000.0, low_open=True)),
            Param("angle", _q(ANGLE), range=Range(nonzero=True)),
            *_STEP,
        ),
        "Walk along a circular arc; a positive angle turns left. The steps turn at most "
        "0.5 rad each (radius ≥ 2 × step), and the inner foot keeps a positive radius." + _REACH,
    ),
    "to": Signature(
        "to",
        (
            Param("goal", _q(LENGTH, 2), doc="(x, y) in the world"),
            Param("heading", _q(ANGLE), doc="final yaw in the world"),
            *_STEP,
        ),
        "Walk to a point of the ground and turn to a heading, by the route of fewest steps "
        "among: forward along a curve-straight-curve path of turning radius 0.6 m; a turn on "
        "the spot towards the goal, straight to it and a turn on the spot to the heading; side "
        "or back steps (the feet's midpoint moving at most `step` forward or back and "
        "min(`step`, 1.5 × `width`) sideways per pair of steps, the foot on the side of the motion "
        "first) then a turn on the spot. A goal where the robot stands is a turn on the spot. "
        "The goal is in the world: a plan pushed elsewhere than where the run starts is built "
        "when it is pushed." + _REACH,
    ),
    "turn": Signature(
        "turn",
        (
            Param("angle", _q(ANGLE), range=Range(nonzero=True), doc="positive turns left"),
            Param(
                "step",
                _q(ANGLE),
                default=math.radians(15.0),
                range=Range(0.0, 0.5, low_open=True),
                doc="angle between successive footprints (the soles open by that much)",
            ),
            Param(
                "period",
                _q(TIME),
                default=0.8,
                range=Range(0.2, 5.0, low_open=True),
                doc="duration of one step",
            ),
            *_STEP[2:],
        ),
        "Turn on the spot about the vertical axis through the feet's midpoint: the feet "
        "alternate, the one on the side of the turn first, each step turning the stance by "
        "`angle`/n (n = ⌈|angle| / step⌉), and one more step brings the feet side by side at "
        "the new heading." + _REACH,
    ),
    "stand": Signature(
        "stand",
        (),
        "Stand still on both feet: `walk` holds the legs where they are when its task enters "
        "the stack (in the initial stack, the initial posture); `finished` is true from the "
        "start.",
    ),
}

CONSTRAINTS: dict[str, Signature] = {
    "joint_limits": Signature(
        "joint_limits",
        (
            Param(
                "margin",
                _q(NUMBER),
                default=0.1,
                range=Range(0.0, 0.5),
                doc="ρ: activation thresholds at ρ·range from each limit",
            ),
        ),
        "Joint-limit avoidance: the gradient of V_jl (eq. 26) projected into the last null "
        "space (eq. 4); its gain is κ.",
    ),
}

TARGETS: dict[str, Signature] = {
    "point": Signature(
        "point",
        (
            Param("at", _q(LENGTH, 3), doc="the point, in the frame's axes"),
            Param("in", _FRAME, doc="a frame of the robot"),
        ),
        "A point fixed in a frame of the robot, which moves with it: evaluated every control "
        "tick at the configuration the stack is solved on (the commanded joints, the measured "
        "base). A target of `position` and `gripper_axis`; their Jacobian includes the "
        "point's motion with the joints. Not a signal: conditions (`distance`) take frames "
        "and objects.",
    ),
}
