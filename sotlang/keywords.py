"""The keywords of the language, by role (a test checks them against the grammar's terminals)."""

from __future__ import annotations

__all__ = ["ACTION_KEYWORDS", "KEYWORDS", "STATEMENT_KEYWORDS"]

#: Words that start a statement, in the order the formatter and the docs present them.
STATEMENT_KEYWORDS: tuple[str, ...] = (
    "mission",
    "robot",
    "control",
    "camera",
    "seed",
    "limit",
    "view",
    "const",
    "object",
    "motion",
    "plan",
    "task",
    "stack",
    "smooth",
    "avoid",
    "when",
    "phase",
    "on",
    "end",
)

#: Words that start an action of a rule.
ACTION_KEYWORDS: tuple[str, ...] = (
    "push",
    "pop",
    "close",
    "open",
    "set",
    "succeed",
    "fail",
    "log",
    "go",
)

#: Every keyword; none of them may be a declared name.
KEYWORDS: frozenset[str] = frozenset(
    (
        *STATEMENT_KEYWORDS,
        *ACTION_KEYWORDS,
        "at",
        "gain",
        "for",
        "after",
        "before",
        "best",
        "of",
        "and",
        "or",
        "not",
        "entry",
        "to",
        "since",
    )
)
