"""The run's video: the external view with a robot camera's image inset (DESIGN.md §5.3).

Encoded by OpenCV's bundled FFmpeg as MPEG-4 Part 2 (``mp4v``), the codec available without a
system FFmpeg; frames are RGB ``(H, W, 3) uint8`` as MuJoCo renders them.
"""

from __future__ import annotations

from pathlib import Path
from types import TracebackType

import numpy as np

from runtime.errors import MissingDependencyError

__all__ = ["VideoWriter", "compose_inset"]


def compose_inset(main: np.ndarray, inset: np.ndarray | None, scale: float = 0.35) -> np.ndarray:
    """``main`` with ``inset`` resized to ``scale`` of its width in the top-right corner, framed."""
    import cv2

    out = main.copy()
    if inset is None:
        return out
    w = main.shape[1]
    iw = max(8, int(w * scale))
    ih = max(8, int(iw * inset.shape[0] / inset.shape[1]))
    small = cv2.resize(inset, (iw, ih), interpolation=cv2.INTER_AREA)
    x0, y0 = w - iw - 6, 6
    out[y0 - 2 : y0 + ih + 2, x0 - 2 : x0 + iw + 2] = 255
    out[y0 : y0 + ih, x0 : x0 + iw] = small
    return out


class VideoWriter:
    """Append RGB frames to an MP4 file; the size is fixed by the first frame."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path = path
        self.fps = fps
        self.frames = 0
        self._writer: object | None = None

    def add(self, frame: np.ndarray) -> None:
        import cv2

        if self._writer is None:
            h, w = frame.shape[:2]
            writer = cv2.VideoWriter(
                str(self.path), cv2.VideoWriter.fourcc(*"mp4v"), self.fps, (w, h)
            )
            if not writer.isOpened():
                raise MissingDependencyError(
                    f"OpenCV cannot write {self.path} with the mp4v codec; reinstall "
                    "opencv-python-headless (its wheel bundles FFmpeg), or run with --no-video"
                )
            self._writer = writer
        self._writer.write(np.ascontiguousarray(frame[:, :, ::-1]))  # type: ignore[attr-defined]
        self.frames += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.release()  # type: ignore[attr-defined]
            self._writer = None

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
