"""Mission rules: conditions, actions and the engine that decides which rules fire."""

from runtime.rules.actions import (
    Action,
    Close,
    Fail,
    Log,
    Open,
    Pop,
    PopBestOf,
    Push,
    SetGain,
    Succeed,
)
from runtime.rules.engine import Firing, Rule, RuleEngine
from runtime.rules.expr import FUNCTIONS, And, BinOp, Call, Compare, Const, Expr, Not, Or, RuleState

__all__ = [
    "FUNCTIONS",
    "Action",
    "And",
    "BinOp",
    "Call",
    "Close",
    "Compare",
    "Const",
    "Expr",
    "Fail",
    "Firing",
    "Log",
    "Not",
    "Open",
    "Or",
    "Pop",
    "PopBestOf",
    "Push",
    "Rule",
    "RuleEngine",
    "RuleState",
    "SetGain",
    "Succeed",
]
