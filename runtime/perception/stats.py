"""What happened to a perception's frames, counted for the run's summary.

Frames are counted when captured (and dropped) by :meth:`Perception.observe`, and their stereo
outcome when **delivered** to the filter, on the control thread: a frame still in the camera
worker when the run ends then counts in neither the threaded nor the inline mode, so the counts,
like every result, do not depend on where the work ran.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from runtime.perception.detection import Detection
from runtime.perception.held import HELD_OUTCOMES
from runtime.perception.stereo import StereoPoint

__all__ = ["FrameCounts"]


class FrameCounts:
    """Per perception: frames captured and dropped; per object: in how many delivered frames
    both, one or no camera saw it, why triangulations were rejected, and what the measurements
    of a held object did (:data:`runtime.perception.held.HELD_OUTCOMES`)."""

    def __init__(self, objects: Iterable[str]) -> None:
        names = list(objects)
        self.frames = self.dropped = 0
        self._stereo = {n: dict.fromkeys(("both", "one", "none"), 0) for n in names}
        self._rejected: dict[str, dict[str, int]] = {n: {} for n in names}
        self._held = {n: dict.fromkeys(HELD_OUTCOMES, 0) for n in names}

    def captured(self, dropped: bool) -> None:
        self.frames += 1
        self.dropped += dropped

    def delivered(
        self, name: str, detections: Sequence[Detection], point: StereoPoint | None
    ) -> None:
        """A delivered frame's detections of ``name`` (one per camera; none for a dropped
        frame) and its stereo point."""
        ok = [d.ok for d in detections]
        if not ok:
            return
        self._stereo[name]["both" if all(ok) else "one" if any(ok) else "none"] += 1
        if point is not None and not point.ok:
            rejected = self._rejected[name]
            rejected[point.status] = rejected.get(point.status, 0) + 1

    def held(self, name: str, outcome: str) -> None:
        self._held[name][outcome] += 1

    def objects(self, tracks: Mapping[str, dict[str, int]]) -> dict[str, Any]:
        """The summary's ``objects`` entry, with each object's track counts ``tracks``."""
        return {
            n: {
                "stereo": dict(self._stereo[n]),
                "rejected": dict(self._rejected[n]),
                "track": track,
                "held": dict(self._held[n]),
            }
            for n, track in tracks.items()
        }
