"""The path of the person's hand that holds an object: a smooth, bounded random motion.

``drift(speed, within)`` is realised as a band-limited random motion around the start x₀ (m):

    x(t) = x₀ + Σ_k a_k ⊙ (sin(ω_k t + φ_k) − sin φ_k),      k = 1..K, per axis,

with random phases φ_k, amplitudes a_k ≥ 0 whose per-axis sum is ``within``/(2√3), and rates
ω_k = s·u_k (u_k uniform in [0.5, 1.5]). Each axis then stays within ``within``/√3 of x₀, so
‖x(t) − x₀‖ ≤ ``within`` for every t, and x(0) = x₀. The scale s makes the RMS speed over time,
sqrt(Σ a²ω²/2), equal ``speed`` (m/s). The path is a closed-form function of t: the same seed gives
the same path whatever the physics step, and it can be sampled at any time.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field

import numpy as np

from runtime.sim.objects import DriftSpec, Motion, StillSpec

__all__ = ["HandPath", "hand_path"]

_TERMS = 3  # sinusoids per axis


@dataclass(frozen=True)
class HandPath:
    """x(t) = start + Σ amplitude ⊙ (sin(rate·t + phase) − sin(phase)); arrays (K, 3)."""

    start: np.ndarray  # (3,) m
    amplitude: np.ndarray  # (K, 3) m
    rate: np.ndarray  # (K, 3) rad/s
    phase: np.ndarray  # (K, 3) rad
    origin: np.ndarray = field(init=False, repr=False)  # (3,) start − Σ a ⊙ sin φ
    # origin and the K terms (a, ω, φ) of each axis as Python floats, for position()
    _floats: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        origin = self.start - (self.amplitude * np.sin(self.phase)).sum(axis=0)
        object.__setattr__(self, "origin", origin)  # x(t) = origin + Σ a ⊙ sin(ω t + φ)
        terms = np.stack([self.amplitude, self.rate, self.phase], axis=2).reshape(-1, 9)
        floats = (tuple(origin.tolist()), *(tuple(row) for row in terms.tolist()))
        object.__setattr__(self, "_floats", floats)

    def position(self, t: float) -> np.ndarray:
        """Hand position (3,) at time ``t`` (s), world frame (m).

        origin + Σ_k a_k ⊙ sin(ω_k t + φ_k) on Python floats (2 µs; numpy's calls on (K, 3)
        arrays cost 7), in numpy's order: each product and sine as the ufuncs make them
        (math.sin and np.sin give the same values here, tested), the terms summed first to
        last as ``np.add.reduce(·, 0)`` does, then added to the origin."""
        sin = math.sin
        (o0, o1, o2), *terms = self._floats
        if not terms:
            return np.array([o0 + 0.0, o1 + 0.0, o2 + 0.0])  # an empty sum is 0.0
        (a0, w0, p0, a1, w1, p1, a2, w2, p2), *rest = terms
        s0, s1, s2 = a0 * sin(w0 * t + p0), a1 * sin(w1 * t + p1), a2 * sin(w2 * t + p2)
        for a0, w0, p0, a1, w1, p1, a2, w2, p2 in rest:
            s0 += a0 * sin(w0 * t + p0)
            s1 += a1 * sin(w1 * t + p1)
            s2 += a2 * sin(w2 * t + p2)
        return np.array([o0 + s0, o1 + s1, o2 + s2])

    def velocity(self, t: float) -> np.ndarray:
        """Hand velocity (3,) at time ``t`` (s), m/s."""
        return np.sum(self.amplitude * self.rate * np.cos(self.rate * t + self.phase), axis=0)

    @property
    def bound(self) -> float:
        """Largest possible distance from the start (m)."""
        return float(np.linalg.norm(2.0 * self.amplitude.sum(axis=0)))

    @property
    def rms_speed(self) -> float:
        """RMS speed over time (m/s)."""
        return float(math.sqrt(0.5 * np.sum((self.amplitude * self.rate) ** 2)))


def hand_path(start: np.ndarray, motion: Motion, seed: int, name: str) -> HandPath:
    """The hand's path for an object called ``name`` (its own random stream from ``seed``)."""
    start = np.asarray(start, dtype=float).reshape(3)
    zeros = np.zeros((_TERMS, 3))
    if isinstance(motion, StillSpec) or motion.speed == 0.0 or motion.within == 0.0:
        return HandPath(start, zeros, zeros.copy(), zeros.copy())
    assert isinstance(motion, DriftSpec)
    rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
    weights = rng.dirichlet(np.ones(_TERMS), size=3).T  # (K, 3), columns sum to 1
    amplitude = weights * motion.within / (2.0 * math.sqrt(3.0))
    u = rng.uniform(0.5, 1.5, size=(_TERMS, 3))
    phase = rng.uniform(0.0, 2.0 * math.pi, size=(_TERMS, 3))
    scale = motion.speed / math.sqrt(0.5 * float(np.sum((amplitude * u) ** 2)))
    return HandPath(start, amplitude, scale * u, phase)
