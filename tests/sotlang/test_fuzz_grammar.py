"""Grammar-aware fuzzing of the parser, the checker, lint and fmt.

Missions are *derived from the grammar's own productions*: the BNF rules that lark compiles
from ``grammars/sotlang.lark`` (``parser().rules``), expanded at random under a depth budget,
with terminals drawn from the language's real vocabulary (task kinds, functions, parameters,
robot names, units) and from odd values. A new production is picked up without touching this
file; a new regex terminal makes :func:`terminal` fail until it gets a generator. On top of
the derivations: byte-level corruption (invalid UTF-8, NUL, BOM, CRLF).

Properties: ``lint_text`` never raises and never reports an internal error (E000); every
diagnostic's span is valid for the text (1-based line and column inside it, start ≤ end, the
line/column agree with the offset); ``fmt`` is idempotent and keeps the statements, the
comments and the diagnostics of every text that parses. A hang guard (a SIGALRM far above
any real lint time) turns an endless loop into a failure; timings are in
``benchmarks/bench_lint.py``, not here.

Run with atheris (coverage-guided, optional, not part of the default run)::

    python tests/sotlang/test_fuzz_grammar.py -atheris_runs=20000
    SOTLANG_FUZZ_ATHERIS=1 python -m pytest tests/sotlang/test_fuzz_grammar.py -k atheris
"""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from functools import cache

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import sotlang
from sotlang.grammar import parser
from sotlang.parser import parse
from sotlang.spans import LineIndex

Choose = Callable[[int], int]  # n -> an index in [0, n)

HANG_S = 60  # lint of these few-kB texts takes milliseconds; this only catches a hang
SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))


# --- the grammar, as lark compiled it -------------------------------------------------------


@cache
def productions() -> dict[str, list[tuple[str, ...]]]:
    """Nonterminal -> its alternatives (tuples of symbol names), in lark's BNF."""
    rules: dict[str, list[tuple[str, ...]]] = {}
    for r in parser().rules:
        rules.setdefault(r.origin.name, []).append(tuple(s.name for s in r.expansion))
    return rules


@cache
def literals() -> dict[str, str]:
    return {t.name: t.pattern.value for t in parser().terminals if t.pattern.type == "str"}


def _step(alternative: tuple[str, ...]) -> int:
    """How much an alternative nests: chains of one-symbol rules (expr -> or_test -> ... ->
    atom) cost nothing, so that the budget bounds real nesting, not the precedence ladder."""
    return 1 if len(alternative) > 1 else 0


@cache
def heights() -> dict[str, int]:
    """The smallest derivation height of each symbol (terminals 0), by fixed point."""
    rules = productions()
    h: dict[str, int] = {t.name: 0 for t in parser().terminals}
    changed = True
    while changed:
        changed = False
        for origin, alternatives in rules.items():
            for alt in alternatives:
                if all(s in h for s in alt):
                    value = _step(alt) + max((h[s] for s in alt), default=0)
                    if value < h.get(origin, 1 << 30):
                        h[origin] = value
                        changed = True
    return h


# --- terminals: the language's vocabulary and some odd values --------------------------------


@cache
def vocabulary() -> tuple[str, ...]:
    from runtime.colors import NAMED_COLORS
    from runtime.robots.profile import load_profile
    from sotlang import signatures as sig

    profile = load_profile("talos")
    registries = (
        sig.TASK_KINDS,
        sig.FUNCTIONS,
        sig.SHAPES,
        sig.MOTIONS,
        sig.PLANS,
        sig.CONSTRAINTS,
    )
    words = {name for reg in registries for name in reg}
    words |= {p.name for reg in registries for s in reg.values() for p in s.params}
    words |= {*profile.joint_groups, *profile.frames, *profile.grippers, *profile.cameras}
    words |= set(NAMED_COLORS)
    mission = ["fuzz", "talos", "ball", "cube", "path", "rest", "e_a", "e_b", "e_G", "e_3D"]
    odd = ["d_max", "wait", "x", "_", "a1", "robot2", "sphre", "e_thta", "Ball", "nop", "kg"]
    return tuple(sorted(words)) + tuple(mission) + tuple(odd)


NUMBERS = ("0", "1", "2", "0.5", ".5", "3.", "10", "200", "0.65", "1e-3", "2.5E+2", "1e999", "007")
UNITS = ("m", "cm", "mm", "rad", "deg", "s", "ms", "min", "Hz", "kHz", "/s", "cm/s", "m/s",
         "rad/s", "deg/s", "m/s/s", "sec", "meter", "Hz/s", "kg")  # fmt: skip
STRINGS = ('""', '"x"', '"ball not grasped"', r'"a \" quote"', '"λ ünïcode"', r'"tab\t"', '"#"')


def terminal(name: str, choose: Choose) -> str:
    if name in literals():
        return literals()[name]
    pools = {"NAME": vocabulary(), "NUMBER": NUMBERS, "UNIT": UNITS, "STRING": STRINGS}
    pool = pools[name]  # a KeyError here: a new regex terminal needs a generator
    if name == "NAME" and choose(8) == 0:
        return f"v{choose(100)}"  # a fresh name now and then
    return pool[choose(len(pool))]


# --- derivations ----------------------------------------------------------------------------


class Deriver:
    """Expands symbols at random (``choose``), keeping each derivation within ``budget``."""

    def __init__(self, choose: Choose, budget: int = 7) -> None:
        self.choose = choose
        self.budget = budget
        self.used: set[tuple[str, int]] = set()  # (nonterminal, alternative index)

    def tokens(self, symbol: str, depth: int = 0) -> list[str]:
        if symbol not in productions():
            return [terminal(symbol, self.choose)]
        alternatives = productions()[symbol]
        h = heights()
        height = {
            i: _step(a) + max((h[s] for s in a), default=0) for i, a in enumerate(alternatives)
        }
        fits = [i for i in height if depth + height[i] <= self.budget]
        if not fits:
            fits = [i for i in height if height[i] == min(height.values())]
        k = fits[self.choose(len(fits))]
        self.used.add((symbol, k))
        step = _step(alternatives[k])
        return [t for s in alternatives[k] for t in self.tokens(s, depth + step)]

    def statement(self) -> str:
        """One derived statement, tokens separated by blanks (newlines inside brackets)."""
        out, depth = [], 0
        for tok in self.tokens("statement"):
            if out:
                gap = (" ", " ", " ", "  ", "\t", "\n    ")[self.choose(6 if depth else 5)]
                out.append(gap)
            out.append(tok)
            depth += tok == "("
            depth -= tok == ")"
        return "".join(out)

    def mission(self, most: int = 8) -> str:
        lines = ["mission fuzz", "robot talos"] if self.choose(5) else []
        for _ in range(self.choose(most + 1)):
            if self.choose(6) == 0:
                lines.append(("", "# a comment", "   ")[self.choose(3)])
            note = ("", "", "  # note", "\t# tab")[self.choose(4)]
            lines.append(self.statement() + note)
        return "\n".join(lines) + ("\n", "", "\r\n")[self.choose(3)]


@st.composite
def derived_missions(draw: st.DrawFn) -> str:
    return Deriver(lambda n: draw(st.integers(0, n - 1))).mission()


@st.composite
def corrupted_bytes(draw: st.DrawFn) -> bytes:
    data = bytearray(draw(derived_missions()).encode("utf-8"))
    for _ in range(draw(st.integers(1, 4))):
        at = draw(st.integers(0, len(data)))
        junk = draw(
            st.one_of(
                st.sampled_from([b"\xff", b"\xc3", b"\xe2\x82", b"\x00", b"\xef\xbb\xbf", b"\r"]),
                st.binary(max_size=6),
            )
        )
        data[at:at] = junk
    return bytes(data)


# --- the properties -------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by the hang guard; a BaseException, so that lint's own guard cannot hide it."""


@contextlib.contextmanager
def hang_guard(seconds: int = HANG_S) -> Iterator[None]:
    def alarm(signum: int, frame: object) -> None:
        raise Hang(f"no result after {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def check_lint(text: str | bytes, model: bool = False) -> list[sotlang.Diagnostic]:
    with hang_guard():
        diags = sotlang.lint_text(text, "fuzz.sot", model=model)
    assert isinstance(diags, list)
    assert not [d for d in diags if d.code == "E000"], [str(d) for d in diags]
    decoded = text if isinstance(text, str) else text.decode("utf-8-sig", errors="replace")
    index = LineIndex(decoded, "fuzz.sot")
    for d in diags:
        s = d.span
        assert d.message and s.path == "fuzz.sot", d
        assert 1 <= s.line <= s.end_line <= index.line_count, d
        assert s.column >= 1 and s.end_column >= 1, d
        assert (s.line, s.column) <= (s.end_line, s.end_column), d
        assert 0 <= s.start <= s.end <= len(decoded), d
        if isinstance(text, str):
            assert index.position(s.start) == (s.line, s.column), d
            assert index.position(s.end) == (s.end_line, s.end_column), d
    return diags


@pytest.mark.slow
@SETTINGS
@given(derived_missions())
def test_lint_never_raises_on_derived_missions(text: str) -> None:
    check_lint(text)


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(derived_missions())
def test_model_aware_lint_never_raises_on_derived_missions(text: str) -> None:
    check_lint(text, model=True)


@pytest.mark.slow
@SETTINGS
@given(corrupted_bytes())
def test_lint_never_raises_on_corrupted_bytes(data: bytes) -> None:
    check_lint(data)


@settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.binary(max_size=2000))
def test_lint_never_raises_on_random_bytes(data: bytes) -> None:
    check_lint(data)


def _codes(text: str) -> list[str]:
    """The codes of a text's diagnostics (messages may cite line numbers, which fmt moves)."""
    return sorted(d.code for d in sotlang.lint_text(text, "f.sot"))


@pytest.mark.slow
@SETTINGS
@given(derived_missions())
def test_fmt_round_trips_everything_that_parses(text: str) -> None:
    parsed = parse(text, "f.sot")
    assume(not parsed.diagnostics)
    with hang_guard():
        out = sotlang.format_text(text, "f.sot")
    assert sotlang.format_text(out, "f.sot") == out
    again = parse(out, "f.sot")
    assert not again.diagnostics, [str(d) for d in again.diagnostics]
    assert again.module.statements == parsed.module.statements
    assert [c.text.rstrip() for c in again.module.comments] == [
        c.text.rstrip() for c in parsed.module.comments
    ]
    assert _codes(out) == _codes(text)


def test_derivations_cover_every_production_and_parse() -> None:
    """The generator speaks the grammar: all of it, and little else."""
    rng = random.Random(7)
    deriver = Deriver(rng.randrange)
    statements = [deriver.statement() for _ in range(3000)]
    every = {(o, i) for o, alts in productions().items() for i in range(len(alts))}
    assert every - deriver.used == set()
    rejected = []
    for s in statements:
        try:
            parser().parse(s)
        except Exception:
            rejected.append(s)
    # Only a keyword drawn as a name (e.g. a parameter called 'at' where 'at' is expected)
    # may make a derivation fail to lex as intended.
    assert len(rejected) <= 0.05 * len(statements), rejected[:5]


# --- atheris (optional) ---------------------------------------------------------------------


@pytest.mark.skipif(
    not os.environ.get("SOTLANG_FUZZ_ATHERIS"), reason="set SOTLANG_FUZZ_ATHERIS=1 to run"
)
def test_atheris_fuzzes_lint_without_a_crash() -> None:
    pytest.importorskip("atheris")
    runs = os.environ.get("SOTLANG_FUZZ_ATHERIS_RUNS", "3000")
    done = subprocess.run(
        [sys.executable, __file__, f"-atheris_runs={runs}"],
        capture_output=True,
        text=True,
        timeout=3600,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]


def _atheris_main() -> None:
    import atheris

    def one(data: bytes) -> None:
        fdp = atheris.FuzzedDataProvider(data)
        choose = lambda n: fdp.ConsumeIntInRange(0, n - 1) if n > 1 else 0  # noqa: E731
        text = Deriver(choose).mission()
        if fdp.ConsumeBool():  # and the rest of the input as raw bytes, after the derivation
            check_lint(text.encode("utf-8") + fdp.ConsumeBytes(fdp.remaining_bytes()))
        else:
            check_lint(text)

    Deriver(lambda n: 0).mission()  # load the grammar, the vocabulary and the checker first
    check_lint("mission m\n")
    atheris.instrument_all()  # then instrument everything loaded (sotlang, lark) for coverage
    atheris.Setup(sys.argv, one)
    atheris.Fuzz()


if __name__ == "__main__":
    _atheris_main()
