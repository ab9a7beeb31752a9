"""Apply the actions of the rules that fired on one tick (DESIGN.md §3.2).

Every rule has been evaluated on the same state before this runs; the actions are then applied
in file order: stack edits one after the other (each sees the previous edit's stack), gripper
commands, gains, log messages, and the outcome (the first ``succeed`` or ``fail`` wins). Each
action becomes one record of ``events.jsonl`` — one per task for a ``pop`` of several — with the
stack after the edit and the facts that made the rule fire.

Phases (DESIGN.md §3.4): the first ``go to`` of the tick is applied last — the phase is left,
the new one's stack replaces the stack (when it has one; the controller's continuity term
smooths the change as it does a push), its entry actions are applied in order, and its rules
start again from false. The record is one line with ``action: "phase"``, ``phase`` and
``from``. The mission's first phase is entered the same way at its first tick, before the
actions of the rules of that tick.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from runtime.engine.events import Event
from runtime.port.records import GripperCommand
from runtime.rules.actions import (
    Action,
    Close,
    Fail,
    GoTo,
    Log,
    Open,
    Pop,
    PopBestOf,
    Push,
    SetGain,
    Succeed,
)
from runtime.rules.engine import Firing, Rule
from runtime.rules.expr import Const
from runtime.stack.best_of import BestOf
from runtime.stack.stack import Stack

if TYPE_CHECKING:
    from runtime.engine.plan import PhasePlan

__all__ = ["Outcome", "RuleContext", "RuleEffects", "apply_firings"]


@dataclass(frozen=True)
class Outcome:
    """How a mission ended: ``success``, ``failure``, ``error`` or ``interrupted``, and why."""

    status: Literal["success", "failure", "error", "interrupted"]
    reason: str


@dataclass
class RuleEffects:
    """What the firings of one tick changed."""

    stack: Stack
    grippers: dict[str, GripperCommand] = field(default_factory=dict)
    outcome: Outcome | None = None
    events: list[Event] = field(default_factory=list)
    key_frame: bool = False  # a stack or gripper change worth a key image
    go_to: tuple[str, Firing] | None = None  # the tick's first `go to` and its rule
    phase: str | None = None  # the phase entered on this tick, if one was


@dataclass(frozen=True)
class RuleContext:
    """What the actions of one tick's rules read and change, and nothing else of the run: the
    time, the stack they start from, the phases, the grippers' commands, and the few
    operations on the rest of the controller an action asks for. The engine makes one per tick;
    a test can make one by hand."""

    t: float  # s
    tick: int
    stack: Stack  # the stack the tick's edits start from
    phase: str | None  # the phase the mission is in (None: none yet, or a mission without)
    phases: Mapping[str, PhasePlan]
    # gripper -> its last command, changed in place (the grasp detector reads the same mapping)
    gripper_commands: MutableMapping[str, GripperCommand]
    # (gripper, command, t): a changed command, for since(close G) and since(open G)
    commanded: Callable[[str, GripperCommand, float], None]
    set_gain: Callable[[str, float], None]  # (task, 1/s)
    enter_rules: Callable[[str], None]  # a phase entered: its rules start again from false
    # the choice of a `pop best of` on this tick's solve of the stack as the edits left it
    best_of: Callable[[PopBestOf, Stack], BestOf]


@dataclass
class _Context:
    rules: RuleContext
    firing: Firing
    effects: RuleEffects

    def record(self, action: str, task: str | None, changed: bool, message: str = "") -> None:
        r = self.rules
        self.effects.events.append(
            Event(
                r.t,
                r.tick,
                action,
                self.effects.stack.tasks,
                tuple(self.firing.why),
                rule=self.firing.rule.line,
                rule_text=self.firing.rule.text,
                task=task,
                changed=changed,
                message=message,
            )
        )
        if changed and action in _KEY_ACTIONS:
            self.effects.key_frame = True


_KEY_ACTIONS = {"push", "pop", "pop best of", "close", "open"}


def _push(a: Push, c: _Context) -> None:
    edit = c.effects.stack.push(a.task, after=a.after, before=a.before)
    c.effects.stack = edit.stack
    c.record("push", a.task, edit.changed, edit.message)


def _pop(a: Pop, c: _Context) -> None:
    for task in a.tasks:
        edit = c.effects.stack.pop(task)
        c.effects.stack = edit.stack
        c.record("pop", task, edit.changed, edit.message)


def _pop_best_of(a: PopBestOf, c: _Context) -> None:
    """Choose on this tick's solve of the stack as it is now (the edits of this tick so far
    included): :attr:`RuleContext.best_of`."""
    best = c.rules.best_of(a, c.effects.stack)
    scores = ", ".join(f"{n} {s:+.3g} rad/s" for n, s in best.scores.items())
    if best.task is None:
        facts = (
            f" (scores toward the limit of {', '.join(best.joints)}: {scores})" if scores else ""
        )
        c.record("pop best of", None, False, f"pop best of: {best.reason}{facts}; nothing popped")
        return
    edit = c.effects.stack.pop(best.task)
    c.effects.stack = edit.stack
    c.record("pop best of", best.task, edit.changed, f"scores toward the limit: {scores}")


def _go_to(a: GoTo, c: _Context) -> None:
    if c.effects.go_to is None:
        c.effects.go_to = (a.phase, c.firing)
        return
    first = c.effects.go_to[0]
    c.record("go to", None, False, f"go to {a.phase}: this tick already goes to {first}")


def _close(a: Close, c: _Context) -> None:
    _command(a.gripper, "close", c)


def _open(a: Open, c: _Context) -> None:
    _command(a.gripper, "open", c)


def _command(gripper: str, command: GripperCommand, c: _Context) -> None:
    """A gripper command; repeating the gripper's last one is recorded as no change (no key
    frame), as a push of a task already in the stack is."""
    commands = c.rules.gripper_commands
    changed = commands.get(gripper) != command
    commands[gripper] = command
    c.effects.grippers[gripper] = command
    if changed:
        c.rules.commanded(gripper, command, c.rules.t)
    done = "closed" if command == "close" else "open"
    note = "" if changed else f": already {done}, no change"
    c.record(command, None, changed, f"{command} {gripper}{note}")


def _set_gain(a: SetGain, c: _Context) -> None:
    c.rules.set_gain(a.task, a.gain)
    c.record("set gain", a.task, True, a.text())


def _succeed(a: Succeed, c: _Context) -> None:
    first = c.effects.outcome is None
    if first:
        c.effects.outcome = Outcome("success", f"rule at line {c.firing.rule.line} succeeded")
    c.record("succeed", None, first, "" if first else _ENDED.format(c.effects.outcome))


def _fail(a: Fail, c: _Context) -> None:
    first = c.effects.outcome is None
    if first:
        c.effects.outcome = Outcome("failure", a.reason)
    c.record("fail", None, first, a.reason if first else _ENDED.format(c.effects.outcome))


_ENDED = "the mission already ended on this tick ({0.status}: {0.reason}); no change"


def _log(a: Log, c: _Context) -> None:
    c.record("log", None, False, a.message)


_APPLY: dict[type, Callable[[Any, _Context], None]] = {
    Push: _push,
    Pop: _pop,
    PopBestOf: _pop_best_of,
    Close: _close,
    Open: _open,
    SetGain: _set_gain,
    Succeed: _succeed,
    Fail: _fail,
    Log: _log,
    GoTo: _go_to,
}


def apply_firings(
    rules: RuleContext, firings: Sequence[Firing], starting: PhasePlan | None = None
) -> RuleEffects:
    """Apply every action of ``firings`` in order, then the first ``go to``; the stack starts
    from ``rules.stack``. ``starting``: the mission's first phase, entered first (its first
    tick)."""
    effects = RuleEffects(rules.stack)
    if starting is not None:
        rule = Rule(Const(True), (), line=starting.line, text=f"phase {starting.name}")
        start = Firing(rule, ("the mission starts",))
        _enter(starting, None, _Context(rules, start, effects), first=True)
    for firing in firings:
        context = _Context(rules, firing, effects)
        for action in firing.rule.actions:
            _apply(action, context)
    if effects.go_to is not None:
        name, firing = effects.go_to
        context = _Context(rules, firing, effects)
        if effects.outcome is not None:  # the mission ends with this tick: no phase after it
            context.record("go to", None, False, f"go to {name}: {_ENDED.format(effects.outcome)}")
        else:
            _enter(rules.phases[name], rules.phase, context)
    return effects


def _enter(phase: PhasePlan, left: str | None, c: _Context, first: bool = False) -> None:
    """Enter ``phase`` (leaving ``left``): its stack, the record, its entry actions, its rules
    reset (but for the ``first`` phase, whose rules have just run their first tick)."""
    if phase.stack is not None:
        c.effects.stack = Stack.of(phase.stack)
    r = c.rules
    c.effects.events.append(
        Event(
            r.t,
            r.tick,
            "phase",
            c.effects.stack.tasks,
            tuple(c.firing.why),
            rule=c.firing.rule.line,
            rule_text=c.firing.rule.text,
            changed=True,
            message=f"enter phase {phase.name}"
            + (f" from {left}" if left is not None else "")
            + (f": stack {c.effects.stack}" if phase.stack is not None else ""),
            details={"phase": phase.name, "from": left},
        )
    )
    c.effects.key_frame = True
    c.effects.phase = phase.name
    if not first:
        r.enter_rules(phase.name)
    if phase.entry:
        entry = Firing(
            Rule(
                Const(True), phase.entry, line=phase.line, text=phase.entry_text, phase=phase.name
            ),
            (f"entering phase {phase.name}",),
        )
        context = _Context(r, entry, c.effects)
        for action in phase.entry:
            _apply(action, context)


def _apply(action: Action, context: _Context) -> None:
    _APPLY[type(action)](action, context)
