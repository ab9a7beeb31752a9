"""The run's grasps as the robot knows them: :class:`GraspBook`.

Each tick the grasp detector (:class:`runtime.estimation.GraspDetector`) says, from the grippers'
own sensors, which gripper holds which object. The book turns that into what the rest of the run
needs: an event when a grasp begins or ends, and, while an object is held, its estimate carried
with the hand (:meth:`Perception.hold <runtime.perception.base.Perception.hold>`: the hand hides
it from the cameras, and it moves as the hand does, by the robot's own kinematics).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from runtime.engine.events import Event
from runtime.estimation import GraspDetector
from runtime.perception import Perception
from runtime.port.records import GripperCommand, GripperReading
from runtime.robots.profile import RobotProfile
from runtime.robots.state import KinematicState

__all__ = ["GraspBook"]


class GraspBook:
    """The grasps of ``profile``'s grippers on ``objects``, tick by tick."""

    def __init__(
        self,
        detector: GraspDetector,
        profile: RobotProfile,
        objects: Sequence[str],
        perception: Perception,
    ) -> None:
        self.detector = detector
        self.perception = perception
        # (gripper, object) -> held now, every pair: the detector's, updated in place each tick
        self.held: Mapping[tuple[str, str], bool] = detector.held
        # (gripper, its frame, object, key of held): observe's loop, made once
        self._pairs = tuple(
            (g, spec.frame, o, (g, o)) for g, spec in profile.grippers.items() for o in objects
        )
        self._grip_frames = {g: spec.frame for g, spec in profile.grippers.items()}
        sensors = profile.sensors
        # gripper -> its wrist force sensor's frame (the detector's world axes)
        self._wrist_frames = {g: f.name for g, f in sensors.wrists.items()} if sensors else {}
        self._before = dict(self.held)  # the pairs held at the last tick

    def observe(
        self,
        t: float,
        tick: int,
        state: KinematicState,
        grippers: Mapping[str, GripperReading],
        commands: Mapping[str, GripperCommand],
        stack: tuple[str, ...],
    ) -> list[Event]:
        """This tick's grasps from the grippers' readings and last commands, at ``state`` (the
        robot's estimated pose); the events of the grasps that began or ended."""
        perception = self.perception
        frames, wrists = self._grip_frames, self._wrist_frames

        def objects() -> dict[str, np.ndarray]:
            return {n: e.position for n, e in perception.estimates().items()}

        def grip(gripper: str) -> np.ndarray:
            return state.pose(frames[gripper])[1]

        def wrist(gripper: str) -> np.ndarray:
            return state.pose(wrists[gripper])[0]

        held = self.detector.update(grippers, commands, objects, grip, wrist if wrists else None)
        before = self._before
        events = []
        for gripper, frame, name, key in self._pairs:
            now = held[key]
            if now:  # the tick's read-only pose arrays (kept by the held object as they are)
                perception.hold(name, gripper, t, state.pose(frame))
            if now != before[key]:
                before[key] = now
                if not now:
                    perception.release(name, t)
                events.append(
                    Event(
                        t,
                        tick,
                        "holding" if now else "released",
                        stack,
                        (f"holding({gripper}, {name}) is {str(now).lower()}",),
                        details={"gripper": gripper, "object": name},
                    )
                )
        return events
