"""The error the simulation raises on purpose: a bad scene input, name, mode or command."""

from __future__ import annotations

from collections.abc import Iterable

from runtime.errors import RuntimeFault

__all__ = ["SimulationError", "unknown_name"]


class SimulationError(RuntimeFault):
    """A simulation input is invalid; the message names the value, the expectation, the choices."""


def unknown_name(kind: str, name: object, choices: Iterable[str]) -> SimulationError:
    """``SimulationError`` for a name that is not one of ``choices`` (listed in the message)."""
    listed = ", ".join(sorted(choices)) or "none"
    return SimulationError(f"unknown {kind} {name!r}; expected one of: {listed}")
