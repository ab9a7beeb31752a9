"""The runtime's exception root.

Every error the runtime raises on purpose derives from :class:`RuntimeFault`, and builds its
message from the facts: the bad value, what was expected, and the valid choices.
"""

from __future__ import annotations

__all__ = ["MissingDependencyError", "ProfileError", "RuntimeFault"]


class RuntimeFault(Exception):
    """Root of every error raised on purpose by :mod:`runtime`."""


class ProfileError(RuntimeFault):
    """A robot profile is missing, malformed, or names something its model does not have."""


class MissingDependencyError(RuntimeFault):
    """A model file, renderer or package the runtime needs is missing; says what to install."""
