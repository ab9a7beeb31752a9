"""``--set NAME=VALUE``: replacing a constant's value, or an object's start, with units checked.

The value is written in the language (``0.7 m``, ``70 cm``, ``0.9 * 0.8 m``) and parsed as the
statement ``const NAME = VALUE`` of a pseudo-file named ``--set NAME``, so that its errors are
ordinary diagnostics with a caret under the value. It must have the dimension (and tuple
size) of the constant it replaces; it may use the constants declared before that one.

``OBJECT.at`` (``--set ball.at=(1.4,-0.3,1)m``) sets where an object starts, as a sweep's
``--vary ball.at`` does for each of its runs: a tuple of three lengths, the constants declared
before the object at hand. It is what re-runs one run of a sweep (``sweep.json``'s ``command``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING

from sotlang import ast, codes
from sotlang.diagnostics import Diagnostic
from sotlang.parser import parse
from sotlang.spans import SourceSpan
from sotlang.units import format_quantity

if TYPE_CHECKING:
    from sotlang.expressions import Typed
    from sotlang.state import CheckState

__all__ = [
    "OBJECT_ATTRIBUTES",
    "apply_override",
    "apply_position_override",
    "parse_overrides",
    "split_assignment",
]

OBJECT_ATTRIBUTES = ("at",)  # what ``--set OBJECT.ATTR`` may set


def split_assignment(text: str) -> tuple[str, str]:
    """``'d_max=0.7m'`` -> ``('d_max', '0.7m')``; raises ValueError without an ``=``."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise ValueError(f"expected NAME=VALUE (e.g. d_max=0.7m), got {text!r}")
    return name.strip(), value.strip()


def parse_overrides(
    overrides: Mapping[str, str], diags: list[Diagnostic]
) -> dict[str, tuple[ast.ConstStmt, str]]:
    out = {}
    for name, value in overrides.items():
        text = f"const {name} = {value}"
        path = f"--set {name}"
        # ``ball.at`` is parsed as the name ``ball_at`` (same columns), shown as written
        result = parse(f"const {name.replace('.', '_')} = {value}", path)
        found = list(result.diagnostics)
        stmts = result.module.statements
        if not found and (len(stmts) != 1 or not isinstance(stmts[0], ast.ConstStmt)):
            found = [
                codes.SYNTAX(
                    SourceSpan.point(path), f"--set {name}: expected one value, got {value!r}"
                )
            ]
        if found:
            diags.extend(replace(d, source_line=text) for d in found)
        elif isinstance(stmts[0], ast.ConstStmt):
            out[name] = (stmts[0], text)
    return out


def _check_value(st: CheckState, override: tuple[ast.ConstStmt, str]) -> Typed | None:
    """The override's value checked, its diagnostics showing the ``--set`` as written."""
    stmt, text = override
    before = len(st.diags)
    t = st.exprs.check(stmt.value)
    for i in range(before, len(st.diags)):
        st.diags[i] = replace(st.diags[i], source_line=text)
    return t


def _wrong(st: CheckState, override: tuple[ast.ConstStmt, str], message: str) -> None:
    stmt, text = override
    st.diags.append(codes.DIMENSION(stmt.value.span, message, source_line=text))


def apply_override(
    st: CheckState, name: str, override: tuple[ast.ConstStmt, str], declared: Typed
) -> float | tuple[float, ...] | None:
    """The override's SI value if it checks against the declared constant, else None."""
    t = _check_value(st, override)
    if t is None:
        return None
    if t.dim != declared.dim or t.size != declared.size or not t.constant:
        shown = format_quantity(declared.value, declared.dim) if declared.dim else "?"  # type: ignore[arg-type]
        _wrong(
            st,
            override,
            f"--set {name}: expected {declared.describe()} like the declared {shown}, "
            f"found {t.describe()}",
        )
        return None
    if isinstance(t.value, float | tuple):
        return t.value
    return None


def apply_position_override(
    st: CheckState, name: str, override: tuple[ast.ConstStmt, str]
) -> tuple[float, ...] | None:
    """The SI start (x, y, z) m of ``--set OBJECT.at=VALUE`` if it checks, else None."""
    from sotlang.units import LENGTH

    t = _check_value(st, override)
    if t is None:
        return None
    if t.dim != LENGTH or t.size != 3 or not t.constant or not isinstance(t.value, tuple):
        _wrong(
            st,
            override,
            f"--set {name}: expected a tuple of 3 lengths like '(1.4, -0.3, 1.0) m', "
            f"found {t.describe()}",
        )
        return None
    return tuple(float(v) for v in t.value)
