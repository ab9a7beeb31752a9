"""Text from a mission made safe to print on a terminal.

A mission's strings (``fail "..."``, ``log "..."``) are the user's data, and a mission may come
from anyone (DESIGN.md §3.2: linting and running an untrusted file is safe). Printed as they are,
their control characters drive the terminal: ``fail "\\x1b[2J\\x1b[Hmission SUCCESS"`` (an ESC
byte in the file) clears the screen and fakes a success in the final paragraph. Every place
that prints a mission's string to a terminal passes it through :func:`printable`, which writes
each control character as a visible escape (``\\x1b``); the JSON files keep the true string.
"""

from __future__ import annotations

import unicodedata

__all__ = ["printable"]

# Not control characters by category (Cf, Zl, Zp), but they reorder or break the text a
# terminal shows: bidirectional overrides and isolates, and the Unicode line separators.
_REORDERING = frozenset("\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")
_BREAKING = frozenset("\u2028\u2029\x85")


def printable(text: object) -> str:
    """``str(text)`` with every control character (C0, DEL, C1), bidirectional control and line
    separator written as a Python-style escape (``\\x1b``, ``\\n``, ``\\u202e``)."""
    s = str(text)
    if s.isprintable():  # the common case: nothing to escape (spaces are printable)
        return s
    return "".join(_escape(c) if _unsafe(c) else c for c in s)


def _unsafe(c: str) -> bool:
    return unicodedata.category(c) == "Cc" or c in _REORDERING or c in _BREAKING


def _escape(c: str) -> str:
    named = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(c)
    if named:
        return named
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"
