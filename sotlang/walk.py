"""Iterate over the nodes of a syntax tree, without recursion (deep trees are safe)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

from sotlang import ast

__all__ = ["iter_nodes", "referenced_names"]


def iter_nodes(root: object) -> Iterator[object]:
    """Every dataclass node under ``root`` (itself included), depth first, in source order."""
    stack = [root]
    while stack:
        node = stack.pop()
        if isinstance(node, tuple):
            stack.extend(reversed(node))
            continue
        if not dataclasses.is_dataclass(node) or isinstance(node, type):
            continue
        yield node
        children = [
            getattr(node, f.name)
            for f in dataclasses.fields(node)
            if f.name not in ("span", "source", "path")
        ]
        stack.extend(reversed(children))


def referenced_names(statement: ast.Statement) -> Iterator[ast.Name]:
    """The names a statement refers to (not the one it declares, nor keyword-argument keys)."""
    skip: set[int] = set()
    if isinstance(statement, ast.ConstStmt | ast.ObjectStmt | ast.PlanStmt | ast.TaskStmt):
        skip.add(id(statement.name))
    for node in iter_nodes(statement):
        if isinstance(node, ast.Argument) and node.keyword is not None:
            skip.add(id(node.keyword))
        elif isinstance(node, ast.Call):
            skip.add(id(node.func))
        elif isinstance(node, ast.Name) and id(node) not in skip:
            yield node
