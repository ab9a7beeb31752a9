"""Priority-preserving velocity saturation for the null-space solver.

The recursive solution of eq. (1) knows no joint velocity limit; a large error far from the goal
(a gripper axis 1 m off the ball) asks for more speed than the joints have. Clipping each joint
would change the direction of q̇ and so break every task, the top one included. Instead the
motion the top-priority level makes (the walk, whose legs must follow the pattern) is kept, and
everything below it is scaled by one factor:

    q̇ = p + α (q̇ₙ − p),   α = max{α ∈ [0, 1] : |pⱼ + α dⱼ| ≤ q̇ⱼᵐᵃˣ for every joint j}

with p the top level's part of q̇ and d = q̇ₙ − p. Lower levels then slow down together, keeping
their relative priorities and directions, until the errors are small enough to be served at full
speed. A joint that p alone drives past its limit is clipped (it cannot be honoured otherwise).
Units: rad/s.
"""

from __future__ import annotations

import numpy as np

__all__ = ["saturate_below_top"]


def saturate_below_top(
    qdot: np.ndarray, top: np.ndarray, vmax: np.ndarray
) -> tuple[np.ndarray, float]:
    """(q̇ (n,), α): ``qdot`` with its part below ``top`` scaled by α to respect ``vmax`` (n,)."""
    qdot, top, vmax = np.asarray(qdot, float), np.asarray(top, float), np.asarray(vmax, float)
    if np.logical_and.reduce(np.abs(qdot) <= vmax):  # the usual case (what ndarray.all calls)
        return qdot, 1.0
    d = qdot - top
    moving = np.flatnonzero(np.abs(d) > 1e-12)
    alpha = 1.0
    if moving.size:
        dj = d[moving]
        # per joint j: room_j = vmax_j − sign(d_j)·top_j, how far the top part leaves before the
        # limit; α_j = max(0, room_j/|d_j|) (0 for NaN, as Python's max(0.0, ·) gives it)
        ratio = (vmax[moving] - np.sign(dj) * top[moving]) / np.abs(dj)
        alpha = min(alpha, float(np.where(ratio > 0.0, ratio, 0.0).min()))
    out = np.clip(top + alpha * d, -vmax, vmax)
    return out, alpha
