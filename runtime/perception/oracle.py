"""``oracle`` perception: the true positions projected into the cameras, no pixels rendered.

For fast tests and sweeps. Every estimate it makes is labelled ``kind = "oracle"``, so that a
summary never passes it off as vision. The detector is geometric: the centre of the image of the
sphere (:func:`pinhole.sphere_image_center`, what a blob centroid measures) when the sphere is in
front of the camera and its image lies inside the frame (the same visibility rule as the
segmentation's border test), :meth:`CameraView.sighting` compiled for all views at once
(:mod:`runtime.perception.sighting_kernel`); occlusion by other bodies is not modelled.
Everything after detection — dropped frames, pixel noise, triangulation, latency, the Kalman
filter — is the pipeline ``camera`` uses, so noise parameters mean the same thing for both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from runtime.perception import sighting_kernel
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

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        sighting_kernel.prepare_kernel()  # loaded now, not at the first camera tick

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
        geo = np.concatenate([v.packed for v in views])  # (15n,)
        out = {}
        for name, obj in self.objects.items():
            p = np.array(truth[name], dtype=float)  # (3,) a writable copy: the kernel's signature
            s = sighting_kernel.sighting_core(geo, p, obj.radius, 1.0).tolist()  # CameraView's
            out[name] = tuple(_detection(*s[4 * i : 4 * i + 4]) for i in range(len(views)))
        return out


def _detection(code: float, u: float, v: float, rho: float) -> Detection:
    """The detection of one view's sighting (:meth:`CameraView.sighting`, compiled)."""
    if code != sighting_kernel.VISIBLE:
        return Detection.missing(_STATUS[sighting_kernel.SIGHTING_STATUSES[int(code)]])
    return Detection("ok", np.array([u, v]), math.pi * rho * rho, rho)
