"""The per-tick log of a run: ``log.parts/`` while it runs, ``log.npz`` at its end (DESIGN.md §5.3).

Channels are named arrays with one row per tick (``t``, ``q``, ``error/e_3D``, ...). Rows are
written into preallocated buffers that grow by doubling, so appending does not allocate in the
hot path: either a row dict (:meth:`TickLog.append`), or, once the channels are declared
(:meth:`TickLog.declare`), the row's values in the declared order (:meth:`TickLog.append_values`:
no dict, no key check). *Private* channels are kept for derived channels but not saved; a
*derived* channel (:meth:`TickLog.derive`) is a row-wise function of other channels, computed
over the new rows at once when the log is read (:meth:`TickLog.arrays`) or written.

Why chunks: a killed run (a SIGKILL, the OOM killer, a sweep's timeout) must keep its log up to
its last second. Rewriting the whole log every second would cost I/O quadratic in the run's
length; so :meth:`TickLog.checkpoint` (called every tick, a clock read) writes, at most once per
``checkpoint_s`` of wall time, only the rows since the last chunk, uncompressed (no zlib in the
loop), as ``log.parts/part-000012.npz`` (a temporary name, then a rename: a chunk is whole or
absent). Each chunk holds ``__rows__`` ([first, end) row numbers), ``__static__`` (the names of
the static entries it repeats: task names and the like, small) and the channels' rows. At the
end :meth:`TickLog.save` writes ``log.npz`` (compressed, fsynced, atomic) from memory and then
removes the chunks. :func:`runtime.io.logload.load_log` reads either; a chunk is not fsynced:
it survives its process's death, not the machine's.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["PART_PATTERN", "ROWS_KEY", "STATIC_KEY", "TickLog", "parts_dir", "remove_parts"]

_INITIAL_ROWS = 1024
PART_PATTERN = "part-*"  # the chunks' names (and their temporary names) in log.parts/
ROWS_KEY = "__rows__"  # a chunk's [first, end) row numbers
STATIC_KEY = "__static__"  # the names of the static entries a chunk repeats


def parts_dir(path: Path) -> Path:
    """Where the chunks of the log saved at ``path`` go: ``log.npz`` -> ``log.parts/``."""
    return path.with_suffix(".parts")


def remove_parts(path: Path) -> None:
    """Remove the chunks of the log saved at ``path``, and their folder once empty."""
    folder = parts_dir(path)
    if not folder.is_dir():
        return
    for part in folder.glob(PART_PATTERN):
        part.unlink(missing_ok=True)
    with contextlib.suppress(OSError):
        folder.rmdir()


@dataclass(frozen=True)
class _Derived:
    """A derived channel: ``function(*inputs)`` maps the inputs' rows (N, ...) to its (N, ...)."""

    inputs: tuple[str, ...]
    function: Callable[..., np.ndarray]


class TickLog:
    """Append-only columnar log. ``static`` entries (names, metadata) are saved as they are."""

    def __init__(self, path: Path, checkpoint_s: float = 1.0) -> None:
        self.path = path
        self.checkpoint_s = checkpoint_s  # s of wall time between two chunks
        self._parts = parts_dir(path)
        self._part_rows = 0  # rows already in chunks
        self._part_count = 0
        self._buffers: dict[str, np.ndarray] = {}
        self._order: list[np.ndarray] = []  # the buffers in the declared order
        self._private: frozenset[str] = frozenset()
        self._derived: dict[str, _Derived] = {}
        self._derived_buffers: dict[str, np.ndarray] = {}
        self._derived_rows = 0  # rows of the derived channels computed so far
        self._arrangement: tuple[str, ...] = ()  # the channels arrays() gives first, in order
        self._static: dict[str, np.ndarray] = {}
        self._rows = 0
        self._capacity = 0
        self._last_save = time.monotonic()

    @property
    def rows(self) -> int:
        return self._rows

    @property
    def channels(self) -> tuple[str, ...]:
        """The declared channels (private ones included), in their order; () before any."""
        return tuple(self._buffers)

    def set_static(self, name: str, value: object) -> None:
        """A non-per-tick entry, e.g. ``task_names``."""
        self._static[name] = np.asarray(value)

    def declare(self, example: Mapping[str, object], private: Collection[str] = ()) -> None:
        """The channels (names, shapes and dtypes) from one ``example`` row, in its order; the
        ``private`` ones are kept (for :meth:`derive`) but neither returned nor saved."""
        if self._buffers:
            raise ValueError(f"tick log channels already declared: {', '.join(self._buffers)}")
        unknown = sorted(set(private) - set(example))
        if unknown:
            raise ValueError(f"private channels not in the row: {', '.join(unknown)}")
        for name, value in example.items():
            a = np.asarray(value)
            self._buffers[name] = np.empty((_INITIAL_ROWS, *a.shape), dtype=_dtype(a))
        self._order = list(self._buffers.values())
        self._private = frozenset(private)
        self._capacity = _INITIAL_ROWS

    def derive(self, name: str, inputs: Sequence[str], function: Callable[..., np.ndarray]) -> None:
        """A channel ``name`` = ``function(*[channel[rows] for channel in inputs])``, computed
        row-wise over the new rows when the log is read (the inputs must be declared)."""
        missing = [i for i in inputs if i not in self._buffers]
        if missing or name in self._buffers or name in self._derived:
            raise ValueError(
                f"derived channel {name}: inputs {list(inputs)} must be declared channels "
                f"(missing: {missing}) and its name new"
            )
        self._derived[name] = _Derived(tuple(inputs), function)
        self._derived_rows = 0

    def arrange(self, names: Sequence[str]) -> None:
        """Let :meth:`arrays` (and the saved file) give ``names`` first, in this order."""
        self._arrangement = tuple(names)

    def append(self, row: dict[str, object]) -> None:
        """Add one tick. Every call must give the same channels (NaN for missing values)."""
        if not self._buffers:
            self.declare(row)
        elif row.keys() != self._buffers.keys():
            missing = sorted(set(self._buffers) ^ set(row))
            raise ValueError(f"tick log row changes its channels: {', '.join(missing)}")
        if self._rows == self._capacity:
            self._grow()
        k = self._rows
        for name, value in row.items():
            self._buffers[name][k] = value
        self._rows += 1

    def append_values(self, values: Sequence[object]) -> None:
        """Add one tick: the value of every declared channel, in the declared order."""
        k = self._rows
        if k == self._capacity:
            self._grow()
        for buffer, value in zip(self._order, values, strict=True):
            buffer[k] = value
        self._rows = k + 1

    def arrays(self) -> dict[str, np.ndarray]:
        """Every public and derived channel trimmed to the rows written, plus the static
        entries."""
        rows = self._rows
        out = {n: b[:rows] for n, b in self._buffers.items() if n not in self._private}
        self._update_derived()
        out.update((name, b[:rows]) for name, b in self._derived_buffers.items())
        if self._arrangement:
            first = {name: out.pop(name) for name in self._arrangement if name in out}
            out = first | out
        out.update(self._static)
        return out

    def private_arrays(self) -> dict[str, np.ndarray]:
        """The private channels trimmed to the rows written (what :meth:`arrays` leaves out;
        a recording keeps some of them)."""
        return {n: self._buffers[n][: self._rows] for n in self._private}

    def save(self) -> None:
        """Write ``log.npz`` atomically (compressed, fsynced), then remove the chunks."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("wb") as f:
            np.savez_compressed(f, **self.arrays())  # type: ignore[arg-type]
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self._last_save = time.monotonic()
        remove_parts(self.path)

    def checkpoint(self) -> bool:
        """Write a chunk if ``checkpoint_s`` of wall time passed since the last one (and rows
        came since); True if it wrote one."""
        if time.monotonic() - self._last_save < self.checkpoint_s:
            return False
        return self.write_part()

    def write_part(self) -> bool:
        """Write the rows since the last chunk as the next chunk; True if there were any."""
        self._last_save = time.monotonic()
        start, stop = self._part_rows, self._rows
        if stop == start:
            return False
        chunk: dict[str, np.ndarray] = {
            ROWS_KEY: np.array([start, stop], dtype=np.int64),
            STATIC_KEY: np.array(list(self._static), dtype=str),
        }
        for name, a in self.arrays().items():  # views: only the new rows are copied, to disk
            chunk[name] = a if name in self._static else a[start:stop]
        self._parts.mkdir(exist_ok=True)
        target = self._parts / f"part-{self._part_count:06d}.npz"
        tmp = target.with_name(target.name + ".tmp")
        with tmp.open("wb") as f:
            np.savez(f, **chunk)  # type: ignore[arg-type]
        os.replace(tmp, target)
        self._part_rows = stop
        self._part_count += 1
        return True

    def _update_derived(self) -> None:
        """Compute the derived channels over the rows written since the last time."""
        start, stop = self._derived_rows, self._rows
        if stop == start and len(self._derived_buffers) == len(self._derived):
            return
        for name, derived in self._derived.items():
            inputs = [self._buffers[i][start:stop] for i in derived.inputs]
            value = np.asarray(derived.function(*inputs))
            buffer = self._derived_buffers.get(name)
            if buffer is None or len(buffer) < stop:
                bigger = np.empty((self._capacity, *value.shape[1:]), dtype=_dtype(value))
                if buffer is not None:
                    bigger[:start] = buffer[:start]
                buffer = self._derived_buffers[name] = bigger
            buffer[start:stop] = value
        self._derived_rows = stop

    def _grow(self) -> None:
        capacity = max(2 * self._capacity, _INITIAL_ROWS)
        for name, buf in self._buffers.items():
            bigger = np.empty((capacity, *buf.shape[1:]), dtype=buf.dtype)
            bigger[: len(buf)] = buf
            self._buffers[name] = bigger
        self._order = list(self._buffers.values())
        self._capacity = capacity


def _dtype(a: np.ndarray) -> np.dtype:
    if a.dtype == bool:
        return np.dtype(bool)
    if np.issubdtype(a.dtype, np.integer):
        return np.dtype(np.int64)
    return np.dtype(np.float64)
