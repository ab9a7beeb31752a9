"""The stack of tasks: the stack value, the per-tick controller, continuity and pop-best-of."""

from runtime.stack.best_of import BestOf, pop_best_of
from runtime.stack.continuity import Switch, continuity_term
from runtime.stack.controller import ControllerConfig, StackController, TickResult
from runtime.stack.stack import Stack, StackEdit, StackError

__all__ = [
    "BestOf",
    "ControllerConfig",
    "Stack",
    "StackController",
    "StackEdit",
    "StackError",
    "Switch",
    "TickResult",
    "continuity_term",
    "pop_best_of",
]
