"""From a mission's plan keyword to a plan, and from a plan to the leg references of the walk task.

``PLANS`` maps the language's plan keywords (``straight``, ``arc``, ``to``, ``turn``, ``stand``) to
their factories; :func:`plan_from_args` builds one from the argument names the language uses
(``sotlang.signatures``: ``height`` for the swing height, ``goal`` for the goal point, which the
language gives in the world frame), and
:func:`leg_reference_provider` turns any plan into what ``walk(plan)`` consumes: a
:class:`~runtime.walking.pattern.WalkingPattern`, or a :class:`~runtime.walking.standing.Standing`
posture for ``stand``. With ``cache=True`` it keeps the last few patterns it built: the compiler
builds every plan's pattern to check that the legs can follow it (``sotlang.compiler``), and the
run that follows asks for the same one.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from runtime.walking.errors import PlanError
from runtime.walking.plans import WalkPlan, arc, straight, to, turn
from runtime.walking.reference import LegReferenceProvider

if TYPE_CHECKING:
    from runtime.robots.model import RobotModel

__all__ = [
    "CACHE_SIZE",
    "LANGUAGE_DEFAULTS",
    "LANGUAGE_NAMES",
    "PLANS",
    "StandPlan",
    "leg_reference_provider",
    "plan_from_args",
    "stand",
]


@dataclass(frozen=True)
class StandPlan:
    """Stand still on both feet; finished from the start."""

    kind: ClassVar[str] = "stand"
    duration: ClassVar[float] = 0.0

    def finished(self, t: float) -> bool:
        return True


def stand() -> StandPlan:
    return StandPlan()


PLANS: Mapping[str, Callable[..., WalkPlan | StandPlan]] = {
    "straight": straight,
    "arc": arc,
    "to": to,
    "turn": turn,
    "stand": stand,
}

# language argument name -> factory argument name, where they differ
LANGUAGE_NAMES: Mapping[str, str] = {"height": "step_height", "goal": "goal_xy"}
# what the language means without saying it: a goal of `to` is in the world
LANGUAGE_DEFAULTS: Mapping[str, Mapping[str, Any]] = {"to": {"frame": "world"}}


def plan_from_args(
    kind: str, args: Mapping[str, Any], nominal_width: float | None = None
) -> WalkPlan | StandPlan:
    """The plan ``kind`` built from keyword ``args`` in SI units, named as in the language, for
    a robot whose stance is ``nominal_width`` (m) wide (its profile's ``walking.step_width``;
    None: :data:`~runtime.walking.plans.DEFAULT_STEP_WIDTH`)."""
    if kind not in PLANS:
        raise PlanError(f"unknown plan {kind!r}; plans: {', '.join(sorted(PLANS))}")
    named = dict(LANGUAGE_DEFAULTS.get(kind, {}))
    named.update({LANGUAGE_NAMES.get(k, k): v for k, v in args.items() if v is not None})
    if nominal_width is not None and kind != "stand":
        named["nominal_width"] = nominal_width
    try:
        return PLANS[kind](**named)
    except TypeError as exc:
        raise PlanError(f"plan {kind}({', '.join(args)}): {exc}") from None


CACHE_SIZE = 8  # walking patterns kept by leg_reference_provider(cache=True), the last used
_PATTERNS: OrderedDict[Hashable, LegReferenceProvider] = OrderedDict()


def leg_reference_provider(
    robot: RobotModel,
    plan: WalkPlan | StandPlan,
    q0: np.ndarray | None = None,
    *,
    cache: bool = False,
    **options: Any,
) -> LegReferenceProvider:
    """What ``walk(plan)`` tracks: the walking pattern of ``plan`` from the posture ``q0`` (nq,)
    (default: the robot's reference posture), or, for ``stand``, that posture held.
    ``options`` go to :class:`~runtime.walking.pattern.WalkingPattern` (dt, horizon, ...).

    With ``cache``, a pattern built before for the same robot, plan, posture (to the bit) and
    options is returned again (a pattern is a precomputed table that its users only read);
    the :data:`CACHE_SIZE` last used are kept."""
    q = np.array(robot.q_reference if q0 is None else q0, dtype=float)
    if isinstance(plan, StandPlan):
        from runtime.walking.standing import Standing

        return Standing(q[robot.group_q("legs")])
    from runtime.walking.pattern import WalkingPattern

    if not cache:
        return WalkingPattern(robot, plan, q, **options)
    key = (robot.profile.name, plan, q.tobytes(), tuple(sorted(options.items())))
    pattern = _PATTERNS.get(key)
    if pattern is None:
        pattern = _PATTERNS[key] = WalkingPattern(robot, plan, q, **options)
        while len(_PATTERNS) > CACHE_SIZE:
            _PATTERNS.popitem(last=False)
    _PATTERNS.move_to_end(key)
    return pattern
