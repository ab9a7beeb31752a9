"""Syntax errors phrased for people.

lark reports *what* it could not accept (a token) and, through its interactive parser, the
exact set of terminals it would have accepted there. The phrasebook below turns that, the
statement being parsed and the bracket depth, into a sentence such as "expected ':' after
the condition of this rule, found 'push'". Ordered checks, first match wins; the fallback
lists what was expected in words.
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from sotlang import codes
from sotlang.codes import Code
from sotlang.grammar import terminal_text
from sotlang.keywords import ACTION_KEYWORDS, KEYWORDS, STATEMENT_KEYWORDS

__all__ = ["SyntaxProblem", "describe_character", "explain"]

_WORDS = {"NAME": "a name", "NUMBER": "a number", "UNIT": "a unit", "STRING": "a string"}
_WORDS["$END"] = "the end of the line"
_COMPARISONS = {"LESSTHAN", "MORETHAN", "LE", "GE", "EQ", "NE"}
_VALUE_START = {"NAME", "NUMBER", "LPAR", "MINUS"}
_ACTIONS = {k.upper() for k in ACTION_KEYWORDS}
_DECLARATIONS = {"const", "object", "motion", "plan", "task"}
_ACTION_LIST = "push, pop, close, open, set gain, succeed, fail or log"
_STATEMENT_LIST = ", ".join(STATEMENT_KEYWORDS)
_SCAN = re.compile(r'"(?:[^"\\\n]|\\.)*"?|#[^\n]*|[()]')


@dataclass(frozen=True)
class SyntaxProblem:
    code: Code
    offset: int  # relative to the logical line
    length: int
    message: str
    help: str | None = None


@dataclass(frozen=True)
class _Context:
    keyword: str | None  # the statement's first word, if it is a statement keyword
    found: str  # the offending token, in words
    kind: str  # its terminal name
    value: str
    accepts: frozenset[str]
    depth: int  # brackets open before the token
    first: bool  # the token starts the statement
    after_colon: bool  # in a rule, the token comes after the ':'
    after_bracket: bool  # the token follows a ')'
    previous: str  # the word or symbol just before the token
    in_since: bool = False  # the innermost bracket open before the token is ``since(``


def _word(terminal: str) -> str:
    if terminal in _WORDS:
        return _WORDS[terminal]
    return f"'{terminal_text().get(terminal, terminal.lower())}'"


def _did_you_mean(value: str, choices: tuple[str, ...] | frozenset[str]) -> str | None:
    match = difflib.get_close_matches(value, sorted(choices), n=1, cutoff=0.6)
    return f"did you mean '{match[0]}'?" if match else None


Phrase = Callable[[_Context], tuple[Code, str, str | None] | None]


def _first_word(c: _Context) -> tuple[Code, str, str | None] | None:
    if not c.first:
        return None
    hint = _did_you_mean(c.value, STATEMENT_KEYWORDS) if c.kind in {"NAME", "UNIT"} else None
    return codes.SYNTAX, f"expected a statement ({_STATEMENT_LIST}), found {c.found}", hint


def _chained(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.kind in _COMPARISONS and not (c.accepts & _COMPARISONS):
        return codes.CHAINED, "comparisons do not chain", "write 'a < x and x < b'"
    return None


def _single_equals(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.kind == "EQUAL" and "EQ" in c.accepts:
        return codes.SYNTAX, "'=' is not a comparison", "to compare, use '=='"
    return None


def _since_event(c: _Context) -> tuple[Code, str, str | None] | None:
    """Inside ``since(...)``: say what an event is, not which tokens the grammar wants."""
    if not c.in_since:
        return None
    return (
        codes.SYNTAX,
        f"since(...) takes an event, found {c.found}",
        "an event is 'push T', 'pop T', 'close G', 'open G' (an action), or a condition "
        "such as 'holding(right_gripper, ball)' (the time since it became true)",
    )


def _inside_since(text: str, offset: int) -> bool:
    """Whether the innermost bracket open before ``offset`` is the one of ``since(``."""
    depth = 0
    for i in range(offset - 1, -1, -1):
        ch = text[i]
        if ch == ")":
            depth += 1
        elif ch == "(":
            if depth == 0:
                before = text[:i].rstrip()
                return before.endswith("since") and not (
                    len(before) > 5 and (before[-6].isalnum() or before[-6] == "_")
                )
            depth -= 1
    return False


def _in_brackets(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.depth == 0:
        return None
    if {"COMMA", "RPAR"} <= c.accepts:
        return (
            codes.SYNTAX,
            f"expected ',' or ')' after this argument, found {c.found}",
            "separate arguments with ','" if c.kind in {"NAME", "UNIT", "NUMBER"} else None,
        )
    if c.accepts >= _VALUE_START:
        return codes.SYNTAX, f"expected a value, found {c.found}", None
    return None


def _rule(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.keyword != "when":
        return None
    if "COLON" in c.accepts and not c.after_colon:
        return codes.SYNTAX, f"expected ':' after the condition of this rule, found {c.found}", None
    if c.accepts & _ACTIONS and not c.accepts - _ACTIONS:
        hint = _did_you_mean(c.value, ACTION_KEYWORDS) if c.kind in {"NAME", "UNIT"} else None
        return codes.SYNTAX, f"expected an action ({_ACTION_LIST}), found {c.found}", hint
    if c.accepts == {"STRING"}:
        return codes.SYNTAX, f"expected a message in double quotes, found {c.found}", None
    return None


def _declaration(c: _Context) -> tuple[Code, str, str | None] | None:
    kw = c.keyword
    if kw not in _DECLARATIONS and kw not in {"robot", "mission", "stack", "camera"}:
        return None
    if c.accepts == {"NAME"} and c.value in KEYWORDS:
        return codes.SYNTAX, f"'{c.value}' is a keyword and cannot be a name", None
    if "EQUAL" in c.accepts and kw in _DECLARATIONS:
        return (
            codes.SYNTAX,
            f"expected '=' after the name in this '{kw}' statement, found {c.found}",
            None,
        )
    if c.accepts == {"LPAR"}:
        return (
            codes.SYNTAX,
            f"expected '(' and the arguments, found {c.found}",
            f"a '{kw}' is declared as '{kw} NAME = KIND(arguments)'",
        )
    if kw == "task" and c.accepts == {"GAIN", "$END"}:
        hint = "write the gain as 'gain 3 /s'"
        return codes.SYNTAX, f"expected 'gain' or the end of the line, found {c.found}", hint
    if kw == "stack" and "MORETHAN" in c.accepts:
        hint = "write 'stack a > b > c', highest priority first"
        return codes.SYNTAX, f"expected '>' between the tasks of the stack, found {c.found}", hint
    if kw == "camera" and "AT" in c.accepts:
        hint = "write 'camera left, right at 30 Hz'"
        return codes.SYNTAX, f"expected ',' or 'at' after the camera name, found {c.found}", hint
    return None


def _what_follows(c: _Context) -> tuple[Code, str, str | None] | None:
    """A name, a value or one keyword is expected after the previous word."""
    after = f" after '{c.previous}'" if c.previous else ""
    if c.accepts == {"NAME"}:
        if c.value in KEYWORDS:
            return codes.SYNTAX, f"'{c.value}' is a keyword and cannot be a name", None
        return codes.SYNTAX, f"expected a name{after}, found {c.found}", None
    if c.accepts >= _VALUE_START:
        what = "a condition" if c.previous in {"when", "and", "or", "not"} else "a value"
        return codes.SYNTAX, f"expected {what}{after}, found {c.found}", None
    if len(c.accepts) == 1 and next(iter(c.accepts)) in terminal_text():
        return (
            codes.SYNTAX,
            f"expected {_word(next(iter(c.accepts)))}{after}, found {c.found}",
            None,
        )
    return None


def _end(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.accepts == {"$END"}:
        what = f"the '{c.keyword}' statement" if c.keyword else "the statement"
        return codes.SYNTAX, f"unexpected {c.found} after the end of {what}", None
    return None


def _unit_after_bracket(c: _Context) -> tuple[Code, str, str | None] | None:
    if c.kind == "UNIT" and "UNIT" not in c.accepts and c.after_bracket:
        return (
            codes.SYNTAX,
            f"a unit cannot follow a bracketed expression, found {c.found}",
            "a unit goes after a number or a tuple: '0.5 m', '(x, y) m'; "
            "or multiply: '(a + b) * 1 m'",
        )
    return None


_PHRASEBOOK: tuple[Phrase, ...] = (
    _first_word,
    _unit_after_bracket,
    _chained,
    _single_equals,
    _since_event,
    _in_brackets,
    _rule,
    _declaration,
    _what_follows,
    _end,
)


def _bracket_depth(text: str, offset: int) -> tuple[int, bool]:
    """Brackets open before ``offset``, and whether a top-level ':' comes before it."""
    depth, colon = 0, False
    last = 0
    for m in _SCAN.finditer(text, 0, offset):
        colon = colon or (depth == 0 and ":" in text[last : m.start()])
        last = m.end()
        tok = m.group()
        if tok == "(":
            depth += 1
        elif tok == ")":
            depth = max(depth - 1, 0)
    colon = colon or (depth == 0 and ":" in text[last:offset])
    return depth, colon


def _previous(text: str, offset: int) -> str:
    """The word or symbol just before ``offset``, found backwards in linear time.

    (A regular expression anchored at the end, ``(\\w+|[^\\w\\s])\\s*$``, is tried at every
    start position and backtracks over each long word: quadratic on a line like
    ``when fxxx…x(1) 2``, 100 s at 80 kB.)"""
    end = len(text[:offset].rstrip())
    if end == 0:
        return ""
    if not _is_word(text[end - 1]):
        return text[end - 1]
    start = end - 1
    while start > 0 and _is_word(text[start - 1]):
        start -= 1
    return text[start:end]


def _is_word(ch: str) -> bool:
    return ch.isalnum() or ch == "_"


def _after_grouping_bracket(text: str, offset: int) -> bool:
    """True when the token follows the ')' of a bracketed expression (not of a call)."""
    before = text[:offset].rstrip()
    if not before.endswith(")"):
        return False
    depth = 0
    for i in range(len(before) - 1, -1, -1):
        depth += {")": 1, "(": -1}.get(before[i], 0)
        if depth == 0:
            head = before[:i].rstrip()
            return not head or not (head[-1].isalnum() or head[-1] == "_")
    return False


def describe_character(ch: str) -> str:
    """``'é' (U+00E9 LATIN SMALL LETTER E WITH ACUTE)``: visible even when ``ch`` is not."""
    name = unicodedata.name(ch, "") or (
        "a control character" if unicodedata.category(ch) == "Cc" else ""
    )
    shown = f"'{ch}' " if ch.isprintable() and not ch.isspace() else ""
    return f"{shown}(U+{ord(ch):04X}{' ' + name if name else ''})"


def _digits(text: str, pos: int) -> SyntaxProblem:
    """E108 for a number written with some non-ASCII decimal digits, given back in ASCII."""

    def numeric(i: int) -> bool:
        return 0 <= i < len(text) and (text[i] == "." or unicodedata.category(text[i]) == "Nd")

    start, end = pos, pos
    while numeric(start - 1):
        start -= 1
    while numeric(end):
        end += 1
    ascii_form = "".join(c if c == "." else str(unicodedata.digit(c)) for c in text[start:end])
    return SyntaxProblem(
        codes.NOT_ASCII_DIGIT,
        start,
        end - start,
        f"{describe_character(text[pos])} is not an ASCII digit",
        f"write ASCII digits 0-9: '{ascii_form}'",
    )


_CHARACTER_HELP = {
    "'": "strings use double quotes",
    ";": "a statement ends at the end of its line; remove the ';'",
    "[": "tuples use parentheses: (x, y, z) m",
    "]": "tuples use parentheses: (x, y, z) m",
    "{": "the language has no braces",
    "°": "write angles with a unit: '30 deg'",
}


def _character(exc: UnexpectedCharacters, text: str) -> SyntaxProblem:
    pos = exc.pos_in_stream or 0
    ch = text[pos] if pos < len(text) else "?"
    if not ch.isascii() and unicodedata.category(ch) == "Nd":
        return _digits(text, pos)
    hint = _CHARACTER_HELP.get(ch)
    if hint is None and ch.isalpha():
        hint = "names use ASCII letters, digits and '_'"
    elif hint is None and ch.isspace():
        hint = "use an ordinary space"
    elif hint is None and not ch.isprintable():
        hint = "remove this invisible character"
    plain = ch.isascii() and ch.isprintable()
    message = f"unexpected character {repr(ch) if plain else describe_character(ch)}"
    return SyntaxProblem(codes.BAD_CHARACTER, pos, 1, message, hint)


def explain(exc: UnexpectedInput, text: str) -> SyntaxProblem:
    """The problem lark found in the logical line ``text``, in words."""
    if isinstance(exc, UnexpectedCharacters):
        return _character(exc, text)
    token = getattr(exc, "token", None)
    kind = getattr(token, "type", "$END")
    value = str(token) if token is not None else ""
    if kind == "$END" or token is None:
        offset, length = len(text.rstrip()), 0
    else:
        offset, length = token.start_pos or 0, len(value)
    accepts: frozenset[str] = frozenset()
    if isinstance(exc, UnexpectedToken) and exc.interactive_parser is not None:
        accepts = frozenset(exc.interactive_parser.accepts())
    elif getattr(exc, "expected", None):
        accepts = frozenset(getattr(exc, "expected", ()))
    depth, after_colon = _bracket_depth(text, offset)
    word = text.split(None, 1)[0] if text.split() else ""
    found = (
        "the end of the line"
        if kind == "$END"
        else ("a string" if kind == "STRING" else f"'{value}'")
    )
    context = _Context(
        keyword=word if word in STATEMENT_KEYWORDS else None,
        found=found,
        kind=kind,
        value=value,
        accepts=accepts,
        depth=depth,
        first=offset == 0,
        after_colon=after_colon,
        after_bracket=_after_grouping_bracket(text, offset),
        previous=_previous(text, offset),
        in_since=_inside_since(text, offset),
    )
    for phrase in _PHRASEBOOK:
        said = phrase(context)
        if said is not None:
            code, message, hint = said
            return SyntaxProblem(code, offset, length, message, hint)
    listed = sorted({_word(t) for t in accepts})
    expected = (
        f"; expected {', '.join(listed[:-1])} or {listed[-1]}"
        if len(listed) > 1
        else (f"; expected {listed[0]}" if listed else "")
    )
    return SyntaxProblem(codes.SYNTAX, offset, length, f"unexpected {found}{expected}")
