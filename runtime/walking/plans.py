"""Footstep plans: ``straight``, ``arc``, ``turn`` on the spot and ``to`` a goal, with their timing.

A plan is a frozen value in its own start frame (origin midway between the initial soles, x along
the initial heading), made of moves (:mod:`runtime.walking.moves`): a walk along a centre line
(:mod:`runtime.walking.path`), a turn on the spot, side or back steps; each move ends with the feet
side by side, so the plan does too. ``straight`` and ``arc`` are one walk along their line;
``turn`` is one turn on the spot; ``to`` takes the route of fewest steps among a forward Dubins
path, turn–straight–turn with the turns on the spot, and side/back steps then a turn on the spot
(:class:`GoalPlan`).

Timing (``period`` T, double-support ratio r), step i (i = 0, 1, …) in the order of the moves::

    hold  | DS T·r | SS T(1−r) | DS | SS | ... | DS T·r | settle
          ^ ZMP shifts to the stance foot during each double support; the swing foot moves in SS

The ZMP is held between the feet (at the point under the CoM of the robot at rest, see
:mod:`runtime.walking.zmp`) for ``hold`` (one preview horizon, 1.6 s) before the first double
support, so that the CoM starts at rest, and for ``settle`` after the last one, so that it ends at
rest: :meth:`WalkPlan.finished` is true from then on.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from functools import cached_property
from typing import Any, ClassVar, Literal

from runtime.robots.profile import WalkingSpec
from runtime.walking.errors import NothingToWalk, PlanError, PlanTooLong, StepError
from runtime.walking.moves import SIDES, Along, Move, Shuffle, Side, Turn, other_side, pieces
from runtime.walking.path import Path, Pose2D, Segment, dubins_path, wrap_angle
from runtime.walking.reference import Support

__all__ = [
    "DEFAULT_STEP_WIDTH",
    "DEFAULT_TURN_STEP",
    "MAX_PLAN_DURATION",
    "SIDES",
    "TIME_EPS",
    "ArcPlan",
    "Footstep",
    "GoalPlan",
    "Side",
    "StraightPlan",
    "TurnPlan",
    "WalkPlan",
    "arc",
    "other_side",
    "straight",
    "to",
    "turn",
]

START = Pose2D()  # the plan's own start frame
DEFAULT_STEP_WIDTH = WalkingSpec.step_width  # m, a plan's nominal_width made without a robot
MAX_TURN_PER_STEP = 0.5  # rad between successive footprints
# rad between successive footprints of a turn on the spot: the soles open by that much, and their
# inner corners (heels or toes) come closer by about half a sole's length times it
DEFAULT_TURN_STEP = math.radians(15.0)
# s: the longest plan. A walking pattern is precomputed for the whole plan at the control rate,
# about 3 kB and 0.3 ms of leg IK per sample: 300 s is 60 000 samples at 200 Hz (about 200 MB,
# 20 s to build) and 300 000 at 1 kHz; a run ends at 120 s unless told otherwise. Checked from
# the moves' step counts before any footstep or sample exists.
MAX_PLAN_DURATION = 300.0
TIME_EPS = 1e-9  # s: an instant k·dt within this of an event counts as after it
GOAL_EPS = 1e-6  # m and rad: a goal this close to the start, or a turn this small, is none


@dataclass(frozen=True)
class Footstep:
    """One step: ``side`` lifts at ``t_lift`` (s) and lands at ``t_land`` on ``pose`` (sole).

    A step along a centre line has ``line`` (that line, in the frame of the footsteps), ``s``
    (m, where the footprint is along it), ``lateral`` (m, its offset to the left of it) and
    ``s_from`` (m, where the foot was along it): the swing foot travels along that offset track.
    Without a line (a turn on the spot, a side step) it takes the straight chord.
    """

    side: Side
    pose: Pose2D
    t_lift: float
    t_land: float
    s: float = 0.0
    lateral: float = 0.0
    line: Path | None = None
    s_from: float = 0.0


@dataclass(frozen=True, kw_only=True)
class WalkPlan:
    """What every plan shares: step (m; rad for a turn on the spot), period (s) and the gait.

    ``double_support`` is the fraction of the period with both feet down; ``step_height`` (m) the
    swing foot's clearance; ``width`` (m) the lateral distance between the soles (None: measured
    on the robot by the pattern); ``hold`` and ``settle`` (s) the standing times before and after;
    ``first`` the first swing foot (None: the first move's own choice).
    """

    kind: ClassVar[str] = "plan"
    step_unit: ClassVar[str] = "m"
    step: float
    period: float
    double_support: float = 0.2
    step_height: float = 0.05
    width: float | None = None
    hold: float = 1.6
    settle: float = 1.6
    first: Side | None = None
    # m: the robot's stance where a plan's geometry needs one and the stance it starts from is
    # not known (the profile's walking.step_width; the pattern measures the real one)
    nominal_width: float = DEFAULT_STEP_WIDTH

    def __post_init__(self) -> None:
        _in_range("step", self.step, 0.0, 0.5, self.step_unit)
        _in_range("period", self.period, 0.2, 5.0, "s")
        _in_range("double_support", self.double_support, 0.0, 0.9, "(ratio of the period)")
        _in_range("step_height", self.step_height, 0.0, 0.3, "m", low_closed=True)
        if self.width is not None:
            _in_range("width", self.width, 0.0, 0.6, "m")
        _in_range("hold", self.hold, 0.0, 60.0, "s", low_closed=True)
        _in_range("settle", self.settle, 0.0, 60.0, "s", low_closed=True)
        if self.first not in (None, "left", "right"):
            raise PlanError(f"first foot must be 'left' or 'right', got {self.first!r}")
        try:
            moves = self._moves
        except NothingToWalk:
            if not self.anchored:
                raise
            moves = ()  # a goal in the world, here at the origin: its route is known at its push
        self._check_size(sum(m.n_steps for m in moves))
        width = self.width or self.nominal_width
        for move in moves:
            if isinstance(move, Along):
                _check_along(self.kind, move, width)

    def moves(self) -> tuple[Move, ...]:
        """The plan's moves, in order, in its start frame."""
        raise NotImplementedError

    def extent(self) -> str:
        """What the plan covers, for messages (``2.4 m``, ``90 deg``)."""
        raise NotImplementedError

    @cached_property
    def _moves(self) -> tuple[Move, ...]:
        moves = self.moves()
        if self.first is not None and isinstance(moves[0], Along):
            moves = (replace(moves[0], first=self.first), *moves[1:])
        return moves

    def _check_size(self, steps: int) -> None:
        """:class:`PlanTooLong` when ``steps`` steps would last more than
        :data:`MAX_PLAN_DURATION`; the same count as :attr:`n_steps` and :attr:`duration`, from
        numbers only."""
        duration = self.hold + float(steps) * self.period + self.t_double + self.settle
        if duration > MAX_PLAN_DURATION:
            raise PlanTooLong(
                f"{self.kind} plan: {self.extent()} in {float(steps):.4g} steps of at most "
                f"{self.step:g} {self.step_unit}, one every {self.period:g} s, lasts "
                f"{duration:.4g} s; a plan lasts at most {MAX_PLAN_DURATION:g} s "
                "(runtime.walking.MAX_PLAN_DURATION): split it into shorter plans, or take "
                "longer or quicker steps"
            )

    def in_start_frame(self, start: Pose2D) -> WalkPlan:
        """This plan with every pose given in the start frame ``start`` (world) of the robot."""
        return self

    @property
    def anchored(self) -> bool:
        """Whether its geometry is given in the world (a ``to`` goal), not from where it starts:
        then its footsteps depend on the start, and it cannot be moved to another one."""
        return False

    @property
    def n_steps(self) -> int:
        """Number of steps, the closing ones (feet side by side) included."""
        return len(self._sides)

    @cached_property
    def _sides(self) -> tuple[Side, ...]:
        return tuple(p.side for p in self._places(self.nominal_width, START)[0])

    @property
    def t_double(self) -> float:
        return self.double_support * self.period

    @property
    def t_walk_end(self) -> float:
        """Time (s) at which the ZMP is back midway between the feet after the last step."""
        return self.hold + self.n_steps * self.period + self.t_double

    @cached_property
    def duration(self) -> float:
        """Time (s) at which the plan is over: the walk's end, then ``settle`` (kept: the plan
        is frozen, and a rule asks ``finished`` every tick)."""
        return self.t_walk_end + self.settle

    def finished(self, t: float) -> bool:
        """The last step is done and the CoM has settled (at rest over the feet)."""
        return t >= self.duration

    def first_side(self) -> Side:
        return self._sides[0]

    def end_frame(self, start: Pose2D = START) -> Pose2D:
        """The feet's frame (midpoint, heading) at the end, when the plan starts at ``start``."""
        return self._places(self.nominal_width, start)[1]

    def _places(self, width: float, start: Pose2D) -> tuple[list[Any], Pose2D]:
        out: list[Any] = []
        frame = start
        for move in self._moves:
            places, frame = move.places(frame, width)
            out += places
        return out, frame

    def footsteps(self, width: float | None = None, start: Pose2D = START) -> tuple[Footstep, ...]:
        """The steps, in time order, in the frame where the plan starts at ``start``."""
        w = width if width is not None else (self.width or self.nominal_width)
        steps = []
        for i, p in enumerate(self._places(w, start)[0]):
            t0 = self.hold + i * self.period
            steps.append(
                Footstep(
                    p.side,
                    p.pose,
                    t0 + self.t_double,
                    t0 + self.period,
                    p.s,
                    p.lateral,
                    p.line,
                    p.s_from,
                )
            )
        return tuple(steps)

    def initial_feet(self, width: float | None = None, start: Pose2D = START) -> dict[Side, Pose2D]:
        w = width if width is not None else (self.width or self.nominal_width)
        return {"left": start.offset(w / 2.0), "right": start.offset(-w / 2.0)}

    def support(self, t: float) -> Support:
        """Which foot is on the ground at time t (s), or ``"double"``."""
        tau = t - self.hold + TIME_EPS  # s into the walk
        k = math.floor(tau / self.period)
        if k < 0 or k >= self.n_steps:
            return "double"
        if tau - k * self.period < self.t_double:
            return "double"
        return other_side(self._sides[k])


@dataclass(frozen=True, kw_only=True)
class PathPlan(WalkPlan):
    """A walk along one centre line (:meth:`path`)."""

    def path(self) -> Path:
        """The centre line, in the plan's start frame."""
        raise NotImplementedError

    def moves(self) -> tuple[Move, ...]:
        path = self.path()
        if path.length <= 0.0:
            raise PlanError(f"{self.kind} plan has an empty path ({path.length} m)")
        return (Along(path, self.step),)

    def extent(self) -> str:
        return f"{self._path.length:.4g} m"

    def centre_line(self, start: Pose2D = START) -> Path:
        """The centre line in the frame where the plan starts at ``start``."""
        return self._path.in_frame(start)

    @cached_property
    def _path(self) -> Path:
        return self.path()

    @property
    def ds(self) -> float:
        """Centre-line distance between successive footprints (m), ≤ ``step``."""
        return self._path.length / pieces(self._path.length, self.step)


@dataclass(frozen=True, kw_only=True)
class StraightPlan(PathPlan):
    """Walk ``length`` (m) straight ahead."""

    kind: ClassVar[str] = "straight"
    length: float

    def path(self) -> Path:
        _in_range("length", self.length, 0.0, 100.0, "m")
        return Path((Segment(self.length),))


@dataclass(frozen=True, kw_only=True)
class ArcPlan(PathPlan):
    """Walk along a circle of ``radius`` (m) through ``angle`` (rad; > 0 turns left)."""

    kind: ClassVar[str] = "arc"
    radius: float
    angle: float

    def path(self) -> Path:
        _in_range("radius", self.radius, 0.0, 1000.0, "m")
        if not math.isfinite(self.angle) or self.angle == 0.0:
            raise PlanError(f"arc angle must be a non-zero number of radians, got {self.angle!r}")
        return Path(
            (Segment(self.radius * abs(self.angle), math.copysign(1 / self.radius, self.angle)),)
        )


@dataclass(frozen=True, kw_only=True)
class TurnPlan(WalkPlan):
    """Turn on the spot through ``angle`` (rad; > 0 turns left) about the vertical axis through
    the feet's midpoint, at most ``step`` (rad) per step, ending with the feet side by side."""

    kind: ClassVar[str] = "turn"
    step_unit: ClassVar[str] = "rad"
    step: float = DEFAULT_TURN_STEP
    period: float = 0.8
    angle: float

    def moves(self) -> tuple[Move, ...]:
        if not math.isfinite(self.angle) or abs(self.angle) < GOAL_EPS:
            raise PlanError(f"turn angle must be a non-zero number of radians, got {self.angle!r}")
        return (Turn(self.angle, self.step),)

    def extent(self) -> str:
        return f"{math.degrees(self.angle):.4g} deg"


@dataclass(frozen=True, kw_only=True)
class GoalPlan(WalkPlan):
    """Walk to ``goal`` (x, y) (m), arriving with ``heading`` (rad), by the route of fewest steps
    (the first of equals, in this order):

    1. forward along a Dubins curve-straight-curve path of turning radius ``turn_radius`` (m);
    2. a turn on the spot towards the goal, straight to it, a turn on the spot to the heading;
    3. side or back steps to the goal (:class:`~runtime.walking.moves.Shuffle`, the midpoint
       moving at most ``step`` forward or back and min(``step``, 1.5 width) sideways per pair
       of steps: the feet at most 2.5 widths apart), then a turn on the spot to the heading.

    A goal at the start is a turn on the spot. Turns on the spot take at most ``turn_step`` (rad)
    per step. ``frame`` says where the goal is given: ``"start"`` (the plan's start frame) or
    ``"world"`` (the pattern re-expresses it in the start frame measured on the robot; the
    plan's own duration assumes a robot starting at the world origin)."""

    kind: ClassVar[str] = "to"
    goal: tuple[float, float]
    heading: float = 0.0
    turn_radius: float = 0.6
    turn_step: float = DEFAULT_TURN_STEP
    frame: Literal["start", "world"] = "start"

    @property
    def anchored(self) -> bool:
        return self.frame == "world"

    def in_start_frame(self, start: Pose2D) -> GoalPlan:
        if self.frame == "start":
            return self
        local = start.relative(Pose2D(*self.goal, self.heading))
        return replace(self, goal=(local.x, local.y), heading=local.yaw, frame="start")

    def extent(self) -> str:
        return f"a route to ({self.goal[0]:.4g}, {self.goal[1]:.4g}) m"

    def moves(self) -> tuple[Move, ...]:
        if self.frame not in ("start", "world"):
            raise PlanError(f"goal frame must be 'start' or 'world', got {self.frame!r}")
        if len(self.goal) != 2 or not all(math.isfinite(v) for v in self.goal):
            raise PlanError(f"goal must be two finite numbers (x, y) in m, got {self.goal!r}")
        if not math.isfinite(self.heading):
            raise PlanError(f"heading must be a finite number of radians, got {self.heading!r}")
        _in_range("turn_step", self.turn_step, 0.0, MAX_TURN_PER_STEP, "rad")
        routes = self.routes()
        if not routes:
            raise NothingToWalk(
                f"to plan: the goal ({self.goal[0]:g}, {self.goal[1]:g}) m with heading "
                f"{math.degrees(self.heading):g} deg is where the plan starts: nothing to walk"
            )
        return min(routes, key=lambda moves: sum(m.n_steps for m in moves))

    def routes(self) -> list[tuple[Move, ...]]:
        """The candidate routes, in order of preference (see the class docstring)."""
        x, y = self.goal
        heading = wrap_angle(self.heading)
        distance = math.hypot(x, y)
        if distance < GOAL_EPS:
            return [self._turns(heading)] if abs(heading) >= GOAL_EPS else []
        towards = math.atan2(y, x)
        width = self.width or self.nominal_width
        forward = (Along(dubins_path(Pose2D(x, y, heading), self.turn_radius), self.step),)
        spin = (
            *self._turns(towards),
            Along(Path((Segment(distance),)), self.step),
            *self._turns(wrap_angle(heading - towards)),
        )
        aside = (Shuffle(x, y, self.step, min(self.step, 1.5 * width)), *self._turns(heading))
        return [forward, spin, aside]

    def _turns(self, angle: float) -> tuple[Move, ...]:
        """A turn on the spot through ``angle`` (rad), or none when it is below GOAL_EPS."""
        return (Turn(angle, self.turn_step),) if abs(angle) >= GOAL_EPS else ()


def straight(length: float, step: float, period: float, **options: Any) -> StraightPlan:
    """Straight ahead for ``length`` (m), steps of ``step`` (m) every ``period`` (s)."""
    _check_options(StraightPlan, options)
    return StraightPlan(length=length, step=step, period=period, **options)


def arc(radius: float, angle: float, step: float, period: float, **options: Any) -> ArcPlan:
    """Along a circle of ``radius`` (m) through ``angle`` (rad, > 0 to the left)."""
    _check_options(ArcPlan, options)
    return ArcPlan(radius=radius, angle=angle, step=step, period=period, **options)


def to(
    goal_xy: tuple[float, float], heading: float, step: float, period: float, **options: Any
) -> GoalPlan:
    """To ``goal_xy`` (m) in the start frame, ending with ``heading`` (rad)."""
    _check_options(GoalPlan, options)
    goal = (float(goal_xy[0]), float(goal_xy[1]))
    return GoalPlan(goal=goal, heading=heading, step=step, period=period, **options)


def turn(angle: float, **options: Any) -> TurnPlan:
    """On the spot through ``angle`` (rad, > 0 to the left); ``step`` (rad per step) and
    ``period`` (s) among the options."""
    _check_options(TurnPlan, options)
    return TurnPlan(angle=angle, **options)


def _check_options(cls: type[WalkPlan], options: Mapping[str, Any]) -> None:
    valid = {f.name for f in fields(cls)}
    unknown = sorted(set(options) - valid)
    if unknown:
        raise PlanError(
            f"{cls.kind} plan has no option {', '.join(map(repr, unknown))}; "
            f"options: {', '.join(sorted(valid))}"
        )


def _check_along(kind: str, move: Along, width: float) -> None:
    """:class:`StepError` when a walk along a line turns more than :data:`MAX_TURN_PER_STEP`
    between footprints, or so tightly that the inner foot would have no radius left."""
    path = move.path
    turn = path.max_curvature * path.length / move.pieces
    if turn > MAX_TURN_PER_STEP:
        raise StepError(
            f"{kind} plan turns {turn:.2f} rad per step, more than {MAX_TURN_PER_STEP}"
            f" rad: lengthen the radius or shorten the step ({move.step} m)"
        )
    if path.max_curvature * width / 2.0 >= 0.9:
        raise StepError(
            f"{kind} plan: turning radius {1 / path.max_curvature:.3f} m is too tight "
            f"for feet {width} m apart"
        )


def _in_range(
    name: str, value: float, low: float, high: float, unit: str, low_closed: bool = False
) -> None:
    ok = isinstance(value, int | float) and math.isfinite(value) and value <= high
    ok = ok and (value >= low if low_closed else value > low)
    if not ok:
        bracket = "[" if low_closed else "("
        raise PlanError(f"{name} must be in {bracket}{low:g}, {high:g}] {unit}, got {value!r}")
