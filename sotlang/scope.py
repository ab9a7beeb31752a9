"""Names a mission can use, by namespace, and their resolution with "did you mean".

Namespaces: the mission's ``task``, ``object``, ``plan``, ``const`` and ``phase`` declarations
(one namespace for all of them: a name means one thing); the robot
profile's joint ``group``\\ s, ``frame``\\ s, ``gripper``\\ s and ``camera``\\ s; the ``color``
names of :mod:`runtime.colors`. A reference is resolved by the type of the place it
appears in (:class:`sotlang.paramtypes.Ref`): ``right_gripper`` is a frame for ``position``
and a gripper for ``close``. Suggestions are difflib's closest name over the namespaces the
place accepts, never over the others, found by :mod:`sotlang.suggestions` with one budget
per mission, so that thousands of unknown names cost linear time.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable

from runtime.colors import NAMED_COLORS
from runtime.errors import RuntimeFault
from runtime.robots.profile import RobotProfile, available_robots, load_profile
from sotlang import ast, checked, codes
from sotlang.diagnostics import Diagnostic
from sotlang.keywords import KEYWORDS
from sotlang.kinematic_tree import HINTS
from sotlang.paramtypes import Ref
from sotlang.signatures import FUNCTIONS, POSTURE_WORDS
from sotlang.spans import SourceSpan
from sotlang.suggestions import Budget, Suggester, closest

__all__ = ["PROFILE_KINDS", "Scope", "suggest"]

PROFILE_KINDS = ("group", "frame", "gripper", "camera")
_WORDS = {
    "task": ("a task", "tasks"),
    "object": ("an object", "objects"),
    "plan": ("a plan", "plans"),
    "const": ("a constant", "constants"),
    "phase": ("a phase", "phases"),
    "group": ("a joint group", "joint groups"),
    "frame": ("a frame", "frames"),
    "gripper": ("a gripper", "grippers"),
    "camera": ("a camera", "cameras"),
    "color": ("a colour", "colours"),
}


def suggest(name: str, candidates: Iterable[str]) -> str | None:
    """``did you mean 'x'?`` for the closest candidate of a small set, or None."""
    match = closest(name, candidates)
    return f"did you mean '{match}'?" if match else None


def a_kind(kind: str) -> str:
    return _WORDS[kind][0]


class Scope:
    """Every namespace of one mission, filled as declarations are read."""

    def __init__(self, profile: RobotProfile | None, broken: frozenset[str]) -> None:
        self.profile = profile
        # Names of declarations that did not parse or did not check: their uses are never
        # reported (the declaration's own error says what is wrong, once).
        self.broken: set[str] = set(broken)
        self.names: dict[str, dict[str, SourceSpan | None]] = {k: {} for k in (*_WORDS.keys(),)}
        if profile is not None:
            self.names["group"] = dict.fromkeys(profile.joint_groups)
            self.names["frame"] = dict.fromkeys(profile.frames)
            self.names["gripper"] = dict.fromkeys(profile.grippers)
            self.names["camera"] = dict.fromkeys(profile.cameras)
        self.names["color"] = dict.fromkeys(NAMED_COLORS)
        self.budget = Budget()  # shared by every suggestion of this mission
        self._suggesters: dict[Hashable, tuple[int, Suggester]] = {}

    def suggest(
        self, name: str, key: Hashable, version: int, candidates: Callable[[], Iterable[str]]
    ) -> str | None:
        """``did you mean 'x'?`` over a namespace (or a union) named by ``key``.

        Namespaces only grow while a mission is checked: the caller gives their size as the
        ``version``, and the index is built again (``candidates`` called) only when it
        changed."""
        cached = self._suggesters.get(key)
        if cached is None or cached[0] != version:
            cached = self._suggesters[key] = (version, Suggester(candidates(), self.budget))
        match = cached[1].closest(name)
        return f"did you mean '{match}'?" if match else None

    def suggest_kind(self, name: str, kinds: tuple[str, ...]) -> str | None:
        size = sum(len(self.names[k]) for k in kinds)
        return self.suggest(name, kinds, size, lambda: self.candidates(kinds))

    def poison(self, name: str) -> None:
        """``name``'s declaration failed (``const d = 0.5 mm/q``): its uses say nothing more."""
        self.broken.add(name)

    def kinds_of(self, name: str) -> list[str]:
        return [k for k, names in self.names.items() if name in names]

    def declare(self, kind: str, name: ast.Name, diags: list[Diagnostic]) -> bool:
        """Declare a mission name; report duplicates and reserved names. True if declared."""
        text = name.text
        for other in ("task", "object", "plan", "const", "phase"):
            first = self.names[other].get(text)
            if text in self.names[other]:
                where = f" at line {first.line}" if first else ""
                diags.append(
                    codes.DUPLICATE(
                        name.span,
                        f"'{text}' is already declared as {a_kind(other)}{where}",
                        help="choose another name",
                    )
                )
                return False
        reason = self._reserved(text)
        if reason:
            diags.append(codes.RESERVED(name.span, f"'{text}' cannot be declared: {reason}"))
            return False
        self.names[kind][text] = name.span
        return True

    def _reserved(self, text: str) -> str | None:
        if text in KEYWORDS:
            return "it is a keyword"
        if text in FUNCTIONS:
            what = "the built-in signal" if FUNCTIONS[text].bare else "a function of conditions"
            return f"it is {what} '{text}'"
        if text in POSTURE_WORDS:
            return f"it is a posture target: 'posture(group, {text})' is {POSTURE_WORDS[text]}"
        robot = [k for k in PROFILE_KINDS if text in self.names[k]]
        if robot and self.profile is not None:
            kinds = " and ".join(a_kind(k) for k in robot)
            return f"it is {kinds} of robot {self.profile.name}"
        return None

    def resolve(self, name: ast.Name, ref: Ref, diags: list[Diagnostic]) -> checked.Ref | None:
        """The reference ``name`` in a place that accepts ``ref``; None (reported) if none."""
        for kind in ref.kinds:
            if name.text in self.names[kind]:
                return checked.Ref(kind, name.text, name.span)
        if name.text in self.broken:
            return None
        if self.profile is None and any(k in PROFILE_KINDS for k in ref.kinds):
            return None  # the robot is unknown: its names cannot be checked
        wanted = " or ".join(a_kind(k) for k in ref.kinds)
        other = self.kinds_of(name.text)
        if other:
            diags.append(
                codes.WRONG_KIND(
                    name.span,
                    f"expected {wanted}, but '{name.text}' is {a_kind(other[0])}",
                    help=self.kind_hint(name.text, ref.kinds, other[0])
                    or self.suggest_kind(name.text, ref.kinds),
                )
            )
            return None
        diags.append(self.unknown(name, ref.kinds))
        return None

    def kind_hint(self, name: str, wanted: tuple[str, ...], actual: str) -> str | None:
        """A hint from the robot's structure: the group that moves a frame, and back."""
        if self.profile is None:
            return None
        for kind in wanted:
            hint = HINTS.get((kind, actual))
            found = hint(self.profile, name) if hint is not None else None
            if found:
                return found
        return None

    def candidates(self, kinds: Iterable[str]) -> list[str]:
        return [n for k in kinds for n in self.names[k]]

    def unknown(self, name: ast.Name, kinds: tuple[str, ...]) -> Diagnostic:
        """E201 for ``name`` where one of ``kinds`` was expected, with a suggestion or a list."""
        what = " or ".join(k if k != "group" else "joint group" for k in kinds)
        other = self._other_robot(name.text, kinds)
        # a name of another robot's profile (``neck`` on a robot without one): what this robot
        # has instead, not the nearest spelling of something else
        hint = None if other else self.suggest_kind(name.text, kinds)
        note = None
        if hint is None:
            parts = []
            for k in kinds:
                known = self.names[k]
                if known and len(known) <= 12:
                    parts.append(f"{_WORDS[k][1]}: {', '.join(known)}")
                elif not known:
                    parts.append(f"no {_WORDS[k][1]} are declared")
            note = "; ".join(parts) or None
        message = f"unknown {what} '{name.text}'"
        if other is not None and self.profile is not None:
            message += f" (it is {other}, not of {self.profile.name})"
        return codes.UNKNOWN_NAME(name.span, message, help=hint, note=note)

    def _other_robot(self, text: str, kinds: tuple[str, ...]) -> str | None:
        """``a joint group of talos`` when another robot's profile has ``text`` as one of
        ``kinds`` (None: none has, or no robot is known)."""
        if self.profile is None:
            return None
        for robot in available_robots():
            if robot == self.profile.name:
                continue
            try:
                other = load_profile(robot)
            except RuntimeFault:  # a broken profile of the user's: no hint from it
                continue
            spaces = {
                "group": other.joint_groups,
                "frame": other.frames,
                "gripper": other.grippers,
                "camera": other.cameras,
            }
            for kind in kinds:
                if text in spaces.get(kind, ()):
                    return f"{a_kind(kind)} of {robot}"
        return None
