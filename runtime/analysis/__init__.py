"""Model-aware analysis of a stack: the DoF each task gets at a configuration."""

from runtime.analysis.dof import DofEntry, dof_report
from runtime.analysis.mission import stack_dof

__all__ = ["DofEntry", "dof_report", "stack_dof"]
