"""The work the server hands to its worker processes: lint a text, format a text.

These functions run in a process of their own (:mod:`sotlang.lsp.lanes`), so that a long lint
(a 5,000-line mission takes seconds) never holds the server's event loop or its GIL: the
server keeps answering hover and completion from the last result while a worker lints the
newest text. Each returns small picklable values: lint's own diagnostics, unchanged, and the
:class:`~sotlang.lsp.index.Index` built from the same tree and checked mission.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass

from sotlang.api import analyse_text, format_text
from sotlang.diagnostics import Diagnostic
from sotlang.errors import MissionError
from sotlang.lsp.index import EMPTY, Index, build_index

__all__ = ["Snapshot", "format_document", "init", "lint", "warm"]

#: A small valid mission: linting it with the model loads everything the model checks need.
_WARM = """mission warm
robot talos
task e_chest = posture(torso, 0 deg) gain 5 /s
stack e_chest
when time > 1 s: succeed
"""


@dataclass(frozen=True)
class Snapshot:
    """What one lint of one text found: the diagnostics and the index of names."""

    diagnostics: tuple[Diagnostic, ...]
    index: Index
    seconds: float = 0.0  # how long the lint took, in the worker


def init() -> None:
    """Run first in every worker: its stdout is the server's LSP channel, inherited; anything
    a library prints there would corrupt the protocol, so it goes to stderr instead."""
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())


def lint(text: str, path: str, model: bool) -> Snapshot:
    """``lint_text(text, path, model=model)``'s diagnostics, and the index of that text."""
    started = time.perf_counter()
    found = analyse_text(text, path, model=model)
    index = EMPTY
    if found.parsed is not None:
        mission = found.checked.mission if found.checked is not None else None
        index = build_index(found.parsed.module, mission)
    return Snapshot(tuple(found.diagnostics), index, time.perf_counter() - started)


def warm(model: bool) -> None:
    """Import and load what a lint needs (the model too, with ``model``) before the first."""
    analyse_text(_WARM, "<warm>", model=model)


def format_document(text: str, path: str) -> str | None:
    """``sotlang fmt``'s layout of a text (CRLF kept), or None when it does not parse."""
    crlf = "\r\n" in text
    try:
        formatted = format_text(text.replace("\r\n", "\n"), path)
    except MissionError:
        return None
    return formatted.replace("\n", "\r\n") if crlf else formatted
