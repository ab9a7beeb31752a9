"""Colour segmentation of a sphere in an RGB image (OpenCV), to a sub-pixel centroid.

Pipeline, per image and object colour:

1. RGB → HSV once per image (``COLOR_RGB2HSV_FULL``: hue on 0–255 for 0–360°, finer than the
   default 0–180).
2. Threshold: circular hue distance to the colour's hue ≤ ``hue_tolerance_deg`` (a lookup table,
   so red's wrap-around at 0° costs nothing), saturation ≥ ``min_saturation`` and value ≥
   ``min_value``. The grey robot and floor have (almost) no saturation, so the saturation floor
   rejects them whatever their brightness; the value floor rejects near-black pixels whose hue is
   noise. Hue is invariant to shading under white light, and mixing with a grey background (the
   anti-aliased rim) keeps the hue and scales the chroma, so the rim pixels that pass are those
   with coverage above ≈ 1/3.
3. Morphological opening (removes isolated pixels), 8-connected components, the largest kept.
4. Holes filled (a specular highlight is desaturated and would be missing), then image moments of
   the filled blob: centroid (m10/m00, m01/m00) + 0.5 (pixel centres), area m00, and the axis
   ratio √(λ1/λ2) of the second central moments.
5. Validity: area < ``min_area_px`` → "small"; bounding box within ``border_px`` of the image edge
   → "partial" (part of the ball is cut off, the centroid is biased inward); axis ratio above
   ``max_axis_ratio`` → "irregular" (a sphere images as an ellipse of ratio 1/cos θ ≤ 1.2 here,
   so a larger one is occluded or merged with another blob); area below ``min_fill`` of its
   minimum enclosing circle (its radius plus half a pixel) → "occluded": a whole disc fills
   0.85–0.91 of it at 0.6–2.5 m; a plate biting into a ball at 1 m brings the fill to 0.79 when
   the centroid is 1.4 px off, far beyond the detector's 0.16 px, and a stereo pair of such
   blobs triangulates centimetres off, which the filter would take for motion (the gripper
   closing in on the ball). Only "ok" detections are used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from runtime.perception.detection import Detection
from runtime.perception.errors import PerceptionError

__all__ = ["SegmentationConfig", "color_mask", "segment", "to_hsv"]


@dataclass(frozen=True)
class SegmentationConfig:
    """Thresholds of :func:`segment`. Saturation and value are fractions of full scale."""

    hue_tolerance_deg: float = 12.0  # half-width of the hue band, degrees
    min_saturation: float = 0.40  # [0, 1]
    min_value: float = 0.12  # [0, 1]
    min_area_px: float = 12.0  # px², below: "small"
    max_axis_ratio: float = 1.8  # above: "irregular"
    open_px: int = 3  # side of the opening's kernel, 1 disables it
    border_px: int = 1  # a blob this close to the edge is "partial"
    min_fill: float = 0.8  # area / area of the minimum enclosing circle, below: "occluded"

    def __post_init__(self) -> None:
        checks = {
            "hue_tolerance_deg": 0.0 < self.hue_tolerance_deg < 90.0,
            "min_saturation": 0.0 <= self.min_saturation < 1.0,
            "min_value": 0.0 <= self.min_value < 1.0,
            "min_area_px": self.min_area_px >= 1.0,
            "max_axis_ratio": self.max_axis_ratio >= 1.0,
            "open_px": self.open_px >= 1,
            "border_px": self.border_px >= 0,
            "min_fill": 0.0 <= self.min_fill < 1.0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise PerceptionError(
                f"segmentation: invalid {', '.join(f'{k}={getattr(self, k)!r}' for k in bad)}; "
                "expected 0 < hue_tolerance_deg < 90, saturation and value in [0, 1), "
                "min_area_px ≥ 1, max_axis_ratio ≥ 1, open_px ≥ 1, border_px ≥ 0, "
                "min_fill in [0, 1)"
            )


def to_hsv(image: np.ndarray) -> np.ndarray:
    """HSV (h, w, 3) uint8 of an RGB image (h, w, 3) uint8; hue 0–255 spans 0–360°."""
    return cv2.cvtColor(image, cv2.COLOR_RGB2HSV_FULL)


@lru_cache(maxsize=64)
def _hue_table(hue_deg: float, tolerance_deg: float) -> np.ndarray:
    """Lookup table (256,) uint8: 255 where the circular hue distance is within tolerance."""
    h = np.arange(256) * (360.0 / 256.0)
    d = np.abs((h - hue_deg + 180.0) % 360.0 - 180.0)
    table = np.where(d <= tolerance_deg, 255, 0).astype(np.uint8)
    table.setflags(write=False)
    return table


def color_mask(hsv: np.ndarray, hue_deg: float, config: SegmentationConfig) -> np.ndarray:
    """Binary mask (h, w) uint8 (0 or 255) of the pixels of the colour of hue ``hue_deg``."""
    hue_ok = cv2.LUT(hsv[:, :, 0], _hue_table(float(hue_deg), config.hue_tolerance_deg))
    lo = np.array([0, math.ceil(255 * config.min_saturation), math.ceil(255 * config.min_value)])
    sv_ok = cv2.inRange(hsv, lo, np.array([255, 255, 255]))
    mask = cv2.bitwise_and(hue_ok, sv_ok)
    if config.open_px > 1:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (config.open_px, config.open_px))
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    return mask


def segment(hsv: np.ndarray, hue_deg: float, config: SegmentationConfig) -> Detection:
    """The largest blob of hue ``hue_deg`` in ``hsv`` (h, w, 3): centroid, area, validity."""
    mask = color_mask(hsv, hue_deg, config)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 1:
        return Detection.missing("absent")
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    x, y, w, h = (int(stats[k, i]) for i in range(4))
    blob = (labels[y : y + h, x : x + w] == k).astype(np.uint8)
    contours, _ = cv2.findContours(blob, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(blob, contours, -1, 1, thickness=cv2.FILLED)
    m = cv2.moments(blob, binaryImage=True)
    area = float(m["m00"])
    pixel = np.array([x + m["m10"] / area + 0.5, y + m["m01"] / area + 0.5])  # (2,) px
    radius = math.sqrt(area / math.pi)
    status = _status(m, (x, y, w, h), hsv.shape, config)
    if status == "ok" and config.min_fill > 0.0:
        _, enclosing = cv2.minEnclosingCircle(max(contours, key=len))
        if area < config.min_fill * math.pi * (enclosing + 0.5) ** 2:  # + half a pixel's rim
            status = "occluded"
    return Detection(status, pixel if status == "ok" else np.full(2, np.nan), area, radius)


def _status(
    m: dict[str, float],
    box: tuple[int, int, int, int],
    shape: tuple[int, ...],
    config: SegmentationConfig,
) -> str:
    x, y, w, h = box
    height, width = shape[0], shape[1]
    b = config.border_px
    if m["m00"] < config.min_area_px:
        return "small"
    if x < b or y < b or x + w > width - b or y + h > height - b:
        return "partial"
    a, c, d = m["mu20"], m["mu02"], m["mu11"]  # central moments
    root = math.sqrt(0.25 * (a - c) ** 2 + d * d)
    lam_max, lam_min = 0.5 * (a + c) + root, 0.5 * (a + c) - root
    if lam_min <= 0.0 or math.sqrt(lam_max / lam_min) > config.max_axis_ratio:
        return "irregular"
    return "ok"
