"""What one control tick did: :class:`TickRecord`, which the log row reads (DESIGN.md §7).

The engine makes one record per tick, once the command is sent, from what the tick computed;
the log's row (:class:`runtime.engine.logrow.LogRow`) is written from it and from the run's
truth (:mod:`runtime.engine.truth`), never from the engine's attributes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from runtime.estimation import RobotEstimate
from runtime.perception.estimate import ObjectEstimate
from runtime.robots.state import KinematicState
from runtime.stack.controller import TickResult
from runtime.walking.reference import LegReference

__all__ = ["TickRecord"]


class TickRecord(NamedTuple):
    """One control tick: its time, the state the stack ran on, the solve, the gait, the
    estimates, the frames delivered, the grasps and the wall times. Arrays are the tick's:
    read them, copy what is kept."""

    t: float  # s, k·dt
    tick: int  # k
    state: KinematicState  # the estimated base, the commanded joints (what the stack saw)
    q_ref: np.ndarray  # (nc,) rad, the joints commanded for the next tick
    result: TickResult  # the solver's q̇, the task errors, the joints clamped
    gait: LegReference  # the walking phase the command was sent with
    zmp_reference: np.ndarray  # (3,) m, the planned ZMP (NaN standing)
    stack: tuple[str, ...]  # the tasks after this tick's edits, highest priority first
    estimate: RobotEstimate  # the base, CoM and ZMP from the sensors read at the tick's start
    held: Mapping[tuple[str, str], bool]  # (gripper, object) -> held by the gripper's sensors
    objects: Mapping[str, ObjectEstimate]  # object -> the perception's estimate
    pixels: Mapping[str, np.ndarray]  # pixel channel -> image point, of frames delivered now
    solve_ms: float  # ms of wall time in the solver
    tick_ms: float  # ms of wall time in the tick, the row excluded
