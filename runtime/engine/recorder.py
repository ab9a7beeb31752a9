"""The run directory as it is written during a run (DESIGN.md §5.3).

``events.jsonl`` gets each event as it happens (durable at once); the per-tick log goes to
``log.parts/`` in chunks about once per wall second while the run goes on and is merged into
``log.npz`` at the end (:mod:`runtime.io.ticklog`); key images go to ``frames/`` at each stack
event, and the external view with the left camera inset goes to ``video.mp4``.

The recorder holds the directory's claim (:mod:`runtime.io.rundir`): the lock that keeps a
second run out, and the manifest, in which every file is listed before it is written, so that
the next run on the directory replaces exactly this run's files and no one else's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from runtime.engine.recording import RECORDING_DIR, RECORDING_FILES
from runtime.io.events import EventLog
from runtime.io.rundir import RunDirectory
from runtime.io.summary import write_json_atomic
from runtime.io.ticklog import PART_PATTERN, TickLog
from runtime.reports.page import REPORT_FILES
from runtime.reports.plots import FIGURES
from runtime.reports.video import VideoWriter, compose_inset

__all__ = ["RUN_FILES", "Recorder", "claim_run_directory"]

_LOG = "log.npz"
_PARTS = f"log.parts/{PART_PATTERN}"
PLOT_FILES = tuple(f"plots/{name}" for name in FIGURES)
RUN_FILES = (
    "summary.json",
    "summary.json.tmp",
    "events.jsonl",
    _LOG,
    f"{_LOG}.tmp",
    "error.txt",
    "video.mp4",
    *PLOT_FILES,
    *REPORT_FILES,
    *RECORDING_FILES,
)
"""The files of fixed name a run may write (frames/ and log.parts/ hold more)."""


def claim_run_directory(out: Path) -> RunDirectory:
    """Claim ``out`` for a run (:meth:`RunDirectory.claim`): refused if it is a file, cannot
    be written, is being written by another run, or is neither empty nor a previous run's."""
    return RunDirectory.claim(out, RUN_FILES)


class Recorder:
    """Owns the files of one run; :meth:`close` is safe to call more than once."""

    def __init__(self, out: Path, video_fps: float | None, frames: bool) -> None:
        self.out = out
        self.directory = claim_run_directory(out)
        try:
            self.directory.start()  # the previous run's files go; no one else's
            owned = ["events.jsonl", "summary.json", "summary.json.tmp", _LOG, f"{_LOG}.tmp"]
            self.directory.own(*owned, _PARTS, *(["video.mp4"] if video_fps else []))
            self.events = EventLog(out / "events.jsonl")
            self.log = TickLog(out / _LOG)
            self.video = VideoWriter(out / "video.mp4", video_fps) if video_fps else None
            self.frames_dir = out / "frames" if frames else None
            if self.frames_dir is not None:
                self.frames_dir.mkdir(exist_ok=True)
        except BaseException:
            self.directory.release()
            raise
        self.frames_written = 0
        self._closed = False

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
        """Save ``images`` (view name -> RGB) as ``frames/<label>_<view>.png``; never over a
        file this run did not write."""
        if self.frames_dir is None:
            return
        import cv2

        names = [f"frames/{label}_{view}.png" for view in images]
        free = [n for n in names if self.directory.owns(n) or not (self.out / n).exists()]
        self.directory.own(*free)
        for name, image in zip(names, images.values(), strict=True):
            if name in free:
                cv2.imwrite(str(self.out / name), image[:, :, ::-1])
                self.frames_written += 1

    def summary(self, data: dict[str, Any]) -> None:
        write_json_atomic(self.out / "summary.json", data)

    def error(self, text: str) -> None:
        """``error.txt``: the traceback of the error that ended the run."""
        self.directory.own("error.txt")
        (self.out / "error.txt").write_text(text, encoding="utf-8")

    def plots_dir(self) -> Path:
        """``plots/``, its figures owned by this run before they are drawn."""
        self.directory.own(*PLOT_FILES)
        return self.out / "plots"

    def report_dir(self) -> Path:
        """The run directory, ``report.html`` owned by this run before it is written."""
        self.directory.own(*REPORT_FILES)
        return self.out

    def recording_dir(self) -> Path:
        """``recording/``, the run's sensor stream (:mod:`runtime.engine.recording`), its
        files owned by this run before they are written."""
        self.directory.own(*RECORDING_FILES)
        return self.out / RECORDING_DIR

    def save_log(self) -> None:
        """Merge the log into ``log.npz`` (its chunks so far stay readable if this is cut)."""
        self.log.save()

    def close_video(self) -> None:
        if self.video is not None:
            self.video.close()

    def finish(self) -> None:
        """Save the log and close the video (also after a crash or an interrupt); events stay
        open for the outcome's record."""
        try:
            self.save_log()
        finally:
            self.close_video()

    def close(self) -> None:
        """Finish, close the events file and give the directory back; safe to call again."""
        if self._closed:
            return
        self._closed = True
        try:
            self.finish()
        finally:
            self.events.close()
            self.directory.release()

    def release(self) -> None:
        """Close the events file and give the directory back (after :meth:`finish`)."""
        if not self._closed:
            self._closed = True
            self.events.close()
            self.directory.release()
