"""A mission as the engine runs it: runtime values only, every quantity in SI units.

The language's compiler (``sotlang.compiler``) builds a :class:`MissionPlan` from a checked
mission; a Python user can build one directly. Nothing here refers to source text except the
rules' line numbers and texts, kept for the events log.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from runtime.rules.actions import Action, Push
from runtime.rules.engine import Rule

__all__ = [
    "JointLimitPlan",
    "MissionPlan",
    "MotionPlan",
    "ObjectPlan",
    "PhasePlan",
    "TaskPlan",
    "WalkPlanSpec",
]


@dataclass(frozen=True)
class ObjectPlan:
    """A sphere: radius (m), colour name (:data:`runtime.colors.NAMED_COLORS`), start (m, world)."""

    name: str
    radius: float
    color: str
    position: tuple[float, float, float]


@dataclass(frozen=True)
class MotionPlan:
    """How the person's hand moves an object: ``drift`` (speed m/s, within m) or ``still``."""

    kind: str
    speed: float = 0.0
    within: float = 0.0


@dataclass(frozen=True)
class WalkPlanSpec:
    """A walking plan by its keyword (``straight``, ``arc``, ``to``, ``stand``) and SI arguments
    named as in the language (:func:`runtime.walking.plan_from_args`)."""

    name: str
    kind: str
    args: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TaskPlan:
    """A task by kind and constructor arguments (:func:`runtime.tasks.make_task`); gain λ in 1/s."""

    name: str
    kind: str
    args: Mapping[str, Any]
    gain: float


@dataclass(frozen=True)
class JointLimitPlan:
    """``avoid joint_limits(margin: ρ) gain κ``: eq. (26)'s ρ (fraction of the range), κ in 1/s."""

    margin: float
    gain: float


@dataclass(frozen=True)
class PhasePlan:
    """A phase: the stack it runs (None: the stack stays as it is on entry), the actions done
    on each entry (in order), and where it is written (for the events log)."""

    name: str
    stack: tuple[str, ...] | None = None
    entry: tuple[Action, ...] = ()
    line: int = 0
    entry_text: str = ""


@dataclass(frozen=True)
class MissionPlan:
    """Everything the engine needs to run a mission."""

    name: str
    robot: str
    control_hz: float
    cameras: tuple[str, ...]
    camera_hz: float
    seed: int
    objects: tuple[ObjectPlan, ...]
    motions: Mapping[str, MotionPlan]  # by object name; absent: held still
    plans: Mapping[str, WalkPlanSpec]
    tasks: Mapping[str, TaskPlan]  # in declaration order
    stack: tuple[str, ...]  # initial stack, highest priority first
    rules: tuple[Rule, ...]
    smooth_rate: float | None = None  # μ of eq. (2)-(3), 1/s
    joint_limits: JointLimitPlan | None = None
    source_path: str = "<plan>"
    phases: Mapping[str, PhasePlan] = field(default_factory=dict)  # the first one starts
    time_limit: float | None = None  # s; None: the run's default (RunOptions.max_time)
    view: str | None = None  # the frame whose side the video watches; None: the acting hand's

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_hz

    @property
    def first_phase(self) -> PhasePlan | None:
        """The phase the mission starts in (None: a mission without phases)."""
        return next(iter(self.phases.values()), None)

    @property
    def initial_stack(self) -> tuple[str, ...]:
        """The stack of the first tick: the first phase's own, else the top-level one."""
        first = self.first_phase
        return first.stack if first is not None and first.stack is not None else self.stack

    def initial_walks(self) -> frozenset[str]:
        """The plans of the walk tasks of the initial stack: walked from the run's start."""
        walks = {name: str(t.args["plan"]) for name, t in self.tasks.items() if t.kind == "walk"}
        return frozenset(walks[task] for task in self.initial_stack if task in walks)

    def pushed_walks(self) -> frozenset[str]:
        """The plans of the walk tasks that may enter the stack after the start: pushed by a
        rule or a phase's entry, or in the stack of a phase entered later; they may start after
        another plan (from the stance a plan ends in)."""
        walks = {name: str(t.args["plan"]) for name, t in self.tasks.items() if t.kind == "walk"}
        actions = [a for rule in self.rules for a in rule.actions]
        entering: set[str] = set()
        for k, phase in enumerate(self.phases.values()):
            actions.extend(phase.entry)
            if k > 0:
                entering.update(phase.stack or ())
        entering.update(a.task for a in actions if isinstance(a, Push))
        return frozenset(walks[task] for task in entering if task in walks)
