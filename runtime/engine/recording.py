"""A run's sensor stream, recorded for ``sotlang replay`` (DESIGN.md §5.1, §5.3).

A run records, in its directory's ``recording/`` folder, everything the controller received from
the robot and the world, and what it sent:

- ``sensors.npz``: every read of the robot port (:class:`runtime.port.SensorReadings`, each
  field a column over the reads, in read order: the engine reads once before the first tick and
  once per tick), every command sent (:class:`runtime.port.RobotCommand`, one per tick), and the
  world's truth the engine read outside the port (the objects' and cameras' true poses the
  ``oracle`` perception and the ``occlusion`` fault use, keyed by the read they followed);
- ``images/<read>_<camera>.rgb.z``: each stereo image the cameras took, lossless
  (:func:`encode_image`: a replay sees the very pixels), written by the thread that renders
  them;
- ``truth.npz``: the cameras' true frames at each tick (the log's private channels that
  ``pixel_estimate/...`` projects through; the rest of the truth is ``log.npz``'s);
- ``recording.json``: what the stream needs to be replayed: the format, the robot, the mode,
  the perception, the solver, the seed, the rates, the faults, the mission's source text.

:class:`RecordingPort` and :class:`RecordingBackend` wrap the run's port and backend and record
what passes through them; :class:`Recording` reads a recording back
(:mod:`runtime.engine.replay` replays it).
"""

from __future__ import annotations

import dataclasses
import json
import threading
import zipfile
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runtime.engine.backend import Backend
from runtime.engine.plan import MissionPlan
from runtime.errors import RuntimeFault
from runtime.faults import Faults, PushFault
from runtime.port.protocol import ImageCapture, RobotPort
from runtime.port.records import RobotCommand, SensorReadings
from runtime.run_options import RunOptions

__all__ = [
    "FORMAT",
    "RECORDING_DIR",
    "RECORDING_FILES",
    "Recording",
    "RecordingBackend",
    "RecordingError",
    "RecordingPort",
    "RecordingWriter",
    "decode_image",
    "encode_image",
    "faults_from_json",
    "faults_to_json",
    "image_name",
    "recording_meta",
]

FORMAT = 1  # recording.json's "format": a reader refuses another
RECORDING_DIR = "recording"
RECORDING_FILES = tuple(
    f"{RECORDING_DIR}/{name}"
    for name in ("sensors.npz", "truth.npz", "recording.json", "images/*.rgb.z")
)
"""The files a recording writes in the run directory (the run's manifest lists them)."""
GRIPPER_CODES = {None: 0, "open": 1, "close": 2}  # a command's gripper column (0: unchanged)
SUPPORT_CODES = {"double": 0, "left": 1, "right": 2}
FOOT_CODES = {"left": 1, "right": 2}


class RecordingError(RuntimeFault):
    """A folder that is not a run's recording, or one this version cannot replay."""


def faults_to_json(faults: Faults) -> dict[str, Any]:
    """The run's faults as JSON (:func:`faults_from_json` reads them back, equal)."""
    return dataclasses.asdict(faults)


def faults_from_json(data: Mapping[str, Any]) -> Faults:
    """The faults of :func:`faults_to_json`."""
    fields = dict(data)
    fields["occlusions"] = tuple(tuple(w) for w in fields.get("occlusions", ()))
    fields["pushes"] = tuple(
        PushFault(p["t"], tuple(p["velocity"]), p["duration"]) for p in fields.get("pushes", ())
    )
    return Faults(**fields)


def recording_meta(
    plan: MissionPlan,
    options: RunOptions,
    controlled: Sequence[str],
    camera_index: Mapping[str, int],
) -> dict[str, Any]:
    """``recording.json``'s facts of a run of ``plan`` with ``options``: the mission (as a
    replay compiles it again), the robot, the choices, the rates, the faults; the commands'
    joints (``controlled``, in order) and the cameras in the order of the truth's rows."""
    return {
        "mission": dict(options.mission_source or {"name": plan.name, "path": plan.source_path}),
        "robot": plan.robot,
        "mode": options.mode,
        "perception": options.perception,
        "solver": options.solver,
        "qp_solver": options.qp_solver,
        "seed": plan.seed if options.seed is None else options.seed,
        "control_hz": plan.control_hz,
        "control_dt": plan.control_dt,
        "camera_hz": plan.camera_hz,
        "cameras": list(plan.cameras),
        "objects": [o.name for o in plan.objects],
        "physics_dt": options.physics_dt,
        "vision_latency": options.vision_latency,
        "faults": faults_to_json(options.faults),
        "camera_ids": sorted(camera_index, key=camera_index.__getitem__),
        "controlled_joints": list(controlled),
    }


def image_name(read: int, camera: str) -> str:
    """The file of ``camera``'s image taken after read number ``read``."""
    return f"{read:06d}_{camera}.rgb.z"


def encode_image(image: np.ndarray) -> bytes:
    """An RGB image (h, w, 3) uint8, lossless: its height and width (two little-endian
    uint32), then its bytes, deflated at zlib's fastest level. A third of PNG's time for the
    same size (PNG filters each row first), and the replay needs the pixels, not a viewer:
    the video and the key frames are for looking."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise RecordingError(
            f"an image to record is (h, w, 3) uint8, not {image.shape} {image.dtype}"
        )
    h, w, _ = image.shape
    header = np.array([h, w], "<u4").tobytes()
    return header + zlib.compress(np.ascontiguousarray(image).tobytes(), 1)


def decode_image(data: bytes) -> np.ndarray:
    """The image of :func:`encode_image`."""
    h, w = np.frombuffer(data[:8], "<u4").tolist()
    return np.frombuffer(zlib.decompress(data[8:]), np.uint8).reshape(h, w, 3)


class RecordingWriter:
    """Collects a run's stream in memory (the images go to disk as they are rendered) and
    writes it at the end (:meth:`save`)."""

    def __init__(self, folder: Path, sides: Sequence[str], grippers: Sequence[str]) -> None:
        self.folder = folder
        self.images = folder / "images"  # made at the first image
        folder.mkdir(parents=True, exist_ok=True)
        self.sides = tuple(sides)
        self.grippers = tuple(grippers)
        self.reads: list[SensorReadings] = []
        self.commands: list[RobotCommand] = []
        # (read, name) -> the truth read then: objects' positions, cameras' (R, c)
        self.objects: dict[str, list[tuple[int, np.ndarray]]] = {}
        self.cameras: dict[str, list[tuple[int, np.ndarray, np.ndarray]]] = {}
        self.images_written = 0
        self._lock = threading.Lock()

    @property
    def read_index(self) -> int:
        """The number of the last read (what the truth and the images read since follow)."""
        return len(self.reads) - 1

    def reading(self, readings: SensorReadings) -> None:
        self.reads.append(readings)

    def command(self, command: RobotCommand) -> None:
        self.commands.append(command)

    def object_position(self, name: str, position: np.ndarray) -> None:
        self.objects.setdefault(name, []).append((self.read_index, np.array(position)))

    def camera_frame(self, camera: str, R: np.ndarray, c: np.ndarray) -> None:
        self.cameras.setdefault(camera, []).append((self.read_index, np.array(R), np.array(c)))

    def capture(
        self, images: Callable[[], Mapping[str, np.ndarray]]
    ) -> Callable[[], Mapping[str, np.ndarray]]:
        """``images``, which also writes them to ``images/`` when it is called (in the thread
        that renders them: a dropped frame is never rendered, and never written)."""
        read = self.read_index

        def record() -> Mapping[str, np.ndarray]:
            rendered = images()
            self.images.mkdir(exist_ok=True)
            for camera, image in rendered.items():
                (self.images / image_name(read, camera)).write_bytes(encode_image(image))
            with self._lock:
                self.images_written += len(rendered)
            return rendered

        return record

    def summary(self) -> dict[str, Any]:
        """``summary.json``'s ``recording``: the folder and what it holds."""
        return {
            "dir": str(self.folder),
            "reads": len(self.reads),
            "commands": len(self.commands),
            "images": self.images_written,
        }

    def save(self, meta: Mapping[str, Any], truth: Mapping[str, np.ndarray]) -> None:
        """Write ``sensors.npz``, ``truth.npz`` (the cameras' true frames per tick) and
        ``recording.json`` (``meta`` with the format and the counts)."""
        arrays = self._sensor_arrays()
        np.savez_compressed(self.folder / "sensors.npz", allow_pickle=False, **arrays)
        np.savez_compressed(self.folder / "truth.npz", allow_pickle=False, **dict(truth))
        info = {
            "format": FORMAT,
            **meta,
            "reads": len(self.reads),
            "commands": len(self.commands),
            "images": self.images_written,
            "sides": list(self.sides),
            "grippers": list(self.grippers),
        }
        (self.folder / "recording.json").write_text(json.dumps(info, indent=1) + "\n")

    def _sensor_arrays(self) -> dict[str, np.ndarray]:
        reads, out = self.reads, {}
        out["read/t"] = np.array([r.t for r in reads], float)
        out["read/encoders/t"] = np.array([r.encoders.t for r in reads], float)
        out["read/encoders/position"] = np.array([r.encoders.position for r in reads], float)
        out["read/encoders/velocity"] = np.array([r.encoders.velocity for r in reads], float)
        for field in ("t", "orientation", "angular_velocity", "linear_acceleration"):
            out[f"read/imu/{field}"] = np.array([getattr(r.imu, field) for r in reads], float)
        # the order of each read's feet (a backend may give them in any order; sums follow it)
        out["read/feet/order"] = np.array(
            [[self.sides.index(s) for s in r.feet] for r in reads], np.int8
        ).reshape(len(reads), -1)
        for side in self.sides:
            for field in ("t", "force", "torque"):
                column = [getattr(r.feet[side], field) for r in reads]
                out[f"read/feet/{side}/{field}"] = np.array(column, float)
        nan3 = np.full(3, np.nan)
        for g in self.grippers:
            readings = [r.grippers[g] for r in reads]
            out[f"read/grippers/{g}/t"] = np.array([x.t for x in readings], float)
            for field in ("position", "effort"):  # (reads, the gripper's joints)
                out[f"read/grippers/{g}/{field}"] = np.array(
                    [getattr(x, field) for x in readings], float
                ).reshape(len(reads), -1)
            wrists = [x.wrist_force for x in readings]
            out[f"read/grippers/{g}/has_wrist"] = np.array([w is not None for w in wrists])
            out[f"read/grippers/{g}/wrist_force"] = np.array(
                [nan3 if w is None else w for w in wrists], float
            ).reshape(len(reads), 3)
        commands = self.commands
        out["command/t"] = np.array([c.t for c in commands], float)
        out["command/joints"] = np.array([c.joints for c in commands], float)
        out["command/rates"] = np.array([c.rates for c in commands], float)
        for g in self.grippers:
            codes = [GRIPPER_CODES[c.grippers.get(g)] for c in commands]
            out[f"command/grippers/{g}"] = np.array(codes, np.int8)
        out["command/support"] = np.array([SUPPORT_CODES[c.support] for c in commands], np.int8)
        out["command/support_foot"] = np.array(
            [FOOT_CODES[c.support_foot] for c in commands], np.int8
        )
        for name, samples in self.objects.items():
            out[f"truth/object/{name}/read"] = np.array([k for k, _ in samples], np.int64)
            out[f"truth/object/{name}/position"] = np.array([p for _, p in samples], float)
        for cam, frames in self.cameras.items():
            out[f"truth/camera/{cam}/read"] = np.array([k for k, _, _ in frames], np.int64)
            out[f"truth/camera/{cam}/rotation"] = np.array([R for _, R, _ in frames], float)
            out[f"truth/camera/{cam}/position"] = np.array([c for _, _, c in frames], float)
        return out


class RecordingPort:
    """A robot port that records what passes through it (:class:`RecordingWriter`)."""

    def __init__(self, port: RobotPort, writer: RecordingWriter) -> None:
        self.port = port
        self.writer = writer

    def read(self) -> SensorReadings:
        readings = self.port.read()
        self.writer.reading(readings)
        return readings

    def capture(self, cameras: Sequence[str]) -> ImageCapture:
        capture = self.port.capture(cameras)
        return ImageCapture(capture.t, self.writer.capture(capture.images))

    def send(self, command: RobotCommand) -> None:
        self.writer.command(command)
        self.port.send(command)


class RecordingBackend:
    """A backend (:class:`runtime.engine.backend.Backend`) that records the truth read of it."""

    def __init__(self, backend: Backend, writer: RecordingWriter) -> None:
        self.backend = backend
        self.writer = writer

    def object_position(self, name: str) -> np.ndarray:
        position = self.backend.object_position(name)
        self.writer.object_position(name, position)
        return position

    def camera_frame(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        R, c = self.backend.camera_frame(camera)
        self.writer.camera_frame(camera, R, c)
        return R, c

    def fell(self) -> bool:
        return self.backend.fell()


@dataclass(frozen=True)
class Recording:
    """A recorded run, read back: its ``meta`` (recording.json), its streams (sensors.npz,
    read-only arrays), its cameras' true frames (truth.npz), its log (log.npz) and summary."""

    run_dir: Path
    meta: Mapping[str, Any]
    streams: Mapping[str, np.ndarray]
    camera_truth: Mapping[str, np.ndarray]
    log: Mapping[str, np.ndarray]
    summary: Mapping[str, Any]

    @property
    def folder(self) -> Path:
        return self.run_dir / RECORDING_DIR

    @property
    def duration(self) -> float:
        """s: the recorded ticks' time (the commands sent, one per tick)."""
        return int(self.meta["commands"]) * float(self.meta["control_dt"])

    @classmethod
    def load(cls, run_dir: Path) -> Recording:
        """Read the recording of the run in ``run_dir``, or :class:`RecordingError` saying
        what is missing."""
        folder = run_dir / RECORDING_DIR
        if not run_dir.is_dir():
            raise RecordingError(f"{run_dir}: not a directory (give a run's directory)")
        if not (run_dir / "summary.json").is_file():
            raise RecordingError(f"{run_dir}: not a run's directory (it has no summary.json)")
        summary = _json(run_dir / "summary.json")
        if not (folder / "recording.json").is_file():
            if summary.get("backend") == "replay":
                of = (summary.get("replay") or {}).get("of")
                raise RecordingError(
                    f"{run_dir}: a replay's directory, and a replay records nothing; replay "
                    f"the run it replayed{f' ({of})' if of else ''}"
                )
            raise RecordingError(
                f"{run_dir}: the run recorded no sensor stream (no {RECORDING_DIR}/"
                "recording.json); run it again without --no-record to replay it"
            )
        meta = _json(folder / "recording.json")
        if meta.get("format") != FORMAT:
            raise RecordingError(
                f"{folder / 'recording.json'}: recording format {meta.get('format')!r}; this "
                f"sotlang replays format {FORMAT}"
            )
        for name in ("sensors.npz", "truth.npz"):
            if not (folder / name).is_file():
                raise RecordingError(f"{folder}: {name} is missing (the recording is incomplete)")
        if not (run_dir / "log.npz").is_file():
            raise RecordingError(f"{run_dir}: log.npz is missing (the run's truth is in it)")
        return cls(
            run_dir,
            meta,
            _read_only(folder / "sensors.npz"),
            _read_only(folder / "truth.npz"),
            _read_only(run_dir / "log.npz"),
            summary,
        )

    def image(self, read: int, camera: str) -> np.ndarray | None:
        """The RGB image (h, w, 3) ``camera`` took after read ``read`` (read-only), or None."""
        path = self.folder / "images" / image_name(read, camera)
        return decode_image(path.read_bytes()) if path.is_file() else None


def _json(path: Path) -> dict[str, Any]:
    """A JSON object of a run directory, or :class:`RecordingError` naming the damage."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise RecordingError(f"{path}: unreadable ({exc}); the run directory is damaged") from None
    if not isinstance(data, dict):
        raise RecordingError(f"{path}: not a JSON object; the run directory is damaged")
    return data


def _read_only(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` file, read-only, or :class:`RecordingError` naming the
    damage (a truncated or foreign file)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise RecordingError(
            f"{path}: unreadable ({type(exc).__name__}: {exc}); the recording is damaged"
        ) from None
    for a in arrays.values():
        a.setflags(write=False)
    return arrays
