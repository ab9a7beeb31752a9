"""The sotlang runtime: robot models, tasks, solvers, walking, perception and simulation.

Usable on its own from Python; it never imports the language package :mod:`sotlang`.
"""

from runtime.errors import MissingDependencyError, ProfileError, RuntimeFault

__all__ = ["MissingDependencyError", "ProfileError", "RuntimeFault"]
