"""The ZMP reference of a footstep plan, with smooth shifts during double support.

The reference rests at the *rest point* of the double support during the initial hold: midway
between the soles, moved by ``rest_offset`` (the offset of the robot's CoM from that midpoint at
rest in its initial posture, in the feet's frame; 5.6 mm forward and 1.4 mm left on Talos at
half-sitting), so that the preview starts exactly at rest. It moves to the stance foot during
the double support that precedes each swing, stays there during the swing (the single support),
and after the last step moves back to the rest point of the final feet. Each shift from a to b
over [t₀, t₀ + T_ds] follows the C¹ smoothstep::

    p(t) = a + (b − a) (3σ² − 2σ³),   σ = (t − t₀)/T_ds ∈ [0, 1]

so that the reference is continuous with a continuous slope, and stays on the segment between two
support points, inside the double-support polygon. The ZMP point of a foot in single support is
its sole frame's origin (the ankle's projection on the ground).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from runtime.walking.path import wrap_angle
from runtime.walking.plans import Footstep, Side, other_side

__all__ = ["ZmpShift", "rest_point", "zmp_reference", "zmp_shifts"]


@dataclass(frozen=True)
class ZmpShift:
    """The reference moves from ``start`` (2,) to ``end`` (2,) (m) between t0 and t1 (s)."""

    t0: float
    t1: float
    start: np.ndarray
    end: np.ndarray


def rest_point(
    left: np.ndarray, right: np.ndarray, yaw_left: float, yaw_right: float, offset: np.ndarray
) -> np.ndarray:
    """Midway between the soles (2,) plus ``offset`` (2,) turned by their mean heading."""
    yaw = yaw_left + 0.5 * wrap_angle(yaw_right - yaw_left)
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = float(offset[0]), float(offset[1])
    return 0.5 * (left[:2] + right[:2]) + np.array([c * dx - s * dy, s * dx + c * dy])


def zmp_shifts(
    initial: Mapping[Side, tuple[np.ndarray, float]],
    steps: Sequence[Footstep],
    t_double: float,
    rest_offset: np.ndarray | None = None,
) -> tuple[np.ndarray, list[ZmpShift]]:
    """The initial rest point (2,) and the shifts of the reference for ``steps``, from the initial
    feet (position (2,) m, yaw rad) by side."""
    feet = {s: (np.asarray(initial[s][0], dtype=float)[:2], float(initial[s][1])) for s in initial}
    offset = np.zeros(2) if rest_offset is None else np.asarray(rest_offset, dtype=float)
    first = here = _rest(feet, offset)
    shifts: list[ZmpShift] = []
    for step in steps:
        stance = feet[other_side(step.side)][0]
        shifts.append(ZmpShift(step.t_lift - t_double, step.t_lift, here, stance))
        here = stance
        feet[step.side] = (step.pose.xy, step.pose.yaw)
    if steps:
        t_land = steps[-1].t_land
        shifts.append(ZmpShift(t_land, t_land + t_double, here, _rest(feet, offset)))
    return first, shifts


def zmp_reference(
    times: np.ndarray,
    initial: Mapping[Side, tuple[np.ndarray, float]],
    steps: Sequence[Footstep],
    t_double: float,
    rest_offset: np.ndarray | None = None,
) -> np.ndarray:
    """The ZMP reference (T, 2) (m) at ``times`` (T,) (s); see :func:`zmp_shifts`."""
    t = np.asarray(times, dtype=float)
    first, shifts = zmp_shifts(initial, steps, t_double, rest_offset)
    ref = np.tile(first, (t.size, 1))  # (T, 2)
    for sh in shifts:
        sigma = np.clip((t - sh.t0) / max(sh.t1 - sh.t0, 1e-12), 0.0, 1.0)
        ref += np.outer(sigma * sigma * (3.0 - 2.0 * sigma), sh.end - sh.start)
    return ref


def _rest(feet: Mapping[Side, tuple[np.ndarray, float]], offset: np.ndarray) -> np.ndarray:
    (pl, yl), (pr, yr) = feet["left"], feet["right"]
    return rest_point(pl, pr, yl, yr, offset)
