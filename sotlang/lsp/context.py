"""Where the cursor is in a statement being typed: the word under it, and what may come there.

Hover and completion run on the current text, which may be half a statement that does not
parse, so they cannot ask the parser. This module reads the tokens of the statement up to the
cursor (names, numbers, strings, brackets and operators, by the grammar's terminals) and says
what the place is: the start of a statement, the right-hand side of a declaration, an argument
of a call (which call, which positional index, which keywords are taken), a unit after a
number, a condition or the actions of a rule. It decides nothing about validity: what is wrong
is lint's to say, with its own parser.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from sotlang.keywords import STATEMENT_KEYWORDS
from sotlang.lsp.positions import LineMap

__all__ = ["Call", "Place", "place_at", "statement_start", "word_at"]

_TOKEN = re.compile(
    r"""(?P<comment>\#[^\n]*)
    |(?P<string>"(?:[^"\\\n]|\\.)*"?)
    |(?P<number>(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
    |(?P<name>[A-Za-z_][A-Za-z0-9_]*)
    |(?P<op><=|>=|==|!=|[()<>,:=+\-*/])
    |(?P<space>\s+)
    |(?P<other>.)""",
    re.VERBOSE | re.DOTALL,
)
_WORD = re.compile(r"[A-Za-z0-9_]")
_STATEMENT_WORDS = frozenset(STATEMENT_KEYWORDS)
_FIRST = re.compile(r"\s*([A-Za-z_]+)")
_LOOKBACK = 40  # physical lines a statement split inside brackets may span, at most


@dataclass(frozen=True)
class Token:
    kind: str  # number | name | op | string
    text: str


def tokens(text: str) -> list[Token]:
    out = []
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup or "other"
        if kind not in ("space", "comment"):
            out.append(Token(kind, m.group()))
    return out


def word_at(text: str, offset: int, chars: re.Pattern[str] = _WORD) -> tuple[int, int]:
    """The offsets of the name (or number, or unit atom) at or just before ``offset``: the
    run of ``chars`` around it."""
    start = end = offset
    while start > 0 and chars.match(text[start - 1]):
        start -= 1
    while end < len(text) and chars.match(text[end]):
        end += 1
    return start, end


def statement_start(lines: LineMap, line: int) -> int:
    """The offset where the statement holding ``line`` starts: this line, or for a statement
    continued inside brackets, the line above that starts it with a statement keyword."""
    here = lines.line_start(line)
    for k in range(line - 1, max(-1, line - _LOOKBACK), -1):
        m = _FIRST.match(lines.line_text(k))
        if m is None or m.group(1) not in _STATEMENT_WORDS:
            continue
        start = lines.line_start(k)
        depth = 0
        for t in tokens(lines.text[start:here]):
            depth += {"(": 1, ")": -1}.get(t.text, 0)
        return start if depth > 0 else here
    return here


@dataclass
class Call:
    """An open bracket: the call it belongs to (None for a tuple or a grouping bracket)."""

    name: str | None
    args: int = 0  # commas seen: the index of the argument being written
    positional: int = 0  # arguments written before it without a keyword
    keywords: set[str] = field(default_factory=set)
    keyword: str | None = None  # the keyword of the argument being written


@dataclass(frozen=True)
class Place:
    """What the cursor's place is, from the tokens before the word being typed."""

    statement: str | None  # the statement's keyword, None at its start
    tokens: tuple[Token, ...]
    calls: tuple[Call, ...]  # the brackets still open, outermost first
    after_number: bool  # a unit may come here
    in_actions: bool  # after the ':' of a rule or of 'on entry'

    @property
    def call(self) -> Call | None:
        return self.calls[-1] if self.calls else None

    @property
    def last(self) -> str:
        return self.tokens[-1].text if self.tokens else ""

    def before(self, n: int) -> str:
        return self.tokens[-n].text if len(self.tokens) >= n else ""


def place_at(text: str, start: int, word_start: int) -> Place:
    """The place of a word typed at ``word_start`` in the statement that starts at ``start``."""
    toks = tokens(text[start:word_start])
    calls: list[Call] = []
    closed_tuple = False
    in_actions = False
    for i, t in enumerate(toks):
        closed_tuple = False
        if t.text == "(":
            prev = toks[i - 1] if i else None
            name = prev.text if prev is not None and prev.kind == "name" else None
            calls.append(Call(name))
        elif t.text == ")" and calls:
            closed = calls.pop()
            closed_tuple = closed.name is None and closed.args > 0
        elif t.text == "," and calls:
            calls[-1].args += 1
            calls[-1].positional += calls[-1].keyword is None
            calls[-1].keyword = None
        elif t.text == ":" and calls and i and toks[i - 1].kind == "name":
            calls[-1].keyword = toks[i - 1].text
            calls[-1].keywords.add(toks[i - 1].text)
        elif t.text == ":" and not calls:
            in_actions = True
    statement = toks[0].text if toks and toks[0].kind == "name" else None
    last = toks[-1] if toks else None
    after_number = last is not None and (last.kind == "number" or closed_tuple)
    return Place(statement, tuple(toks), tuple(calls), after_number, in_actions)
