"""One row of ``log.npz`` per control tick (DESIGN.md §5.3), its channel names made once.

The row holds the measured and commanded joints, the CoM and ZMP, the base (position and
quaternion x, y, z, w), the support phase, which tasks are active and their errors (NaN while
inactive), each object's true and estimated position, its estimate in each gripper's frame, and
per camera the measured image point (written at the tick its frame reached the filter) and the
estimate projected in the real camera; the solver's and the tick's wall times.

A tick gathers only the row's *raw* values (:meth:`LogRow.values`): ``base`` is derived from
``q``, a kinematic run's ``zmp`` from ``q`` and the mode's velocity and acceleration (private
channels: the inverse dynamics it needs costs ~17 µs, a third of the row; a dynamic run's ZMP,
from the contact forces, is a raw value), each ``pixel_estimate/<camera>/<object>`` from the
cameras' MuJoCo frames and each ``object/<name>/in/<gripper frame>`` from the gripper's
placement (kept in private channels, not saved) and the estimate, over all rows at once when
the log is read or saved (:mod:`runtime.engine.derived`,
:meth:`TickLog.derive <runtime.io.ticklog.TickLog.derive>`). The values go straight into the
column buffers of the engine's ``log`` (a :class:`~runtime.io.ticklog.TickLog`, the
recorder's: no dict); a listener (``on_tick``) gets the row as a dict.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from runtime.engine import derived
from runtime.engine.tick import TickRecord
from runtime.engine.truth import Truth
from runtime.io.ticklog import TickLog
from runtime.reports import channels as ch
from runtime.robots.model import RobotModel

__all__ = [
    "BASE_ESTIMATE",
    "CAMERA_POSITIONS",
    "CAMERA_XMATS",
    "COM_ESTIMATE",
    "KINEMATIC_A",
    "KINEMATIC_V",
    "NAN2",
    "ZMP_ESTIMATE",
    "LogRow",
    "grasp_channel",
    "grasp_truth_channel",
]

# What the controller believed (the base estimator's, from the robot's own sensors), beside the
# truth (``base``, ``com``, ``zmp``): the base pose (7,) position, quaternion x, y, z, w; the
# CoM (3,) m and the ZMP (3,) m (NaN when the feet carry nothing)
BASE_ESTIMATE = "base/estimate"
COM_ESTIMATE = "com/estimate"
ZMP_ESTIMATE = "zmp/estimate"


def grasp_channel(gripper: str, obj: str) -> str:
    """Whether ``gripper`` holds ``obj`` by its own sensors (the grasp detector; bool)."""
    return f"grasp/{gripper}/{obj}"


def grasp_truth_channel(gripper: str, obj: str) -> str:
    """Whether the simulation's contacts say ``gripper`` holds ``obj`` (ground truth; bool)."""
    return f"grasp_truth/{gripper}/{obj}"


SUPPORT_CODES = {"double": 0, "left": 1, "right": 2}
# private channels (not saved): the MuJoCo frames of all cameras, (n_cam, 9) and (n_cam, 3) m,
# as data.cam_xmat and data.cam_xpos hold them; each logged gripper's placement (4, 4)
CAMERA_XMATS = "private/cameras/xmat"
CAMERA_POSITIONS = "private/cameras/position"
# private channels of a kinematic run: the velocity v and acceleration a (nv,) of its motion
# (the finite differences of KinematicMode), with q the inputs of the ZMP it needs
KINEMATIC_V = "private/kinematic/v"
KINEMATIC_A = "private/kinematic/a"

Derivation = tuple[tuple[str, ...], Callable[..., np.ndarray]]
"""A derived channel's inputs and the function of their rows (:meth:`TickLog.derive`)."""


def gripper_channel(gripper: str) -> str:
    """The private channel of a gripper frame's placement (homogeneous (4, 4), m)."""
    return f"private/gripper/{gripper}"


def _nan(n: int) -> np.ndarray:
    """A read-only NaN vector (n,): the log's value for what is not there."""
    out = np.full(n, np.nan)
    out.setflags(write=False)
    return out


NAN2 = _nan(2)


@dataclass(frozen=True)
class _ObjectChannels:
    """The log channels of one object, named once (not every tick)."""

    object: str
    world: str
    estimate: str
    in_grippers: tuple[str, ...]  # in the order of LogRow.grip_frames
    pixels: tuple[str, ...]  # measured image point, per camera of the plan
    projected: tuple[str, ...]  # estimate projected (derived), per camera of the plan

    @classmethod
    def of(cls, name: str, grippers: list[str], cameras: tuple[str, ...]) -> _ObjectChannels:
        return cls(
            name,
            ch.object_world(name),
            ch.object_estimate(name),
            tuple(ch.object_in_frame(name, g) for g in grippers),
            tuple(ch.pixel(cam, name) for cam in cameras),
            tuple(f"pixel_estimate/{cam}/{name}" for cam in cameras),
        )


class LogRow:
    """Gathers the row of each tick from its :class:`~runtime.engine.tick.TickRecord` and the
    run's :class:`~runtime.engine.truth.Truth`, for the run's log and a listener."""

    def __init__(
        self,
        robot: RobotModel,
        task_dims: Mapping[str, int],
        cameras: Sequence[str],
        objects: Sequence[str],
        logged_grippers: Sequence[str],
        truth: Truth,
    ) -> None:
        """The channels of a run of ``robot`` with tasks of these dimensions (name -> dim, in
        declaration order), ``cameras``, ``objects``; each object is also logged in the frame
        of each of ``logged_grippers``."""
        self.truth = truth
        profile = robot.profile
        # NaN fillers are shared and read-only: the log copies every value
        self.error_channels = [(name, ch.error(name), _nan(dim)) for name, dim in task_dims.items()]
        # the same, as the two argument sequences of errors.get (the tick's error or the NaNs)
        self._error_names = tuple(name for name, _, _ in self.error_channels)
        self._no_errors = tuple(no_error for _, _, no_error in self.error_channels)
        self.grip_frames = [(g, profile.grippers[g].frame) for g in logged_grippers]
        grippers = [g for g, _ in self.grip_frames]
        cameras = tuple(cameras)
        objects = list(objects)
        if list(truth.objects) != objects:
            raise ValueError(f"the truth holds objects {truth.objects}, the plan {objects}")
        self.object_channels = [_ObjectChannels.of(name, grippers, cameras) for name in objects]
        camera_ids = [truth.camera_index[cam] for cam in cameras]  # rows of the truth's frames
        # per object: its name and its pixel channels, with the row's NaNs for a tick without
        # a frame delivered (most ticks: the pixels are written at the tick a frame arrives)
        self._object_reads = tuple(
            (o.object, o.pixels, (NAN2,) * len(o.pixels)) for o in self.object_channels
        )
        pinholes = {
            cam: derived.Pinhole(
                spec.focal_px, 0.5 * spec.width, 0.5 * spec.height, spec.width, spec.height
            )
            for cam, spec in profile.cameras.items()
        }
        # (key of grippers_held, gripper, object): the detector's and the truth's grasp channels
        self._grasp_pairs = tuple(((g, o), g, o) for g in profile.grippers for o in objects)
        self.grasp_channels = tuple(
            name
            for _, g, o in self._grasp_pairs
            for name in (grasp_channel(g, o), grasp_truth_channel(g, o))
        )
        self.task_names = tuple(task_dims)  # the "active" channel's order
        self._active_of: dict[tuple[str, ...], np.ndarray] = {}  # stack -> "active" (read-only)
        self._kinematic = truth.kinematic
        self.private = (CAMERA_XMATS, CAMERA_POSITIONS, *(gripper_channel(g) for g in grippers))
        if self._kinematic:
            self.private += (KINEMATIC_V, KINEMATIC_A)
        self.names = self._raw_names()  # the order of values()
        # derived channel -> (its inputs, the function of their rows)
        self.derived: dict[str, Derivation] = {}
        self.derived["base"] = (("q",), derived.base_from_q)
        if self._kinematic:
            model = robot.model
            zmp = partial(derived.kinematic_zmp, model, model.createData())
            self.derived["zmp"] = (("q", KINEMATIC_V, KINEMATIC_A), zmp)
        for names in self.object_channels:
            for g, channel in zip(grippers, names.in_grippers, strict=True):
                self.derived[channel] = ((gripper_channel(g), names.estimate), derived.in_frame)
            for c, cam, channel in zip(camera_ids, cameras, names.projected, strict=True):
                function = partial(_project_camera, pinholes[cam], c)
                self.derived[channel] = ((CAMERA_XMATS, CAMERA_POSITIONS, names.estimate), function)
        self.order = self._public_order()  # the channels of a row dict, in the order of before
        self._log: TickLog | None = None  # the log whose channels were declared

    def _raw_names(self) -> tuple[str, ...]:
        names = ["t", "q", "q_ref", "qdot", "com", "zmp", "zmp_ref", "support", "active"]
        if self._kinematic:
            names.remove("zmp")  # derived
        names += ["clamped", "solve_ms", "tick_ms", BASE_ESTIMATE, COM_ESTIMATE, ZMP_ESTIMATE]
        names += self.grasp_channels
        names += [channel for _, channel, _ in self.error_channels]
        for o in self.object_channels:
            names += [o.world, o.estimate, *o.pixels]
        return (*names, *self.private)

    def _public_order(self) -> tuple[str, ...]:
        names = ["t", "q", "q_ref", "qdot", "com", "zmp", "zmp_ref", "base", "support", "active"]
        names += ["clamped", "solve_ms", "tick_ms", BASE_ESTIMATE, COM_ESTIMATE, ZMP_ESTIMATE]
        names += self.grasp_channels
        names += [channel for _, channel, _ in self.error_channels]
        for o in self.object_channels:
            names += [o.world, o.estimate, *o.in_grippers]
            for pixel, projected in zip(o.pixels, o.projected, strict=True):
                names += [pixel, projected]
        return tuple(names)

    def build(
        self,
        record: TickRecord,
        log: TickLog | None,
        listener: Callable[[dict], None] | None = None,
    ) -> None:
        """The row of the tick ``record``: written in place into ``log`` if there is one
        (then checkpointed), and handed as a dict (channel name -> value, :meth:`row`) to
        ``listener`` if there is one."""
        values = self.values(record)
        if log is not None:
            if log is not self._log:
                self._declare(log, values)
                self._log = log
            log.append_values(values)
            log.checkpoint()
        if listener is not None:
            listener(self.row(values))

    def values(self, record: TickRecord) -> list[Any]:
        """The raw values of the tick ``record``, in the order of :attr:`names` (the objects'
        positions and the cameras' frames may be live views of the backend's data: copy to
        keep)."""
        truth = self.truth.sample(record.tick)
        result = record.result
        values = [record.t, truth.q, record.q_ref, result.qdot, truth.com]
        if truth.zmp is not None:
            values.append(truth.zmp)
        values += [
            record.zmp_reference,
            SUPPORT_CODES[record.gait.support],
            self._active(record.stack),
            len(result.clamped),
            record.solve_ms,
            record.tick_ms,
        ]
        estimate = record.estimate
        values += (estimate.q[:7], estimate.com, estimate.zmp)  # copied by the log
        held, holding = record.held, truth.holding
        for key, g, o in self._grasp_pairs:
            values += (held[key], holding(g, o))
        # errors.get(name, NaNs) of each declared task, called by map: no Python loop
        values += map(result.errors.get, self._error_names, self._no_errors)
        pixels = record.pixels
        estimates = record.objects
        for position, (name, channels, no_pixels) in zip(
            truth.objects, self._object_reads, strict=True
        ):
            values += (position, estimates[name].position)  # a live view (copied), (3,) m
            values += [pixels.get(c, NAN2) for c in channels] if pixels else no_pixels
        values += truth.cameras  # copied by the log (values are not kept)
        state = record.state
        for _, frame in self.grip_frames:
            values.append(state.placement(frame).homogeneous)  # (4, 4), a new array
        if truth.motion is not None:
            values += truth.motion  # new arrays each step, copied by the log
        return values

    def row(self, values: list[Any]) -> dict[str, Any]:
        """The row dict of :meth:`values` (public channels, the derived ones computed on it),
        holding its own arrays (some values are live views of the simulation's data)."""
        raw = {
            name: value.copy() if isinstance(value, np.ndarray) else value
            for name, value in zip(self.names, values, strict=True)
        }
        for channel, (inputs, function) in self.derived.items():
            raw[channel] = function(*(np.array(raw[i])[None] for i in inputs))[0]
        return {name: raw[name] for name in self.order}

    def _declare(self, log: TickLog, values: list[Any]) -> None:
        """Declare this row's channels (raw, private, derived, in the order of a row dict) in
        ``log``, unless it already has exactly them."""
        if not log.channels:
            log.declare(dict(zip(self.names, values, strict=True)), self.private)
            for channel, (inputs, function) in self.derived.items():
                log.derive(channel, inputs, function)
            log.arrange(self.order)  # the channels in the order of a row dict
        elif log.channels != self.names:
            raise ValueError(
                f"the engine's log holds other channels ({len(log.channels)}, "
                f"{', '.join(log.channels[:3])}, ...) than its rows ({len(self.names)})"
            )

    def _active(self, stack: tuple[str, ...]) -> np.ndarray:
        """Whether each declared task is in ``stack`` (bool (n_tasks,), read-only: the log copies
        it), made once per stack: a stack changes a few times in a mission."""
        active = self._active_of.get(stack)
        if active is None:
            if len(self._active_of) >= 1024:
                self._active_of.clear()
            active = np.array([name in stack for name in self.task_names])
            active = self._active_of[stack] = _read_only(active)
        return active


def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _project_camera(
    pinhole: derived.Pinhole, camera: int, xmats: np.ndarray, positions: np.ndarray, p: np.ndarray
) -> np.ndarray:
    """``pixel_estimate`` rows (N, 2) px of the MuJoCo camera number ``camera``, from the
    private camera channels (N, n_cam, 9) and (N, n_cam, 3) and the estimates p (N, 3)."""
    return derived.project(pinhole, xmats[:, camera], positions[:, camera], p)
