"""The key frames and the video of a run, as JPEG images a page can embed (``data:`` URIs).

Browsers play neither MPEG-4 Part 2 (``video.mp4``'s ``mp4v``, the codec OpenCV's bundled
FFmpeg can write) nor anything else OpenCV could write quickly enough here (VP8 takes about 30 ms
a frame, VP9 five times that), so the page does not embed the file: it embeds the video's
frames as JPEG images, decoded from ``video.mp4`` and shown by the page's script at the time
of its cursor (the frames were taken every 1/fps s of simulated time from t = 0, so frame k is
the view at t = k/fps), and links to ``video.mp4`` beside it for a media player. A video too
large for :data:`VIDEO_BUDGET` is embedded at a lower rate (every 2nd or 3rd frame); past that
it is linked only, and the page says so.
"""

from __future__ import annotations

import base64
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "FRAMES_BUDGET",
    "JPEG_QUALITY",
    "VIDEO_BUDGET",
    "KeyFrame",
    "VideoFrames",
    "key_frames",
    "video_frames",
]

VIDEO_BUDGET = 12_000_000
"""Bytes of JPEG at most for the video's frames (a third more once base64-encoded): with the
rest of the page, under 20 MB."""
FRAMES_BUDGET = 3_000_000
"""Bytes of JPEG at most for the key frames; past it the later ones are listed, not shown."""
JPEG_QUALITY = 70
_MAX_STRIDE = 3  # below a third of the video's rate, the frames are too far apart to follow
_KEY_NAME = re.compile(r"^t(?P<t>\d+(?:\.\d+)?)s_(?P<label>.+)_(?P<view>[^_]+)\.png$")


@dataclass(frozen=True)
class KeyFrame:
    """One key image (``frames/t005.67s_tick01134_external.png``): its time (s), its label, the
    view (``external``, ``left``), and the JPEG (empty past the budget)."""

    path: str  # relative to the run directory
    t: float | None
    label: str
    view: str
    jpeg: bytes = b""

    def jsonable(self) -> dict[str, Any]:
        return {
            "path": self.path,
            "t": self.t,
            "label": self.label,
            "view": self.view,
            "src": _data_uri(self.jpeg) if self.jpeg else None,
        }


@dataclass(frozen=True)
class VideoFrames:
    """The video as the page shows it: ``frames`` (JPEG) every ``stride``-th frame of a video at
    ``fps``, or none and ``why`` (too large, unreadable, absent)."""

    fps: float = 0.0
    stride: int = 1
    width: int = 0
    height: int = 0
    total: int = 0  # frames in the file
    frames: list[bytes] = field(default_factory=list)
    why: str | None = None  # why the frames are not embedded (None when they are)

    @property
    def size(self) -> int:
        return sum(len(f) for f in self.frames)

    def jsonable(self) -> dict[str, Any]:
        return {
            "fps": self.fps,
            "stride": self.stride,
            "width": self.width,
            "height": self.height,
            "total": self.total,
            "why": self.why,
            "frames": [base64.b64encode(f).decode("ascii") for f in self.frames],
        }


def _data_uri(jpeg: bytes) -> str:
    return "data:image/jpeg;base64," + base64.b64encode(jpeg).decode("ascii")


def _jpeg(image: Any, quality: int = JPEG_QUALITY) -> bytes:
    import cv2

    ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
    return bytes(buf) if ok else b""


def key_frames(run_dir: Path, budget: int = FRAMES_BUDGET) -> list[KeyFrame]:
    """The run's ``frames/*.png`` in time order, as JPEG while they fit in ``budget`` bytes."""
    import cv2

    folder = run_dir / "frames"
    found = sorted(folder.glob("*.png")) if folder.is_dir() else []
    out, used = [], 0
    for path in found:
        m = _KEY_NAME.match(path.name)
        t = float(m["t"]) if m else None
        label, view = (m["label"], m["view"]) if m else (path.stem, "")
        jpeg = b""
        if used < budget:
            image = cv2.imread(str(path), cv2.IMREAD_COLOR)
            jpeg = _jpeg(image, 85) if image is not None else b""
            if used + len(jpeg) > budget:
                jpeg = b""
            used += len(jpeg)
        out.append(KeyFrame(f"frames/{path.name}", t, label, view, jpeg))
    return sorted(out, key=lambda k: (k.t is None, k.t or 0.0, k.path))


def video_frames(path: Path, budget: int = VIDEO_BUDGET) -> VideoFrames:
    """The frames of ``path`` as JPEG within ``budget`` bytes: every frame, or every 2nd or 3rd
    (its size estimated from the first frames); none, with the reason, if even that is larger."""
    import cv2

    if not path.is_file():
        return VideoFrames(why="the run has no video (--no-video)")
    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            return VideoFrames(why=f"OpenCV cannot read {path.name}")
        fps = float(capture.get(cv2.CAP_PROP_FPS)) or 15.0
        total = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        width = int(capture.get(cv2.CAP_PROP_FRAME_WIDTH))
        height = int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT))
        frames: list[bytes] = []
        stride, used, k = 1, 0, 0

        def refused(megabytes: float) -> VideoFrames:
            return VideoFrames(
                fps,
                stride,
                width,
                height,
                total,
                why=f"its frames would take about {megabytes:.0f} MB, more than the "
                f"{budget / 1e6:.0f} MB a page may hold for them",
            )

        while True:
            ok, image = capture.read()
            if not ok:
                break
            if k % stride == 0:
                jpeg = _jpeg(image)
                frames.append(jpeg)
                used += len(jpeg)
            if k == 4 and total > 0:  # five frames in: the size of the whole, estimated
                estimate = used / 5 * total
                stride = max(1, math.ceil(estimate / budget))
                if stride > _MAX_STRIDE:
                    return refused(estimate / 1e6)
                frames = frames[::stride]
                used = sum(len(f) for f in frames)
            if used > budget:  # the estimate was short
                return refused(used / len(frames) * max(total, k + 1) / 1e6)
            k += 1
        if not frames:
            return VideoFrames(fps, why=f"{path.name} has no frame OpenCV can read")
        return VideoFrames(fps, stride, width, height, k, frames)
    finally:
        capture.release()
