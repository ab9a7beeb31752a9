"""Exceptions of the language package. One root, :class:`SotlangError`."""

from __future__ import annotations

from collections.abc import Sequence

from sotlang.diagnostics import Diagnostic

__all__ = ["MissionError", "SotlangError"]


class SotlangError(Exception):
    """Root of every error :mod:`sotlang` raises on purpose."""


class MissionError(SotlangError):
    """A mission is invalid; ``diagnostics`` holds every problem found (errors and warnings)."""

    def __init__(self, path: str, diagnostics: Sequence[Diagnostic]) -> None:
        self.path = path
        self.diagnostics = tuple(diagnostics)
        errors = [d for d in self.diagnostics if d.is_error]
        shown = "\n".join(f"  {d}" for d in errors[:5])
        more = f"\n  ... and {len(errors) - 5} more" if len(errors) > 5 else ""
        noun = "error" if len(errors) == 1 else "errors"
        super().__init__(f"{path}: {len(errors)} {noun}\n{shown}{more}")
