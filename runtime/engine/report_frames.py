"""What a run shows of itself while it runs: the video and the key frames (:class:`ReportFrames`).

The video (``video.mp4``) is the external view at ``video_fps`` with, inset, the first camera's
image of the last frame the filter received; the key frames (paper Figs. 6–7) are the external
view and that camera at the start, at each stack change and at the end. Both are rendered from
snapshots of the scene, in a worker of their own when the run has one (they never wait for the
control loop, nor it for them), and handed to the sinks :attr:`ReportFrames.on_video` and
:attr:`ReportFrames.on_frames` (the run directory's recorder) in order.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from runtime.engine.frames import REPORTS_BACKLOG, key_views, write_key_frames, write_video_frame
from runtime.sim.camera_worker import CameraWorker
from runtime.sim.simulation import Simulation

__all__ = ["ReportFrames"]


class ReportFrames:
    """The video at ``video_fps`` (None: no video) and the key frames (``frames``) of ``sim``,
    its camera ``inset`` in both; rendered in a worker of their own with ``thread``."""

    def __init__(
        self,
        sim: Simulation,
        inset: str,
        video_fps: float | None,
        frames: bool,
        thread: bool,
    ) -> None:
        self.sim = sim
        self.inset = inset
        self.video_fps = video_fps
        self.frames = frames
        self._views = key_views(inset)
        self._next_video = 0.0  # s
        self._worker = CameraWorker(sim, "reports") if thread else None
        self.on_frames: Callable[[str, dict[str, np.ndarray]], None] = lambda label, imgs: None
        self.on_video: Callable[[np.ndarray, np.ndarray | None], None] = lambda ext, inset: None

    def start(self) -> None:
        """The worker's OpenGL context now, not in the loop."""
        if self._worker is not None:
            self._worker.start(self._views)

    def video(self, t: float, inset: np.ndarray | None) -> None:
        """A video frame if one is due at ``t`` (s): the external view with ``inset`` (the
        image the filter last received; None: rendered with it, perception rendering none)."""
        if self.video_fps is None or t + 1e-9 < self._next_video:
            return
        self._next_video += 1.0 / self.video_fps
        worker = self._worker
        if worker is None:
            image = inset if inset is not None else self.sim.render(self.inset)
            self.on_video(self.sim.render_external(), image)
            return
        worker.throttle(REPORTS_BACKLOG)
        images = worker.grab(("external",) if inset is not None else self._views)
        worker.submit(write_video_frame, self.on_video, images, inset, self.inset)

    def key_frames(self, label: str) -> None:
        """The key frames of now to ``on_frames`` under ``label``: rendered from a snapshot and
        written by the worker when there is one, else at once."""
        if not self.frames:
            return
        worker = self._worker
        if worker is None:
            self.on_frames(label, self.key_images())
            return
        worker.throttle(REPORTS_BACKLOG)
        grabbed = worker.grab(self._views)
        worker.submit(write_key_frames, self.on_frames, label, grabbed)

    def key_images(self) -> dict[str, np.ndarray]:
        """The external view and the inset camera's image now (paper Figs. 6–7)."""
        return {"external": self.sim.render_external(), self.inset: self.sim.render(self.inset)}

    def close(self) -> None:
        """Stop the worker, once the frames it holds are written."""
        if self._worker is not None:
            self._worker.shutdown()
            self._worker = None
