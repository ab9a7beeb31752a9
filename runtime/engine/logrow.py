"""One row of ``log.npz`` per control tick (DESIGN.md §5.3), its channel names made once.

The row holds the measured and commanded joints, the CoM and ZMP, the base (position and
quaternion x, y, z, w), the support phase, which tasks are active and their errors (NaN while
inactive), each object's true and estimated position, its estimate in each gripper's frame, and
per camera the measured image point (written at the tick its frame reached the filter) and the
estimate projected in the real camera; the solver's and the tick's wall times.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from runtime.reports import channels as ch
from runtime.robots.state import KinematicState
from runtime.sim.cameras import optical_frame
from runtime.stack.controller import TickResult
from runtime.walking.reference import LegReference

if TYPE_CHECKING:
    from runtime.engine.engine import Engine

__all__ = ["NAN2", "LogRow"]

SUPPORT_CODES = {"double": 0, "left": 1, "right": 2}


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
    pixels: tuple[tuple[str, str], ...]  # (measured, projected estimate) per camera of the plan

    @classmethod
    def of(cls, name: str, grippers: list[str], cameras: tuple[str, ...]) -> _ObjectChannels:
        return cls(
            name,
            ch.object_world(name),
            ch.object_estimate(name),
            tuple(ch.object_in_frame(name, g) for g in grippers),
            tuple((ch.pixel(cam, name), f"pixel_estimate/{cam}/{name}") for cam in cameras),
        )


class LogRow:
    """Builds the row of each tick from an :class:`~runtime.engine.engine.Engine`'s state."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        profile = engine.robot.profile
        # NaN fillers are shared and read-only: the log copies every value
        self.error_channels = [
            (name, ch.error(name), _nan(task.dim)) for name, task in engine.c.tasks.items()
        ]
        self.grip_frames = [(g, profile.grippers[g].frame) for g in engine.c.logged_grippers]
        grippers = [g for g, _ in self.grip_frames]
        self.object_channels = [
            _ObjectChannels.of(obj.name, grippers, engine.plan.cameras)
            for obj in engine.plan.objects
        ]
        self.pinholes = {  # camera -> (f, cx, cy, width, height), px, for _projected
            cam: (spec.focal_px, 0.5 * spec.width, 0.5 * spec.height, spec.width, spec.height)
            for cam, spec in profile.cameras.items()
        }
        # (MuJoCo camera id, pinhole) of the plan's cameras: their optical frames read directly,
        # as sim.camera_frame does once it has checked the name (checked here, once)
        for cam in engine.plan.cameras:
            engine.sim.camera_frame(cam)  # raises on a camera the robot does not have
        self.plan_pinholes = [
            (engine.sim.world.cameras[cam], self.pinholes[cam]) for cam in engine.plan.cameras
        ]
        self.task_names = tuple(engine.c.tasks)  # the "active" channel's order
        self._active_of: dict[tuple[str, ...], np.ndarray] = {}  # stack -> "active" (read-only)

    def build(
        self,
        t: float,
        state: KinematicState,
        result: TickResult,
        gait: LegReference,
        solve_ms: float,
        tick_ms: float,
    ) -> dict:
        """The row of the tick at ``t`` (s): channel name -> value."""
        engine = self.engine
        sim = engine.sim
        rotation, position = sim.world.base_frame()  # sim.base_pose's numbers, no pin.SE3
        base = np.empty(7)  # position, then the quaternion x, y, z, w
        base[:3] = position
        quaternion = pin.Quaternion(rotation)  # alive while its coefficients (a view) are read
        base[3:] = quaternion.coeffs()
        stack = tuple(engine.stack)
        row: dict = {
            "t": t,
            "q": sim.q,
            "q_ref": engine.q_ref,
            "qdot": result.qdot,
            "com": sim.com(),
            "zmp": sim.zmp(),
            "zmp_ref": engine.c.zmp_reference(t),
            "base": base,
            "support": SUPPORT_CODES[gait.support],
            "active": self._active(stack),
            "velocity_scale": result.velocity_scale,
            "solve_ms": solve_ms,
            "tick_ms": tick_ms,
        }
        errors = result.errors
        for name, channel, no_error in self.error_channels:
            e = errors.get(name)
            row[channel] = e if e is not None else no_error
        # per camera: (its optical frame's rotation (3, 3) and position (3,) now, its pinhole)
        data = sim.world.data
        frames = [(*optical_frame(data, cam), pinhole) for cam, pinhole in self.plan_pinholes]
        grips = [state.placement(frame) for _, frame in self.grip_frames]
        pixels = engine.pixels
        estimates = engine.world.estimates
        for names in self.object_channels:
            p = estimates[names.object].position  # (3,) m, world
            row[names.world] = sim.object_position(names.object)
            row[names.estimate] = p
            for channel, M in zip(names.in_grippers, grips, strict=True):
                # ObjectEstimate.position_in's Rᵀ(p − o), its arrays already arrays (ndarray.dot:
                # the BLAS product of @, the same bits, without matmul's dispatch)
                row[channel] = M.rotation.T.dot(p - M.translation)
            for (pixel, projected), (cam_rotation, cam_position, pinhole) in zip(
                names.pixels, frames, strict=True
            ):
                row[pixel] = pixels.get(pixel, NAN2)
                row[projected] = _projected(pinhole, cam_rotation, cam_position, p)
        return row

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


def _projected(
    pinhole: tuple[float, float, float, int, int],
    rotation: np.ndarray,
    position: np.ndarray,
    p: np.ndarray,
) -> np.ndarray:
    """An estimated centre p (3,) in the image of the real camera (optical frame ``rotation``
    (3, 3), ``position`` (3,) now; ``pinhole`` (f, cx, cy, width, height) px, the model of
    :mod:`runtime.perception.pinhole`); NaN when behind it or far outside the image."""
    f, cx, cy, w, h = pinhole
    X, Y, Z = rotation.T.dot(p - position).tolist()  # Rᵀ(p − c), as @ computes it
    if Z <= 1e-3:
        return NAN2
    u, v = cx + f * X / Z, cy + f * Y / Z
    return np.array([u, v]) if -w <= u <= 2 * w and -h <= v <= 2 * h else NAN2
