"""The error perception raises on purpose: a bad object, camera view, parameter or name."""

from __future__ import annotations

from runtime.errors import RuntimeFault

__all__ = ["PerceptionError"]


class PerceptionError(RuntimeFault):
    """A perception input or parameter is invalid; the message names the value and the choices."""
