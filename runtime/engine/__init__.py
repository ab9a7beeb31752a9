"""The engine: runs a mission plan tick by tick and writes its run directory."""

from runtime.engine.engine import Engine, EngineFault
from runtime.engine.options import MODES, SOLVERS, RunOptions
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
