"""The imperfections of a camera link, as parameters: pixel noise, dropped frames, latency.

Issue 7 sweeps these to test robustness, so they are explicit and seeded:

- ``pixel_sigma`` (px): white Gaussian noise added to each centroid coordinate, on top of the
  detector's own error; the measurement covariance uses σ² = σ_detector² + pixel_sigma².
- ``drop_rate``: probability that a camera tick's stereo pair never arrives (both images: the pair
  is grabbed together). A dropped frame is still delivered, empty, so logs show NaN pixels.
- ``latency`` (s): time from capture to the filter. Measurements carry their capture time; the
  track re-filters from it (see :mod:`track`).

One NumPy generator seeded with ``seed`` draws, in a fixed order (drop, then the pixel noise of
each object in each camera), so a run is reproducible.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass
from typing import Generic, TypeVar

from runtime.perception.errors import PerceptionError

__all__ = ["DelayLine", "PerceptionNoise"]

T = TypeVar("T")


@dataclass(frozen=True)
class PerceptionNoise:
    """Pixel noise (px), frame-drop probability, latency (s), and the seed of their draws."""

    pixel_sigma: float = 0.0
    drop_rate: float = 0.0
    latency: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        bad = []
        if not self.pixel_sigma >= 0.0:
            bad.append(f"pixel_sigma={self.pixel_sigma!r} (expected ≥ 0 px)")
        if not 0.0 <= self.drop_rate < 1.0:
            bad.append(f"drop_rate={self.drop_rate!r} (expected in [0, 1))")
        if not self.latency >= 0.0:
            bad.append(f"latency={self.latency!r} (expected ≥ 0 s)")
        if bad:
            raise PerceptionError(f"perception noise: invalid {', '.join(bad)}")


class DelayLine(Generic[T]):
    """Items that become available at a given time, released in time order (FIFO on ties)."""

    def __init__(self) -> None:
        self._heap: list[tuple[float, int, T]] = []
        self._order = itertools.count()

    def push(self, ready_t: float, item: T) -> None:
        heapq.heappush(self._heap, (ready_t, next(self._order), item))

    def pop_ready(self, t: float) -> list[T]:
        """Every item whose ready time is ≤ t (within 1 ns: a capture time plus a latency must
        land on the control tick it names despite rounding), oldest first."""
        out = []
        while self._heap and self._heap[0][0] <= t + 1e-9:
            out.append(heapq.heappop(self._heap)[2])
        return out

    def __len__(self) -> int:
        return len(self._heap)
