"""What perception tells the rest of the runtime: the objects to look for, and their estimates."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from runtime.colors import NAMED_COLORS, NamedColor
from runtime.perception.deferred import deferrable
from runtime.perception.errors import PerceptionError
from runtime.perception.pinhole import CameraView

__all__ = ["ESTIMATE_STATUSES", "ObjectEstimate", "ObjectSpec"]

# "unseen": never measured, no prior; "prior": only the mission's starting position; "tracking":
# measured in the latest delivered frame; "coasting": not in the latest frame, predicted; "lost":
# no accepted measurement for more than the tracker's ``lost_after`` (still predicted with the
# constant-velocity model, its covariance growing; the next measurement restarts the track);
# "held": in a gripper, carried with the hand (runtime.perception.held).
ESTIMATE_STATUSES = ("unseen", "prior", "tracking", "coasting", "lost", "held")


@dataclass(frozen=True)
class ObjectSpec:
    """An object to find: its name, colour name (:data:`runtime.colors.NAMED_COLORS`), radius (m)
    and optionally a prior world position (m) used until it is first seen."""

    name: str
    color: str
    radius: float
    prior: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.color not in NAMED_COLORS:
            raise PerceptionError(
                f"object {self.name!r}: unknown colour {self.color!r}; "
                f"colours: {', '.join(NAMED_COLORS)}"
            )
        if not (math.isfinite(self.radius) and self.radius > 0.0):
            raise PerceptionError(
                f"object {self.name!r}: radius must be a positive length (m), got {self.radius!r}"
            )
        if self.prior is not None and len(self.prior) != 3:
            raise PerceptionError(
                f"object {self.name!r}: prior must be (x, y, z) m, got {self.prior!r}"
            )

    @property
    def named_color(self) -> NamedColor:
        return NAMED_COLORS[self.color]


@dataclass(frozen=True)
class ObjectEstimate:
    """The estimate of one object at control time ``t`` (s), world frame unless stated.

    ``kind`` says which perception made it ("camera" or "oracle"): summaries must show it.
    ``pixels`` maps each camera to the centroid measured in the latest delivered frame (NaN when
    the object was not detected there); ``frame_t`` is that frame's capture time (NaN before the
    first one); ``seen`` is true when that frame gave a measurement the filter used.
    """

    kind: str
    name: str
    t: float
    status: str  # one of ESTIMATE_STATUSES
    seen: bool
    position: np.ndarray  # (3,) m (NaN when "unseen")
    velocity: np.ndarray  # (3,) m/s
    covariance: np.ndarray  # (6, 6) of (position, velocity)
    pixels: Mapping[str, np.ndarray]  # camera -> (2,) px
    frame_t: float  # s
    last_seen: float  # s, capture time of the last accepted measurement (-inf if none)

    @property
    def valid(self) -> bool:
        """Whether there is an estimate at all (a prior counts)."""
        return bool(np.all(np.isfinite(self.position)))

    def detected(self, camera: str) -> bool:
        """Whether the latest delivered frame of ``camera`` contained the object."""
        px = self.pixels.get(camera)
        return px is not None and bool(np.all(np.isfinite(px)))

    def position_in(self, rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Position (3,) in a frame of world pose (rotation (3, 3), position (3,)): Rᵀ(p − o)."""
        return np.asarray(rotation).T @ (self.position - np.asarray(position))

    def velocity_in(
        self,
        rotation: np.ndarray,
        position: np.ndarray,
        linear_velocity: np.ndarray | None = None,
        angular_velocity: np.ndarray | None = None,
    ) -> np.ndarray:
        """Velocity (3,) relative to a moving frame, in its axes: Rᵀ(v − v_o − ω × (p − o)).

        ``linear_velocity`` (m/s) and ``angular_velocity`` (rad/s) of the frame are in the world.
        """
        v = self.velocity.copy()
        if linear_velocity is not None:
            v -= np.asarray(linear_velocity)
        if angular_velocity is not None:
            v -= np.cross(np.asarray(angular_velocity), self.position - np.asarray(position))
        return np.asarray(rotation).T @ v

    def covariance_in(self, rotation: np.ndarray) -> np.ndarray:
        """Position covariance (3, 3) in the axes of a frame of world orientation ``rotation``."""
        R = np.asarray(rotation)
        return R.T @ self.covariance[:3, :3] @ R

    def normalized_in(self, view: CameraView) -> np.ndarray:
        """Normalised image coordinates (x, y) = (X/Z, Y/Z) (2,) in ``view``; NaN if Z ≤ 0."""
        X, Y, Z = view.to_camera(self.position)
        if not Z > 0.0:
            return np.full(2, np.nan)
        return np.array([X / Z, Y / Z])

    def pixel_in(self, view: CameraView) -> np.ndarray:
        """Pixel (2,) of the estimated centre in ``view`` (pinhole); NaN if behind the camera."""
        xy = self.normalized_in(view)
        return view.pixel_of_normalized(xy) if np.all(np.isfinite(xy)) else xy


deferrable(ObjectEstimate, "velocity")  # a held object's, computed when first read
deferrable(ObjectEstimate, "covariance")  # a prediction's, computed when first read
