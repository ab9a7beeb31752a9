"""What ``time_in(PHASE)`` and ``since(push T)`` read: the phase clock and the action times.

The engine tells :class:`Timers` what happened as it applies each tick's actions: the phase
entered (and when), the tasks that entered or left the stack (from the stack before and after
the tick's edits, whatever made them: a push, a pop, ``pop best of``, a phase's stack), and the
grippers commanded. Rule conditions read the times back through the rule state
(:class:`runtime.rules.RuleState`); an event that has not happened yet reads NaN, so every
comparison with it is false. Times are differences of tick times rounded to the nanosecond
(:func:`runtime.rules.trackers.elapsed`), so a threshold is crossed at the same tick whenever
the event happened.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from runtime.rules.trackers import elapsed

__all__ = ["Timers"]


class Timers:
    """The current phase, when it was entered (s), and the last time of each action event."""

    def __init__(self) -> None:
        self.phase: str | None = None
        self.entered_at = 0.0
        self._last: dict[tuple[str, str], float] = {}  # (verb, name) -> s

    def enter(self, phase: str, t: float) -> None:
        self.phase, self.entered_at = phase, t

    def stack_changed(self, t: float, before: Iterable[str], after: Iterable[str]) -> None:
        """Tasks in ``after`` and not ``before`` were pushed at ``t``; the reverse popped."""
        old, new = set(before), set(after)
        for task in new - old:
            self._last["push", task] = t
        for task in old - new:
            self._last["pop", task] = t

    def commanded(self, gripper: str, command: str, t: float) -> None:
        """A gripper was commanded to ``close`` or ``open`` at ``t``."""
        self._last[command, gripper] = t

    def time_in(self, phase: str, now: float) -> float:
        """Seconds in ``phase`` since its last entry while it is current; 0 while it is not."""
        return elapsed(now, self.entered_at) if phase == self.phase else 0.0

    def since(self, verb: str, name: str, now: float) -> float:
        """Seconds since ``verb name`` last happened; NaN before the first time."""
        last = self._last.get((verb, name))
        return math.nan if last is None else elapsed(now, last)
