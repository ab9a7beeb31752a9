"""The grammar file and the one parser built from it.

``GRAMMAR_PATH`` is the only place that knows where the grammar lives: ``sotlang.lark`` in
the ``grammars`` package (shipped inside the wheel as package data), found through
``importlib.resources``. The LALR(1) parser is built once per process, on first use, with
positions on (``propagate_positions``), and parses one logical line from ``statement``.

Building the LALR tables takes about a tenth of a second, which would be most of a cold
``sotlang lint``; lark stores them in a per-user cache file (``$XDG_CACHE_HOME/sotlang`` or
``~/.cache/sotlang``, a directory only the user can write, since lark's cache is a pickle),
keyed by the grammar, the options and the versions of lark and Python. ``SOTLANG_NO_CACHE=1``
turns it off; when the directory cannot be written the parser is simply built each time.
"""

from __future__ import annotations

import hashlib
import os
from functools import cache
from importlib.resources import files
from importlib.resources.abc import Traversable
from pathlib import Path

from lark import Lark, Token

from sotlang.keywords import KEYWORDS

__all__ = ["GRAMMAR_PATH", "cache_file", "grammar_text", "parser", "terminal_text"]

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


def cache_file(text: str) -> str | bool:
    """The cache file for this grammar text, or False when caching is off or impossible."""
    if os.environ.get("SOTLANG_NO_CACHE"):
        return False
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    folder = Path(base) / "sotlang"
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        if folder.stat().st_uid != os.getuid() or not os.access(folder, os.W_OK):
            return False
    except (OSError, AttributeError):  # no home, read-only, or no getuid (Windows)
        return False
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
    return str(folder / f"grammar-{digest}.lark-cache")


@cache
def parser() -> Lark:
    text = grammar_text()
    return Lark(
        text,
        cache=cache_file(text),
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
