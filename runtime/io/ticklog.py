"""The per-tick log of a run, saved as ``log.npz`` (DESIGN.md §5.3).

Channels are named arrays with one row per tick (``t``, ``q``, ``error/e_3D``, ...). Rows are
appended into preallocated buffers that grow by doubling, so appending does not allocate in the
hot path. :meth:`TickLog.save` writes atomically (temporary file, then rename), and
:meth:`TickLog.checkpoint` saves at most every ``checkpoint_s`` seconds of wall time, so that a
killed run still leaves a readable log of all but its last few seconds.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

__all__ = ["TickLog"]

_INITIAL_ROWS = 1024


class TickLog:
    """Append-only columnar log. ``static`` entries (names, metadata) are saved as they are."""

    def __init__(self, path: Path, checkpoint_s: float = 10.0) -> None:
        self.path = path
        self.checkpoint_s = checkpoint_s
        self._buffers: dict[str, np.ndarray] = {}
        self._static: dict[str, np.ndarray] = {}
        self._rows = 0
        self._last_save = time.monotonic()

    @property
    def rows(self) -> int:
        return self._rows

    def set_static(self, name: str, value: object) -> None:
        """A non-per-tick entry, e.g. ``task_names``."""
        self._static[name] = np.asarray(value)

    def append(self, row: dict[str, object]) -> None:
        """Add one tick. Every call must give the same channels (NaN for missing values)."""
        if not self._buffers:
            for name, value in row.items():
                a = np.asarray(value)
                self._buffers[name] = np.empty((_INITIAL_ROWS, *a.shape), dtype=_dtype(a))
        elif row.keys() != self._buffers.keys():
            missing = sorted(set(self._buffers) ^ set(row))
            raise ValueError(f"tick log row changes its channels: {', '.join(missing)}")
        if self._rows == len(next(iter(self._buffers.values()))):
            self._grow()
        k = self._rows
        for name, value in row.items():
            self._buffers[name][k] = value
        self._rows += 1

    def arrays(self) -> dict[str, np.ndarray]:
        """Every channel trimmed to the rows written, plus the static entries."""
        out = {name: buf[: self._rows] for name, buf in self._buffers.items()}
        out.update(self._static)
        return out

    def save(self) -> None:
        """Write ``log.npz`` atomically."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("wb") as f:
            np.savez_compressed(f, **self.arrays())  # type: ignore[arg-type]
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self._last_save = time.monotonic()

    def checkpoint(self) -> bool:
        """Save if ``checkpoint_s`` of wall time passed since the last save; True if it saved."""
        if time.monotonic() - self._last_save < self.checkpoint_s:
            return False
        self.save()
        return True

    def _grow(self) -> None:
        for name, buf in self._buffers.items():
            bigger = np.empty((2 * len(buf), *buf.shape[1:]), dtype=buf.dtype)
            bigger[: len(buf)] = buf
            self._buffers[name] = bigger


def _dtype(a: np.ndarray) -> np.dtype:
    if a.dtype == bool:
        return np.dtype(bool)
    if np.issubdtype(a.dtype, np.integer):
        return np.dtype(np.int64)
    return np.dtype(np.float64)
