"""The stack of tasks as a value (DESIGN §3.2): names, highest priority first.

Every edit returns a :class:`StackEdit`: the new stack, whether it changed, and a sentence the
engine writes to the events log. Pushing a task already in the stack, or popping one that is not
there, is a no-op that says so. ``push(x)`` puts x at the lowest priority; ``push(x, after=y)``
just below y; ``push(x, before=y)`` just above y; when the anchor y is not in the stack, x goes
to the lowest priority and the message says why.

The bookkeeping of the continuity term (τ and the velocities at each change) is kept by the
controller that solves the stack (:mod:`runtime.stack.controller`), which sees every change.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from runtime.errors import RuntimeFault

__all__ = ["Stack", "StackEdit", "StackError"]


class StackError(RuntimeFault):
    """A malformed stack edit (both ``after`` and ``before``, a duplicate name, ...)."""


@dataclass(frozen=True)
class StackEdit:
    """The result of one edit: the stack after it, whether it changed, and what happened."""

    stack: Stack
    changed: bool
    message: str


@dataclass(frozen=True)
class Stack:
    """Task names from the highest priority (the paper's bottom of the stack) to the lowest."""

    tasks: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        seen: set[str] = set()
        for name in self.tasks:
            if name in seen:
                raise StackError(f"task {name!r} appears twice in the stack {self._text()}")
            seen.add(name)

    @classmethod
    def of(cls, names: Iterable[str]) -> Stack:
        return cls(tuple(names))

    def __iter__(self) -> Iterator[str]:
        return iter(self.tasks)

    def __len__(self) -> int:
        return len(self.tasks)

    def __contains__(self, name: object) -> bool:
        return name in self.tasks

    def level(self, name: str) -> int:
        """Priority index of a task (0 = highest); StackError if absent."""
        try:
            return self.tasks.index(name)
        except ValueError:
            raise StackError(f"task {name!r} is not in the stack {self._text()}") from None

    def push(self, name: str, *, after: str | None = None, before: str | None = None) -> StackEdit:
        """Add ``name`` at the lowest priority, or just below ``after`` / just above ``before``."""
        if after is not None and before is not None:
            raise StackError(f"push {name}: give `after` or `before`, not both")
        if name in self.tasks:
            return StackEdit(self, False, f"push {name}: already in the stack, no change")
        anchor = after if after is not None else before
        where = "after" if after is not None else "before"
        if anchor is None:
            new = (*self.tasks, name)
            note = "at the lowest priority"
        elif anchor not in self.tasks:
            new = (*self.tasks, name)
            note = f"at the lowest priority ({anchor} is not in the stack)"
        else:
            i = self.tasks.index(anchor) + (1 if where == "after" else 0)
            new = (*self.tasks[:i], name, *self.tasks[i:])
            note = f"{where} {anchor}"
        stack = Stack(new)
        return StackEdit(stack, True, f"push {name} {note}: {stack._text()}")

    def pop(self, name: str) -> StackEdit:
        """Remove ``name``; a no-op (that says so) if it is not in the stack."""
        if name not in self.tasks:
            return StackEdit(self, False, f"pop {name}: not in the stack, no change")
        stack = Stack(tuple(t for t in self.tasks if t != name))
        return StackEdit(stack, True, f"pop {name}: {stack._text()}")

    def _text(self) -> str:
        return " > ".join(self.tasks) if self.tasks else "(empty)"

    def __str__(self) -> str:
        return self._text()
