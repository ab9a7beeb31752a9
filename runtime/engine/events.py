"""One record per thing that happened in a run: :class:`Event`, a line of ``events.jsonl``.

The rules' actions, the engine (a walking plan started or stopped, a grasp begun or ended, a
walk task refused) and the run (its start and its outcome) all make :class:`Event` values; the
run writes each as one JSON object (:meth:`Event.as_json`, DESIGN.md §5.3) the moment it is
made, and the metrics, the warnings and the report read those objects, from memory during the
run or from the file afterwards (:meth:`Event.from_json` makes the value again).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Event"]

# the keys of an Event's own fields in events.jsonl; any other key is one of its ``details``
_FIELDS = ("t", "tick", "rule", "rule_text", "action", "task", "changed", "message", "stack", "why")


@dataclass(frozen=True)
class Event:
    """What happened at tick ``tick`` (time ``t``, s): ``action`` (``push``, ``pop``, ``close``,
    ``phase``, ``walk``, ``holding``, ``start``, ``success``...), on ``task`` if any, made by the
    rule at line ``rule`` (None: not a rule's) whose text is ``rule_text``; ``changed`` says
    whether it changed anything (a rule's action: None elsewhere), ``message`` what it did in
    words, ``stack`` the stack after it, ``why`` the values that made it happen. ``details``
    are the action's own facts: a phase's ``phase`` and ``from``, a grasp's ``gripper`` and
    ``object``, a walk's ``plan``."""

    t: float
    tick: int
    action: str
    stack: tuple[str, ...]
    why: tuple[str, ...] = ()
    rule: int | None = None
    rule_text: str | None = None
    task: str | None = None
    changed: bool | None = None
    message: str | None = None
    details: Mapping[str, Any] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """The line of ``events.jsonl``: ``t, tick, rule``, ``rule_text`` (a rule's), ``action,
        task``, the details, ``changed`` and ``message`` (when set), ``stack, why``."""
        out: dict[str, Any] = {"t": self.t, "tick": self.tick, "rule": self.rule}
        if self.rule_text is not None:
            out["rule_text"] = self.rule_text
        out["action"] = self.action
        out["task"] = self.task
        out.update(self.details)
        if self.changed is not None:
            out["changed"] = self.changed
        if self.message is not None:
            out["message"] = self.message
        out["stack"] = list(self.stack)
        out["why"] = list(self.why)
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Event:
        """The event of a line of ``events.jsonl`` (:meth:`as_json`)."""
        return cls(
            t=float(data["t"]),
            tick=int(data["tick"]),
            action=str(data["action"]),
            stack=tuple(data.get("stack") or ()),
            why=tuple(data.get("why") or ()),
            rule=data.get("rule"),
            rule_text=data.get("rule_text"),
            task=data.get("task"),
            changed=data.get("changed"),
            message=data.get("message"),
            details={k: v for k, v in data.items() if k not in _FIELDS},
        )
