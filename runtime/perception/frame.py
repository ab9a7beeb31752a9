"""One camera tick's result for all objects, as it waits in the perception's delay line.

:class:`runtime.perception.base.Perception` makes one :class:`Frame` per captured stereo pair
(detections, triangulated points, the objects only one camera saw) and delivers it to the
filters ``latency`` seconds after its capture time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from runtime.perception.detection import Detection
from runtime.perception.pinhole import CameraView
from runtime.perception.stereo import StereoPoint

__all__ = ["Frame", "monocular_points"]


@dataclass(frozen=True)
class Frame:
    """One camera tick's result for all objects, waiting in the delay line."""

    t: float
    dropped: bool
    detections: Mapping[str, tuple[Detection, ...]] = field(default_factory=dict)
    points: Mapping[str, StereoPoint | None] = field(default_factory=dict)
    # the object's image point in the only camera that saw it: (that view, pixel (2,))
    monocular: Mapping[str, tuple[CameraView, np.ndarray]] = field(default_factory=dict)


def monocular_points(
    views: Sequence[CameraView], found: Mapping[str, tuple[Detection, ...]]
) -> dict[str, tuple[CameraView, np.ndarray]]:
    """The objects seen by exactly one camera, with that view and the image point there."""
    out = {}
    for name, dets in found.items():
        seen = [i for i, d in enumerate(dets) if d.ok]
        if len(seen) == 1:
            out[name] = (views[seen[0]], dets[seen[0]].pixel)
    return out
