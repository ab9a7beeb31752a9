"""``oracle`` perception: the true positions projected into the cameras, no pixels rendered.

For fast tests and sweeps. Every estimate it makes is labelled ``kind = "oracle"``, so that a
summary never passes it off as vision. The detector is geometric: the centre of the image of the
sphere (:func:`pinhole.sphere_image_center`, what a blob centroid measures) when the sphere is in
front of the camera and its image lies inside the frame (the same visibility rule as the
segmentation's border test); occlusion by other bodies is not modelled. Everything after
detection — dropped frames, pixel noise, triangulation, latency, the Kalman filter — is the
pipeline ``camera`` uses, so noise parameters mean the same thing for both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from runtime.perception.base import Perception
from runtime.perception.detection import Detection
from runtime.perception.errors import PerceptionError
from runtime.perception.pinhole import CameraView

__all__ = ["OraclePerception"]

_STATUS = {"behind": "behind", "outside": "absent", "partial": "partial"}


class OraclePerception(Perception):
    """Geometric projection of the true object positions (labelled ``oracle``)."""

    kind = "oracle"
    needs_images = False
    detector_sigma_px = 0.01  # exact projection; a floor that keeps R positive definite

    def detect(
        self, views: Sequence[CameraView], truth: Mapping[str, np.ndarray] | None
    ) -> dict[str, tuple[Detection, ...]]:
        missing = [n for n in self.objects if truth is None or n not in truth]
        if missing:
            raise PerceptionError(
                f"oracle perception needs the true position of {missing} in observe(t, views, "
                f"truth); got {sorted(truth) if truth else 'none'}"
            )
        assert truth is not None
        out = {}
        for name, obj in self.objects.items():
            p = np.asarray(truth[name], dtype=float)
            out[name] = tuple(_detect(v, p, obj.radius) for v in views)
        return out


def _detect(view: CameraView, p: np.ndarray, radius: float) -> Detection:
    vis, uv, rho = view.sighting(p, radius)  # uv = view.project(p, radius) when visible
    if vis != "visible":
        return Detection.missing(_STATUS[vis])
    return Detection("ok", uv, math.pi * rho * rho, rho)
