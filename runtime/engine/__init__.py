"""The engine: runs a mission plan tick by tick and writes its run directory."""

from runtime.engine.engine import Engine, EngineFault
from runtime.engine.plan import (
    JointLimitPlan,
    MissionPlan,
    MotionPlan,
    ObjectPlan,
    TaskPlan,
    WalkPlanSpec,
)
from runtime.engine.rules_apply import Outcome
from runtime.engine.run import LABELS, Progress, run_mission
from runtime.run_options import MODES, SOLVERS, RunOptions

__all__ = [
    "LABELS",
    "MODES",
    "SOLVERS",
    "Engine",
    "EngineFault",
    "JointLimitPlan",
    "MissionPlan",
    "MotionPlan",
    "ObjectPlan",
    "Outcome",
    "Progress",
    "RunOptions",
    "TaskPlan",
    "WalkPlanSpec",
    "run_mission",
]
