"""The index's references are every use of a declared name, found by walking the whole tree.

The index walks only the fields whose type may hold a name; this compares it with the plain
walk over every field, on the shipped missions, so that a field added to the tree (or a type
the shortcut misreads) cannot hide references.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from sotlang import ast
from sotlang.api import analyse_text
from sotlang.lsp.index import build_index

ROOT = Path(__file__).resolve().parents[3]
PHASED = ROOT / "tests" / "e2e" / "fixtures" / "phased_reach.sot"
MISSIONS = [*sorted((ROOT / "missions").glob("*.sot")), PHASED]


def _every_name(node: object) -> list[ast.Name]:
    """The plain walk: every field of every node but a call's name and a keyword's name."""
    if isinstance(node, ast.Name):
        return [node]
    if isinstance(node, tuple):
        return [n for item in node for n in _every_name(item)]
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        return []
    out = []
    for f in dataclasses.fields(node):
        if (isinstance(node, ast.Call) and f.name == "func") or (
            isinstance(node, ast.Argument) and f.name == "keyword"
        ):
            continue
        out += _every_name(getattr(node, f.name))
    return out


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_references_are_every_use_in_the_tree(path: Path) -> None:
    found = analyse_text(path.read_text(encoding="utf-8"), str(path))
    assert found.parsed is not None and found.checked is not None
    module = found.parsed.module
    index = build_index(module, found.checked.mission)
    declared = {s.start for s in index.symbols.values()}
    expected: dict[str, list[tuple[int, int]]] = {}
    for s in module.statements:
        if isinstance(s, ast.MissionStmt | ast.RobotStmt):
            continue
        for n in _every_name(s):
            if n.text in index.symbols and n.span.start not in declared:
                expected.setdefault(n.text, []).append((n.span.start, n.span.end))
    assert index.references == {k: tuple(sorted(v)) for k, v in expected.items()}


def test_uses_inside_values_are_references() -> None:
    text = (
        "mission m\nrobot talos\nconst a = 1 cm\nconst b = 2 * a\n"
        "object ball = sphere(radius: b, color: red, at: (1, 0, 1) m)\n"
        "task e = position(right_gripper, ball) gain 1 /s\nstack e\n"
        "when since(push e) > 1 s: set gain e = 2 /s\n"
    )
    found = analyse_text(text, "x.sot")
    assert found.parsed is not None
    index = build_index(found.parsed.module, None)
    shown = {k: [text[a:b] for a, b in v] for k, v in index.references.items()}
    assert shown == {"a": ["a"], "b": ["b"], "ball": ["ball"], "e": ["e", "e", "e"]}
