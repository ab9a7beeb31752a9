"""The continuity term of eq. (2)-(3): no jump of q̇ when the stack changes.

Paper eq. (3): q̇ = q̇ₙ + e^{−μ(t−τ)} (ė(τ) + Λe(τ)), with τ the time of the last change of the
stack. With the new stack's law q̇ₙ(τ) = J⁺(−Λe(τ)) and ė(τ) = J q̇(τ⁻), the term is
J⁺(J q̇(τ⁻)) − q̇ₙ(τ) in joint space. We use its joint-space form

    q̇(t) = q̇ₙ(t) + e^{−μ(t−τ)} δ,     δ = q̇(τ⁻) − q̇ₙ(τ)

which equals the paper's term plus the part of q̇(τ⁻) outside the new tasks' row space, so q̇ is
exactly continuous at τ (q̇(τ) = q̇(τ⁻)) for any stack. Each task then obeys eq. (2),
ë + (λ + μ)ė + λμ e = 0: for a constant Jacobian and q̇(τ⁻) = 0 the error after the switch is
e(t) = e₀ (μ e^{−λt} − λ e^{−μt})/(μ − λ) with e(0) = e₀ and ė(0) = 0 (DESIGN §6).

A change of gains is a change of law too and is smoothed the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Switch", "continuity_factor", "continuity_term"]


@dataclass(frozen=True)
class Switch:
    """What the continuity term records at a change of the stack (or of its gains) at τ.

    ``jump`` δ (nc,) is q̇(τ⁻) − q̇ₙ(τ); ``errors`` e(τ) and ``task_velocities`` ė(τ) = J q̇(τ⁻)
    are by task of the new stack (for the log). ``before``/``after`` are the stacks.
    """

    time: float  # τ, s
    before: tuple[str, ...]
    after: tuple[str, ...]
    jump: np.ndarray  # (nc,) rad/s
    errors: Mapping[str, np.ndarray] = field(default_factory=dict)
    task_velocities: Mapping[str, np.ndarray] = field(default_factory=dict)


def continuity_factor(switch: Switch | None, t: float, mu: float | None) -> float | None:
    """e^{−μ(t−τ)} (τ the switch's time), or None without a switch or smoothing (μ = None or 0)."""
    if switch is None or not mu:
        return None
    return math.exp(-mu * max(0.0, t - switch.time))


def continuity_term(switch: Switch | None, t: float, mu: float | None) -> np.ndarray | None:
    """e^{−μ(t−τ)} δ (nc,), or None without a switch or smoothing (μ = None or 0)."""
    factor = continuity_factor(switch, t, mu)
    return None if factor is None or switch is None else factor * switch.jump
