"""What one camera frame says about one object: a pixel and how far to trust it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DETECTION_STATUSES", "Detection"]

# "ok": usable; "absent": no blob / not in the image; "small": blob below the minimum area;
# "partial": the blob touches the image border (its centroid is biased); "irregular": the blob
# is not the ellipse a sphere makes (occluded or merged with something); "occluded": the blob
# fills too little of its enclosing circle (something in front bites into it: a gripper closing
# in); "behind": the object is behind the camera (oracle only).
DETECTION_STATUSES = ("ok", "absent", "small", "partial", "irregular", "occluded", "behind")


@dataclass(frozen=True)
class Detection:
    """An object in one image: ``pixel`` (2,) (u, v) in pixels (NaN unless ``status`` is "ok"),
    the blob's area (px²) and equivalent radius sqrt(area/π) (px), NaN when there is no blob."""

    status: str
    pixel: np.ndarray  # (2,) px
    area_px: float = float("nan")
    radius_px: float = float("nan")

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @staticmethod
    def missing(status: str = "absent") -> Detection:
        return Detection(status, np.full(2, np.nan))

    def with_pixel(self, pixel: np.ndarray) -> Detection:
        return Detection(self.status, pixel, self.area_px, self.radius_px)
