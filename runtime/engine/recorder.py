"""The run directory as it is written during a run (DESIGN.md §5.3).

``events.jsonl`` gets each event as it happens (durable at once), ``log.npz`` is checkpointed
every few seconds of wall time and saved at the end, key images go to ``frames/`` at each stack
event, and the external view with the left camera inset goes to ``video.mp4``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from runtime.io.events import EventLog
from runtime.io.summary import write_json_atomic
from runtime.io.ticklog import TickLog
from runtime.reports.video import VideoWriter, compose_inset

__all__ = ["Recorder"]


class Recorder:
    """Owns the files of one run; :meth:`close` is safe to call more than once."""

    def __init__(self, out: Path, video_fps: float | None, frames: bool) -> None:
        self.out = out
        out.mkdir(parents=True, exist_ok=True)
        for stale in ("events.jsonl", "log.npz", "summary.json", "video.mp4", "error.txt"):
            (out / stale).unlink(missing_ok=True)
        self.events = EventLog(out / "events.jsonl")
        self.log = TickLog(out / "log.npz")
        self.video = VideoWriter(out / "video.mp4", video_fps) if video_fps else None
        self.frames_dir = out / "frames" if frames else None
        for folder in (out / "frames", out / "plots"):  # a previous run's images would mislead
            for stale_image in folder.glob("*.png"):
                stale_image.unlink()
        if self.frames_dir is not None:
            self.frames_dir.mkdir(exist_ok=True)
        self.frames_written = 0

    def event(self, record: dict[str, Any]) -> None:
        self.events.write(record)

    def tick(self, row: dict[str, Any]) -> None:
        """Append one row dict to the log and checkpoint it (a row listener's way; an engine
        writes its rows into :attr:`log` in place when it is the engine's ``log``)."""
        self.log.append(row)
        self.log.checkpoint()

    def video_frame(self, external: np.ndarray, inset: np.ndarray | None) -> None:
        if self.video is not None:
            self.video.add(compose_inset(external, inset))

    def key_frames(self, label: str, images: dict[str, np.ndarray]) -> None:
        """Save ``images`` (view name -> RGB) as ``frames/<label>_<view>.png``."""
        if self.frames_dir is None:
            return
        import cv2

        for view, image in images.items():
            cv2.imwrite(str(self.frames_dir / f"{label}_{view}.png"), image[:, :, ::-1])
            self.frames_written += 1

    def summary(self, data: dict[str, Any]) -> None:
        write_json_atomic(self.out / "summary.json", data)

    def finish(self) -> None:
        """Save the log and close the video (also after a crash or an interrupt); events stay
        open for the outcome's record."""
        try:
            self.log.save()
        finally:
            if self.video is not None:
                self.video.close()

    def close(self) -> None:
        """Finish, then close the events file; safe to call more than once."""
        try:
            self.finish()
        finally:
            self.events.close()
