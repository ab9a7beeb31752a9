"""A recorded run as the robot: ``sotlang replay`` (DESIGN.md §5.1).

:class:`ReplayPort` is a robot port (:class:`runtime.port.RobotPort`) whose sensors are a
recorded run's (:mod:`runtime.engine.recording`), read for read, and whose cameras give the
images the run's cameras took; the commands it is sent go nowhere (the recorded robot already
moved), and each is compared with the one the run sent at that tick. With the run's own mission
the controller is the same function of the same stream, so it must command the same references
to the bit (:attr:`ReplayPort.first_difference` stays None); with another mission the
comparison says from when, and by how much, it would have commanded otherwise.

:class:`ReplayBackend` answers the engine's reads of the world's truth (the oracle's inputs, the
occlusion fault, a fall) from the recording, and :class:`RecordedTruth` gives the log the run's
truth at each tick: the replay's log has the recorded robot's motion beside the replayed
controller's estimates and commands.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, cast

import numpy as np

from runtime.engine.recording import FOOT_CODES, GRIPPER_CODES, SUPPORT_CODES, Recording
from runtime.engine.truth import TruthSample
from runtime.errors import RuntimeFault
from runtime.port.protocol import ImageCapture
from runtime.port.records import (
    GripperCommand,
    GripperReading,
    ImuReading,
    JointEncoders,
    RobotCommand,
    SensorReadings,
    WrenchReading,
)

__all__ = ["RecordedTruth", "ReplayBackend", "ReplayError", "ReplayPort", "replay_summary"]

_GRIPPER_NAMES = {code: name for name, code in GRIPPER_CODES.items()}
_SUPPORT_NAMES = {code: name for name, code in SUPPORT_CODES.items()}
_FOOT_NAMES = {code: name for name, code in FOOT_CODES.items()}


_ABSENT = np.full(3, np.nan)  # the position of an object the recorded world did not have
_ABSENT.setflags(write=False)


class ReplayError(RuntimeFault):
    """The replayed controller asks for what the recording does not have."""


class ReplayPort:
    """The recorded run's sensors, read after read; the commands sent are compared."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording
        s = recording.streams
        self._s = s
        self.sides = tuple(recording.meta["sides"])
        self.grippers = tuple(recording.meta["grippers"])
        self.reads = 0  # reads given so far
        self.sends = 0  # commands received so far
        self.recorded_reads = int(s["read/t"].shape[0])
        self.recorded_commands = int(s["command/t"].shape[0])
        # the controlled joints, in the commands' order (what a difference names)
        self.joints: tuple[str, ...] = tuple(recording.meta.get("controlled_joints", ()))
        # the first tick whose command differs from the recorded one, with what differs
        self.first_difference: dict[str, Any] | None = None
        # the largest difference of a joint reference over the run (rad), where it was
        self.largest_difference: dict[str, Any] | None = None
        self.ticks_differing = 0  # ticks whose command differs from the recorded one
        self.compared = 0  # commands compared with a recorded one

    @property
    def last_read(self) -> int:
        return self.reads - 1

    def read(self) -> SensorReadings:
        i = self.reads
        if i >= self.recorded_reads:
            raise ReplayError(
                f"the recording has {self.recorded_reads} sensor reads; the replay asked "
                f"for read {i + 1} (the tick at t = {self.tick_time(i):.3f} s)"
            )
        self.reads += 1
        return self._readings(i)

    def tick_time(self, read: int) -> float:
        """s: the time of the tick that made read number ``read`` (read 0 comes before the
        first tick, read k + 1 is tick k's)."""
        return max(read - 1, 0) * float(self.recording.meta["control_dt"])

    def _readings(self, i: int) -> SensorReadings:
        s = self._s
        encoders = JointEncoders(
            float(s["read/encoders/t"][i]),
            s["read/encoders/position"][i],
            s["read/encoders/velocity"][i],
        )
        imu = ImuReading(
            float(s["read/imu/t"][i]),
            s["read/imu/orientation"][i],
            s["read/imu/angular_velocity"][i],
            s["read/imu/linear_acceleration"][i],
        )
        feet = {
            self.sides[int(k)]: WrenchReading(
                float(s[f"read/feet/{self.sides[int(k)]}/t"][i]),
                s[f"read/feet/{self.sides[int(k)]}/force"][i],
                s[f"read/feet/{self.sides[int(k)]}/torque"][i],
            )
            for k in s["read/feet/order"][i]
        }
        grippers = {
            g: GripperReading(
                float(s[f"read/grippers/{g}/t"][i]),
                # (n,) each; a recording of one-joint grippers before hands: one number
                np.atleast_1d(s[f"read/grippers/{g}/position"][i]),
                np.atleast_1d(s[f"read/grippers/{g}/effort"][i]),
                s[f"read/grippers/{g}/wrist_force"][i]
                if s[f"read/grippers/{g}/has_wrist"][i]
                else None,
            )
            for g in self.grippers
        }
        return SensorReadings(float(s["read/t"][i]), encoders, imu, feet, grippers)

    def capture(self, cameras: Sequence[str]) -> ImageCapture:
        """The images the run's cameras took after this read (loaded when asked for)."""
        read = self.last_read
        names = tuple(cameras)
        recording = self.recording

        def images() -> Mapping[str, np.ndarray]:
            out = {}
            for camera in names:
                image = recording.image(read, camera)
                if image is None:
                    raise ReplayError(
                        f"the recording has no image of camera {camera!r} at "
                        f"t = {self.tick_time(read):.3f} s (the run did not render that frame: "
                        "another camera, camera rate or frame drop)"
                    )
                out[camera] = image
            return out

        return ImageCapture(float(self._s["read/t"][read]), images)

    def recorded_command(self, k: int) -> RobotCommand:
        """The command the run sent at tick ``k``."""
        s = self._s
        changed = {
            g: cast(GripperCommand, _GRIPPER_NAMES[int(s[f"command/grippers/{g}"][k])])
            for g in self.grippers
            if s[f"command/grippers/{g}"][k]
        }
        return RobotCommand(
            float(s["command/t"][k]),
            s["command/joints"][k],
            s["command/rates"][k],
            changed,
            _SUPPORT_NAMES[int(s["command/support"][k])],  # type: ignore[arg-type]
            _FOOT_NAMES[int(s["command/support_foot"][k])],  # type: ignore[arg-type]
        )

    def send(self, command: RobotCommand) -> None:
        """Compare ``command`` with the run's at this tick: the first difference, the ticks
        that differ and the largest difference of the joint references are kept."""
        k = self.sends
        self.sends += 1
        if k >= self.recorded_commands:
            return
        self.compared += 1
        recorded = self.recorded_command(k)
        difference = _difference(recorded, command, self.joints)
        if difference is None:
            return
        self.ticks_differing += 1
        if self.first_difference is None:
            self.first_difference = {"tick": k, "t": command.t, **difference}
        if recorded.joints.shape == command.joints.shape:
            gap = np.abs(recorded.joints - command.joints)
            j = int(np.argmax(gap))
            largest = self.largest_difference
            if gap[j] > 0.0 and (largest is None or gap[j] > largest["difference"]):
                self.largest_difference = {
                    "tick": k,
                    "t": command.t,
                    "joint": _joint_name(self.joints, j),
                    "recorded": float(recorded.joints[j]),
                    "replayed": float(command.joints[j]),
                    "difference": float(gap[j]),
                }


def _joint_name(joints: Sequence[str], j: int) -> str:
    return joints[j] if j < len(joints) else f"joint {j}"


def _difference(
    recorded: RobotCommand, replayed: RobotCommand, joints: Sequence[str]
) -> dict[str, Any] | None:
    """What differs first between two commands of one tick, bit for bit, or None: the joint
    references, their rates (each named by its joint, ``joints``), the time, the support, the
    grippers' commands."""
    for field in ("joints", "rates"):
        a, b = getattr(recorded, field), getattr(replayed, field)
        if a.shape != b.shape:
            return {"field": field, "recorded_shape": a.shape, "replayed_shape": b.shape}
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        if not same.all():
            j = int(np.flatnonzero(~same)[0])
            return {
                "field": field,
                "joint": _joint_name(joints, j),
                "recorded": float(a[j]),
                "replayed": float(b[j]),
            }
    for field in ("t", "support", "support_foot"):
        if getattr(recorded, field) != getattr(replayed, field):
            return {
                "field": field,
                "recorded": getattr(recorded, field),
                "replayed": getattr(replayed, field),
            }
    if dict(recorded.grippers) != dict(replayed.grippers):
        return {
            "field": "grippers",
            "recorded": dict(recorded.grippers),
            "replayed": dict(replayed.grippers),
        }
    return None


def replay_summary(recording: Recording, port: Any) -> dict[str, Any]:
    """``summary.json``'s ``replay``: the run replayed, and how the commands compare with its
    (``identical``: every tick's command the same to the bit, over the ticks both have)."""
    assert isinstance(port, ReplayPort)
    return {
        "of": str(recording.run_dir.resolve()),
        "recorded_mission": recording.meta.get("mission", {}).get("path"),
        "recorded_ticks": port.recorded_commands,
        "ticks": port.sends,
        "commands_compared": port.compared,
        "commands_identical": port.first_difference is None,
        "ticks_differing": port.ticks_differing,
        "first_difference": port.first_difference,
        "largest_difference": port.largest_difference,
    }


class ReplayBackend:
    """The world's truth the run read outside the port, at the read the replay is at."""

    def __init__(self, recording: Recording, port: ReplayPort) -> None:
        self._port = port
        s = recording.streams
        self._objects: dict[str, dict[int, np.ndarray]] = {}
        self._cameras: dict[str, dict[int, tuple[np.ndarray, np.ndarray]]] = {}
        for key in s:
            parts = key.split("/")
            if parts[:2] == ["truth", "object"] and parts[-1] == "read":
                name = "/".join(parts[2:-1])
                positions = s[f"truth/object/{name}/position"]
                reads = s[key].tolist()
                self._objects[name] = dict(zip(reads, positions, strict=True))
            elif parts[:2] == ["truth", "camera"] and parts[-1] == "read":
                cam = "/".join(parts[2:-1])
                Rs, cs = s[f"truth/camera/{cam}/rotation"], s[f"truth/camera/{cam}/position"]
                self._cameras[cam] = {k: (Rs[n], cs[n]) for n, k in enumerate(s[key].tolist())}
        summary = recording.summary
        self._fell = bool(summary.get("fell"))
        self._commands = port.recorded_commands

    def object_position(self, name: str) -> np.ndarray:
        """The object's recorded position at this read; NaN for an object the recorded world
        did not have (another mission's: no camera saw it, and the oracle refuses it at
        compile time, :func:`sotlang.replaying.replay_problems`)."""
        read = self._port.last_read
        samples = self._objects.get(name)
        if samples is None:
            return _ABSENT
        position = samples.get(read)
        if position is None:
            known = ", ".join(self._objects) or "none"
            raise ReplayError(
                f"the recording has no true position of object {name!r} at "
                f"t = {self._port.tick_time(read):.3f} s (recorded objects: {known}; they are "
                "recorded at the run's camera ticks)"
            )
        return position

    def camera_frame(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        read = self._port.last_read
        frame = self._cameras.get(camera, {}).get(read)
        if frame is None:
            raise ReplayError(
                f"the recording has no true frame of camera {camera!r} at "
                f"t = {self._port.tick_time(read):.3f} s (it is recorded at the run's camera "
                "ticks, for the oracle)"
            )
        return frame

    def fell(self) -> bool:
        """The recorded robot fell, and the replay has reached the tick it fell at."""
        return self._fell and self._port.sends >= self._commands


class RecordedTruth:
    """The recorded run's truth at each tick (:class:`runtime.engine.truth.Truth`): its log's
    ``q``, ``com``, ``zmp``, contacts and objects, and its cameras' true frames. An object the
    run did not have is NaN, a grasp it did not log is False."""

    kinematic = False  # the recorded ZMP is read, not derived again

    def __init__(self, recording: Recording, objects: Sequence[str]) -> None:
        log = recording.log
        self.objects = tuple(objects)
        nan = np.full((int(log["t"].shape[0]), 3), np.nan)
        self._objects = [log.get(f"object/{o}/world", nan) for o in self.objects]
        self._log = log
        truth = recording.camera_truth
        self._xmat, self._xpos = truth["xmat"], truth["position"]
        self.camera_index: Mapping[str, int] = {
            str(c): i for i, c in enumerate(recording.meta["camera_ids"])
        }
        self._holding: dict[tuple[str, str], np.ndarray] = {}
        for key, value in log.items():
            parts = key.split("/")
            if parts[0] == "grasp_truth" and len(parts) == 3:
                self._holding[parts[1], parts[2]] = value

    def sample(self, tick: int) -> TruthSample:
        log, k = self._log, tick

        def holding(gripper: str, obj: str) -> bool:
            column = self._holding.get((gripper, obj))
            return bool(column[k]) if column is not None else False

        held: Callable[[str, str], bool] = holding
        return TruthSample(
            log["q"][k],
            log["com"][k],
            log["zmp"][k],
            held,
            [positions[k] for positions in self._objects],
            (self._xmat[k], self._xpos[k]),
            None,
        )
