"""The legs' timeline in a run: which walking plan the legs follow, since when, and from where.

A plan walks while its walk task (``walk(plan)``) is in the stack; a stack holds at most one walk
task (:meth:`Gait.admit`). Each tick, once the rules have edited the stack, :meth:`Gait.follow`
looks at it:

* **A walk task enters the stack** (at a tick of mission time t₀; a task of the initial stack at
  t₀ = 0): its plan starts, its clock τ = t − t₀, from the feet where the controller believes they
  are (the commanded legs, with the base the controller uses: the engine's kinematic state, not the
  simulator's truth). Two patterns of a plan are built before the run: from the initial posture,
  and, for a plan a rule pushes, from the stance every plan ends in (the soles flat, the CoM at
  rest: :func:`~runtime.engine.setup.chain_posture`). When the commanded legs are the start
  posture of one of them (within :data:`LEGS_TOLERANCE`: standing since the start, or after
  another plan, which ends with the feet side by side as every plan starts), that pattern is
  reused, moved on the ground to the feet's frame (:class:`~runtime.walking.placed.PlacedWalk`);
  otherwise (the legs moved by other tasks, feet left apart by a walk cut short, a ``to`` goal
  given in the world seen from elsewhere than the run's start) the pattern is built then, from the
  commanded configuration (about a second of leg IK per 5 s of plan, in the control loop). Plans
  pushed one after the other chain: the next starts where the last ended.
* **The walk task leaves the stack**: the plan stops. Walked to its end (``finished``), it stays
  finished; cut short, it is not (``finished(plan)`` is false until a walk of the plan reaches
  its end). The stack then owns the legs, as any other joints: the gait stands, on the feet where
  the legs are, in double support.
* **No walk task in the stack**: the gait stands (double support; the ZMP reference is NaN).
* ``stand()`` walked: the legs held where they are when its task enters the stack (in the
  initial stack, the initial posture); ``finished`` is true from the start.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from runtime.robots.state import KinematicState
from runtime.stack.stack import Stack
from runtime.tasks.world import UnknownWorldName
from runtime.walking.errors import NothingToWalk
from runtime.walking.generator import yaw_of
from runtime.walking.path import Pose2D
from runtime.walking.pattern import WalkingPattern
from runtime.walking.placed import PlacedWalk, feet_frame, placement_between
from runtime.walking.reference import LegReference, LegReferenceProvider
from runtime.walking.standing import Standing

__all__ = ["ANCHOR_TOLERANCE", "LEGS_TOLERANCE", "Gait", "GaitChange", "Refusal"]

# rad: commanded legs this close to a pattern's start posture start it as built. A plan ends within
# 0.4 mrad of the chain posture (its CoM still settling); the initial posture is 2 mrad from it.
LEGS_TOLERANCE = 1e-3
# (m, rad): a plan given in the world reuses its pattern only from this close to where it was built
ANCHOR_TOLERANCE = (1e-3, 1e-3)

Builder = Callable[[str, np.ndarray], LegReferenceProvider]  # (plan, q (nq,)) -> its pattern


@dataclass(frozen=True)
class Refusal:
    """A walk task pushed while ``walking`` (another walk task) stays in the stack: popped again."""

    task: str
    walking: str

    @property
    def message(self) -> str:
        return (
            f"push {self.task} refused: {self.walking} is in the stack and a stack holds one "
            f"walk task; pop {self.walking} in the same tick to walk {self.task}'s plan next"
        )


@dataclass(frozen=True)
class GaitChange:
    """A plan that started (``start``) or stopped (``stop``) this tick, and how."""

    action: str
    plan: str
    task: str
    message: str


class AtPush:
    """The provider of a plan given in the world (``to``) that the run does not walk from its
    start: its route depends on where a push finds the robot, so it is built then
    (:meth:`Gait._built`); until its first walk it is not finished."""

    def __init__(self, plan: str) -> None:
        self.plan = plan

    def leg_reference(self, t: float) -> LegReference:
        raise UnknownWorldName(f"plan {self.plan!r} has no pattern before its push builds one")

    def finished(self, t: float) -> bool:
        return False


class Gait:
    """Which plan the legs follow (see the module docstring). ``providers``: every plan's
    compile-time leg references (built from the initial posture); ``walks``: walk task → plan;
    ``stack``: the initial stack; ``legs0`` (12,): the initial legs; ``build``: a plan's pattern
    from a configuration; ``soles``: each foot's sole frame; ``chained``: the patterns of the
    plans a rule pushes, built from the stance a plan ends in."""

    def __init__(
        self,
        providers: Mapping[str, LegReferenceProvider],
        walks: Mapping[str, str],
        stack: Sequence[str],
        legs0: np.ndarray,
        build: Builder,
        soles: Mapping[str, str],
        chained: Mapping[str, LegReferenceProvider] | None = None,
    ) -> None:
        self.providers = providers
        self.chained = dict(chained or {})
        self.walks = dict(walks)
        self._build = build
        self._soles = soles
        self._standing = Standing(np.array(legs0, dtype=float))
        self._ended: set[str] = set()
        self._walked: dict[str, object] = {}  # plan -> the provider of its last walk
        self._current: tuple[str, str, PlacedWalk] | None = None  # (task, plan, walk)
        self._refs: dict[str | None, LegReference] = {}  # this tick's references, by plan
        self._t = math.nan
        task = self._walk_task(stack)
        if task is not None:  # from t = 0, as built: the pattern the compiler checked
            plan = self.walks[task]
            self._current = (task, plan, PlacedWalk(self.providers[plan]))

    # -- the stack ---------------------------------------------------------------------------
    def admit(self, before: Stack, after: Stack) -> tuple[Stack, list[Refusal]]:
        """``after`` (the stack the rules of a tick left, from ``before``) with at most one walk
        task: one already in ``before`` stays, else the highest pushed; the others are popped."""
        walking = [t for t in after.tasks if t in self.walks]
        if len(walking) <= 1:
            return after, []
        keep = next((t for t in walking if t in before.tasks), walking[0])
        refusals = [Refusal(t, keep) for t in walking if t != keep]
        for r in refusals:
            after = after.pop(r.task).stack
        return after, refusals

    def follow(self, t: float, stack: Stack, state: KinematicState) -> list[GaitChange]:
        """Start or stop plans after the stack edits of the tick at ``t`` (s); ``state`` is the
        tick's kinematic state (commanded joints)."""
        task = self._walk_task(stack.tasks)
        current = self._current
        if current is not None and current[0] == task:
            return []
        changes = []
        if current is not None:
            changes.append(self._stop(t, state))
        if task is not None:
            changes.append(self._start(task, t, state))
        self._refs = {}
        return changes

    # -- references --------------------------------------------------------------------------
    def reference(self, t: float) -> LegReference:
        """The legs' reference at t (s): the walking plan's, or standing."""
        current = self._current
        return self._reference(current[1] if current else None, t)

    def leg_reference(self, plan: str, t: float) -> LegReference:
        """What ``walk(plan)`` tracks at t (s): the plan's pattern while it walks, else the
        standing reference (the legs where the last walk left them)."""
        if plan not in self.providers:
            known = ", ".join(self.providers) or "none"
            raise UnknownWorldName(f"no leg reference for plan {plan!r}; plans: {known}")
        current = self._current
        return self._reference(plan if current and current[1] == plan else None, t)

    def finished(self, plan: str, t: float) -> bool:
        """A walk of ``plan`` has reached its end (``stand``: always)."""
        current = self._current
        if current is not None and current[1] == plan:
            return current[2].finished(t)
        provider = self.providers.get(plan)
        if provider is None:
            raise UnknownWorldName(f"no plan {plan!r}; plans: {', '.join(self.providers)}")
        return isinstance(provider, Standing) or plan in self._ended

    def zmp_reference(self, t: float) -> np.ndarray:
        """The planned ZMP (3,) on the floor (m, world) at t (s); NaN while standing."""
        current = self._current
        return current[2].zmp_reference(t) if current else np.full(3, np.nan)

    def duration(self, plan: str) -> float | None:
        """How long a walk of ``plan`` lasts (s) from its push: the walk now walked or last
        walked (built where its push found the robot, maybe), else the prebuilt pattern's;
        None for a plan with none (standing, or not built yet)."""
        current = self._current
        if current is not None and current[1] == plan:
            provider: object = current[2].provider
        else:
            provider = self._walked.get(plan, self.providers.get(plan))
        duration = getattr(provider, "duration", None)
        return float(duration) if isinstance(duration, float | int) else None

    @property
    def walking(self) -> str | None:
        """The plan the legs follow now, if any."""
        return self._current[1] if self._current else None

    # -- helpers -----------------------------------------------------------------------------
    def _reference(self, plan: str | None, t: float) -> LegReference:
        """One reference object per plan and tick (the walk task keeps its checked arrays)."""
        if t != self._t:
            self._t, self._refs = t, {}
        ref = self._refs.get(plan)
        if ref is None:
            walk = self._current[2] if plan is not None and self._current else self._standing
            ref = self._refs[plan] = walk.leg_reference(t)
        return ref

    def _walk_task(self, stack: Sequence[str]) -> str | None:
        return next((t for t in stack if t in self.walks), None)

    def _stop(self, t: float, state: KinematicState) -> GaitChange:
        task, plan, walk = self._current  # type: ignore[misc]
        self._walked[plan] = walk.provider
        ended = walk.finished(t)
        (self._ended.add if ended else self._ended.discard)(plan)
        foot = walk.leg_reference(t).support_foot
        self._standing = Standing(state.group_positions("legs").copy(), foot)
        self._current = None
        how = "walked to its end" if ended else "cut short: not finished"
        if isinstance(walk.provider, Standing):
            how = "it stood"
        return GaitChange("stop", plan, task, f"plan {plan} stops ({how}); the legs stand")

    def _start(self, task: str, t: float, state: KinematicState) -> GaitChange:
        plan = self.walks[task]
        provider = self.providers[plan]
        legs = state.group_positions("legs").copy()
        self._ended.discard(plan)
        here = self._feet(state)
        where = f"from ({here.x:.3f}, {here.y:.3f}) m, heading {math.degrees(here.yaw):.1f} deg"
        if isinstance(provider, Standing):
            walk = PlacedWalk(Standing(legs, self._standing.support_foot), t)
            how = "the legs held where they are"
        elif isinstance(provider, AtPush):
            walk, how = self._built(plan, t, state, legs)
        elif not isinstance(provider, WalkingPattern):
            walk, how = PlacedWalk(provider, t), "as given"
        else:
            pattern = self._closest(plan, legs)
            placement = None
            if pattern is not None:
                placement = placement_between(pattern.start_frame, here)
                if pattern.anchored and not _near_identity(placement):
                    pattern = None
            if pattern is not None:
                walk, how = PlacedWalk(pattern, t, placement), "its pattern placed there"
            else:
                walk, how = self._built(plan, t, state, legs)
        self._current = (task, plan, walk)
        return GaitChange("start", plan, task, f"plan {plan} starts {where} ({how})")

    def _built(
        self, plan: str, t: float, state: KinematicState, legs: np.ndarray
    ) -> tuple[PlacedWalk, str]:
        """The plan's pattern built where the robot is at t (s); a plan given in the world whose
        goal is where the robot already stands is walked at once (nothing to walk: it stands,
        and is finished)."""
        try:
            return PlacedWalk(self._build(plan, np.array(state.q, dtype=float)), t), (
                "its pattern built there"
            )
        except NothingToWalk:
            standing = Standing(legs, self._standing.support_foot)
            return PlacedWalk(standing, t), "already at its goal: nothing to walk, it stands"

    def _closest(self, plan: str, legs: np.ndarray) -> WalkingPattern | None:
        """Of the plan's prebuilt patterns, the one whose start posture is closest to ``legs``
        (12,), if within :data:`LEGS_TOLERANCE`."""
        best, gap = None, LEGS_TOLERANCE
        for provider in (self.providers[plan], self.chained.get(plan)):
            if isinstance(provider, WalkingPattern):
                d = float(np.max(np.abs(legs - provider.q_legs[0])))
                if d <= gap:
                    best, gap = provider, d
        return best

    def _feet(self, state: KinematicState) -> Pose2D:
        """The feet's frame in the controller's state (the soles' midpoint and bisector)."""
        feet = {}
        for side, frame in self._soles.items():
            R, p = state.pose(frame)
            feet[side] = Pose2D(float(p[0]), float(p[1]), yaw_of(R))
        return feet_frame(feet["left"], feet["right"])


def _near_identity(p: Pose2D) -> bool:
    dist, angle = ANCHOR_TOLERANCE
    return math.hypot(p.x, p.y) <= dist and abs(p.yaw) <= angle
