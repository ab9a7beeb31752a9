"""``camera`` perception: the objects found by colour in the rendered stereo pair.

Each image is converted to HSV once; each object is segmented by its colour's hue
(:mod:`segmentation`); the shared pipeline (:mod:`base`) triangulates and filters.

The detector's own centroid error, ``detector_sigma_px`` = 0.16 px per axis, bounds the error
measured on MuJoCo renders of a 4 cm ball at 1–2 m (320×240, 50° fovy, 4× multisampling, light
from above): 0.07–0.08 px rms across the light and 0.10–0.15 px rms along it (more when the
cameras look down, as Talos's 30°-pitched mount does), mostly a shading bias toward the light
common to both cameras (so it hardly moves the triangulated depth).
tests/runtime/perception/test_segmentation.py keeps the rms below this value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from runtime.perception.base import Perception
from runtime.perception.detection import Detection
from runtime.perception.errors import PerceptionError
from runtime.perception.estimate import ObjectSpec
from runtime.perception.pinhole import CameraView
from runtime.perception.segmentation import SegmentationConfig, segment, to_hsv

__all__ = ["CameraPerception"]


class CameraPerception(Perception):
    """Colour segmentation + stereo triangulation + Kalman filter, on real images."""

    kind = "camera"
    needs_images = True
    detector_sigma_px = 0.16

    def __init__(
        self,
        objects: Sequence[ObjectSpec],
        *,
        segmentation: SegmentationConfig | None = None,
        **options: Any,
    ) -> None:
        flat = [o for o in objects if not o.named_color.segmentable]
        if flat:
            raise PerceptionError(
                "camera perception cannot segment "
                + ", ".join(f"{o.name!r} ({o.color})" for o in flat)
                + " by hue; segmentable colours: "
                + ", ".join(_segmentable())
                + "; or use perception 'oracle'"
            )
        by_color: dict[str, list[str]] = {}
        for o in objects:
            by_color.setdefault(o.color, []).append(o.name)
        shared = {c: names for c, names in by_color.items() if len(names) > 1}
        if shared:
            raise PerceptionError(
                "camera perception finds one blob per colour; these objects share one: "
                + "; ".join(f"{c}: {', '.join(n)}" for c, n in shared.items())
                + " (give them different colours, or use perception 'oracle')"
            )
        self.segmentation = segmentation or SegmentationConfig()
        super().__init__(objects, **options)

    def detect(
        self, views: Sequence[CameraView], truth: Mapping[str, np.ndarray] | None
    ) -> dict[str, tuple[Detection, ...]]:
        hsvs = []
        for v in views:
            if v.image is None:
                raise PerceptionError(
                    f"camera perception: view {v.name!r} has no image; render the cameras "
                    "(or use perception 'oracle')"
                )
            hsvs.append(to_hsv(v.image))
        out = {}
        for name, obj in self.objects.items():
            hue = obj.named_color.hue_deg
            assert hue is not None  # checked in __init__
            out[name] = tuple(segment(hsv, hue, self.segmentation) for hsv in hsvs)
        return out


def _segmentable() -> list[str]:
    from runtime.colors import NAMED_COLORS

    return [n for n, c in NAMED_COLORS.items() if c.segmentable]
