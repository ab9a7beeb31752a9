"""The grammar file and the one parser built from it.

``GRAMMAR_PATH`` is the only place that knows where the grammar lives: ``sotlang.lark`` in
the ``grammars`` package (shipped inside the wheel as package data), found through
``importlib.resources``. The LALR(1) parser is built once per process, on first use, with
positions on (``propagate_positions``), and parses one logical line from ``statement``.
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files
from importlib.resources.abc import Traversable

from lark import Lark, Token

from sotlang.keywords import KEYWORDS

__all__ = ["GRAMMAR_PATH", "grammar_text", "parser", "terminal_text"]

GRAMMAR_PATH: Traversable = files("grammars") / "sotlang.lark"


def grammar_text() -> str:
    return GRAMMAR_PATH.read_text(encoding="utf-8")


def _keyword_units(token: Token) -> Token:
    """A keyword lexed as a unit (``when x < 1 push e``: ``1 push``) is the keyword.

    No keyword is a unit, so retyping it lets the parser report the missing ``:`` at the
    keyword instead of at the end of the line.
    """
    if token.value in KEYWORDS:
        return Token.new_borrow_pos(token.value.upper(), token.value, token)
    return token


@cache
def parser() -> Lark:
    return Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        start="statement",
        propagate_positions=True,
        maybe_placeholders=True,
        lexer_callbacks={"UNIT": _keyword_units},
    )


@cache
def terminal_text() -> dict[str, str]:
    """Terminal name -> its literal text, for the terminals that are literals (``COLON``: ``:``)."""
    out = {}
    for t in parser().terminals:
        if t.pattern.type == "str":
            out[t.name] = t.pattern.value
    return out
