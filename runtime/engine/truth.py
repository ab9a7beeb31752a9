"""The ground truth a run's log keeps beside the controller's estimates (DESIGN.md §5.3).

The truth is for evaluation only: the log's ``q``, ``com``, ``zmp``, ``grasp_truth/...``,
``object/<name>/world`` and the cameras' real frames (which ``pixel_estimate/...`` projects the
estimates through). :class:`LogRow <runtime.engine.logrow.LogRow>` reads it from a
:class:`Truth`, one :class:`TruthSample` per tick, and never from the backend itself, so that a
run on the simulation (:class:`SimTruth`) and a replay of a recorded run (its recorded truth,
:class:`runtime.engine.replay.RecordedTruth`) write the same channels.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple, Protocol

import numpy as np

from runtime.sim.kinematic import KinematicMode
from runtime.sim.simulation import Simulation

__all__ = ["SimTruth", "Truth", "TruthSample"]


class TruthSample(NamedTuple):
    """The truth at the end of one tick. Arrays may be live views of the backend's state: the
    log copies them, a caller that keeps one must copy it."""

    q: np.ndarray  # (nq,) the measured configuration, base pose first
    com: np.ndarray  # (3,) m
    zmp: np.ndarray | None  # (3,) m, None when derived from the motion (a kinematic world)
    holding: Callable[[str, str], bool]  # (gripper, object) -> whether the contacts hold it
    objects: Sequence[np.ndarray]  # (3,) m each, in the order of Truth.objects
    cameras: tuple[np.ndarray, np.ndarray]  # the cameras' rotations (n, 9) and positions (n, 3)
    motion: tuple[np.ndarray, np.ndarray] | None  # a kinematic world's v, a (nv,), else None


class Truth(Protocol):
    """Where a run's truth comes from, tick by tick."""

    @property
    def objects(self) -> tuple[str, ...]:
        """The objects of :attr:`TruthSample.objects`, in order."""
        ...

    @property
    def camera_index(self) -> Mapping[str, int]:
        """Camera -> its row in :attr:`TruthSample.cameras`."""
        ...

    @property
    def kinematic(self) -> bool:
        """Whether the ZMP is derived from q and the motion (:attr:`TruthSample.motion`)."""
        ...

    def sample(self, tick: int) -> TruthSample:
        """The truth at the end of tick ``tick`` (after the robot followed its command)."""
        ...


class SimTruth:
    """The simulation's truth: its state, its contacts, the objects' and cameras' poses."""

    def __init__(self, sim: Simulation, objects: Sequence[str], cameras: Sequence[str]) -> None:
        for cam in cameras:
            sim.camera_frame(cam)  # raises on a camera the robot does not have
        world = sim.world
        self._sim = sim
        self.objects = tuple(objects)
        self.camera_index: Mapping[str, int] = dict(world.cameras)  # camera -> MuJoCo id
        data = world.data
        self._cameras = (data.cam_xmat, data.cam_xpos)  # (n_cam, 9), (n_cam, 3): live views
        # each object's true position (3,) m: a live view of its qpos (what object_position copies)
        self._objects = tuple(world.qpos[a : a + 3] for a in (world.slots(o).qpos for o in objects))
        mode = sim.mode
        self._kinematic_mode = mode if isinstance(mode, KinematicMode) else None
        self.kinematic = self._kinematic_mode is not None

    def sample(self, tick: int) -> TruthSample:
        sim = self._sim
        kinematic = self._kinematic_mode
        return TruthSample(
            sim.q,
            sim.com(),
            None if kinematic is not None else sim.zmp(),
            sim.mode.holding,
            self._objects,
            self._cameras,
            (kinematic.v, kinematic.a) if kinematic is not None else None,
        )
