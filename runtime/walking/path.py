"""Centre-line paths in the ground plane: chains of straight and circular segments.

A path starts at a pose (x, y, yaw) and is a chain of segments of constant curvature κ (1/m; κ > 0
turns left, κ = 0 is straight). Along a segment of curvature κ from (x₀, y₀, θ₀)::

    θ(s) = θ₀ + κ s
    x(s) = x₀ + (sin θ(s) − sin θ₀)/κ,   y(s) = y₀ − (cos θ(s) − cos θ₀)/κ     (κ ≠ 0)

Footsteps are placed along the centre line (:mod:`runtime.walking.plans`). :func:`dubins_path`
joins the origin to a goal pose with a shortest curve-straight-curve Dubins word (LSL, RSR, LSR,
RSL; Dubins 1957) of a given turning radius: one of LSL or RSR always exists, so a path is always
found (the CCC words, shorter only for goals within about four radii, are not used).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from runtime.walking.errors import PlanError

__all__ = ["Path", "Pose2D", "Segment", "dubins_path", "wrap_angle"]

TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """The angle a (rad) wrapped to [−π, π)."""
    return (a + math.pi) % TWO_PI - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A pose in the ground plane: position (m) and heading yaw (rad) about the vertical."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def compose(self, local: Pose2D) -> Pose2D:
        """This pose followed by ``local`` (expressed in this pose's frame)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            self.x + c * local.x - s * local.y,
            self.y + s * local.x + c * local.y,
            self.yaw + local.yaw,
        )

    def relative(self, other: Pose2D) -> Pose2D:
        """``other`` (same frame as this pose) expressed in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = other.x - self.x, other.y - self.y
        return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(other.yaw - self.yaw))

    def offset(self, lateral: float) -> Pose2D:
        """The pose moved by ``lateral`` (m) along its left normal."""
        return self.compose(Pose2D(0.0, lateral, 0.0))

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])  # (2,)


@dataclass(frozen=True)
class Segment:
    """A piece of path: arc length (m) at constant curvature (1/m, positive turning left)."""

    length: float
    curvature: float = 0.0

    def end(self, start: Pose2D, s: float) -> Pose2D:
        """The pose reached after arc length s (m) from ``start``: a chord of length
        2 sin(φ/2)/κ at heading θ₀ + φ/2, φ = κs (the stable form of the formula above)."""
        phi = self.curvature * s
        half = 0.5 * phi
        chord = (
            s * (1.0 - half * half / 6.0)
            if abs(half) < 1e-4
            else 2.0 * math.sin(half) / self.curvature
        )
        heading = start.yaw + half
        return Pose2D(
            start.x + chord * math.cos(heading),
            start.y + chord * math.sin(heading),
            start.yaw + phi,
        )


@dataclass(frozen=True)
class Path:
    """A chain of segments from ``start``; :meth:`pose` samples it by arc length."""

    segments: tuple[Segment, ...]
    start: Pose2D = Pose2D()

    @property
    def length(self) -> float:
        return float(sum(seg.length for seg in self.segments))

    @property
    def max_curvature(self) -> float:
        return max((abs(seg.curvature) for seg in self.segments if seg.length > 0), default=0.0)

    @property
    def first_turn(self) -> float:
        """Sign of the first non-zero curvature (+1 left, −1 right, 0 straight)."""
        for seg in self.segments:
            if seg.length > 0 and seg.curvature != 0:
                return math.copysign(1.0, seg.curvature)
        return 0.0

    def pose(self, s: float) -> Pose2D:
        """The centre-line pose at arc length s (m), clamped to [0, length]."""
        return self.pose_and_curvature(s)[0]

    def pose_and_curvature(self, s: float) -> tuple[Pose2D, float]:
        """The centre-line pose and the curvature (1/m) at arc length s (m), clamped."""
        s = min(max(s, 0.0), self.length)
        here = self.start
        for seg in self.segments:
            if s <= seg.length:
                return seg.end(here, s), seg.curvature
            here, s = seg.end(here, seg.length), s - seg.length
        return here, (self.segments[-1].curvature if self.segments else 0.0)

    def in_frame(self, start: Pose2D) -> Path:
        """The same path starting from ``start`` (its start frame moved there)."""
        return Path(self.segments, start.compose(self.start))


def dubins_path(goal: Pose2D, radius: float) -> Path:
    """The shortest CSC Dubins path from the origin (heading +x) to ``goal`` with turning radius
    ``radius`` (m)."""
    if not radius > 0.0:
        raise PlanError(f"turning radius must be positive, got {radius!r} m")
    best: tuple[float, tuple[Segment, ...]] | None = None
    for first in (1.0, -1.0):
        for last in (1.0, -1.0):
            word = _csc(goal, radius, first, last)
            if word is not None:
                total = sum(seg.length for seg in word)
                if best is None or total < best[0] - 1e-12:
                    best = (total, word)
    assert best is not None  # LSL and RSR always exist
    return Path(tuple(seg for seg in best[1] if seg.length > 0.0))


def _csc(goal: Pose2D, r: float, first: float, last: float) -> tuple[Segment, ...] | None:
    """The word (turn ``first``, straight, turn ``last``); turn +1 is left, −1 right."""
    c1 = np.array([0.0, first * r])  # centre of the first circle (start at the origin, yaw 0)
    c2 = goal.xy + last * r * np.array([-math.sin(goal.yaw), math.cos(goal.yaw)])
    d = c2 - c1
    dist, alpha = float(np.hypot(*d)), math.atan2(d[1], d[0])
    if first == last:  # outer tangent, parallel to the line of centres
        straight, psi = dist, alpha
    else:  # inner tangent; exists when the circles do not overlap
        if dist < 2.0 * r:
            return None
        straight = math.sqrt(dist * dist - 4.0 * r * r)
        psi = alpha + first * math.atan2(2.0 * r, straight)
    a1 = (first * psi) % TWO_PI  # turning angle on the first circle, ≥ 0
    a2 = (last * (goal.yaw - psi)) % TWO_PI
    return (
        Segment(r * a1, first / r),
        Segment(straight, 0.0),
        Segment(r * a2, last / r),
    )
