"""Background lanes: each runs one kind of job on the newest text of every open document.

A lane owns a worker process (:class:`~sotlang.lsp.process.WorkerProcess`). For each
document it keeps at most one job in flight and at most one waiting: a new version replaces
the waiting one, so a burst of keystrokes costs one lint of the text as it was when the worker
became free, not one lint per keystroke. A job may wait ``delay`` seconds before it starts,
and a newer version restarts the wait (the model-aware checks: a second of kinematics on the
first run, not worth redoing for every keystroke; a long mission's lint while typing goes on).
Every result is handed to ``deliver`` with the version it was computed from: the server drops
the diagnostics of a version that is no longer the document's, and keeps its index if it is
newer than the one it has.

The lane knows nothing of LSP: it runs in the server's asyncio loop and calls plain functions.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from sotlang.lsp.process import WorkerDied, WorkerProcess

__all__ = ["Lane", "worker_pool"]

T = TypeVar("T")
log = logging.getLogger(__name__)


def worker_pool() -> WorkerProcess:
    """A worker process that writes nothing on the server's stdout."""
    from sotlang.lsp.worker import init

    return WorkerProcess(init)


@dataclass
class _Waiting:
    version: int
    args: tuple[Any, ...]


class Lane(Generic[T]):
    """Runs ``job(*args)`` in a worker for the newest version of each document."""

    def __init__(
        self,
        name: str,
        job: Callable[..., T],
        deliver: Callable[[str, int, T], None],
        delay: float = 0.0,
        pool: Callable[[], Executor] = worker_pool,
    ) -> None:
        self.name = name
        self._job = job
        self._deliver = deliver
        self.delay = delay
        self._make_pool = pool
        self._pool: Executor | None = None
        self._waiting: dict[str, _Waiting] = {}
        self._running: set[str] = set()
        self._timers: dict[str, asyncio.TimerHandle] = {}
        self._closed = False

    @property
    def pool(self) -> Executor:
        if self._pool is None:
            self._pool = self._make_pool()
        return self._pool

    def submit(self, fn: Callable[..., Any], *args: Any) -> asyncio.Future[Any]:
        """Run another function in this lane's worker (warming it up, formatting)."""
        loop = asyncio.get_running_loop()
        return loop.run_in_executor(self.pool, fn, *args)

    def schedule(self, uri: str, version: int, *args: Any, delay: float | None = None) -> None:
        """The document is now at ``version``: run the job on it (after the lane's delay)."""
        self._waiting[uri] = _Waiting(version, args)
        timer = self._timers.pop(uri, None)
        if timer is not None:
            timer.cancel()
        wait = self.delay if delay is None else delay
        if wait > 0:
            self._timers[uri] = asyncio.get_running_loop().call_later(wait, self._start, uri)
        else:
            self._start(uri)

    def forget(self, uri: str) -> None:
        """The document was closed: nothing more to run for it."""
        self._waiting.pop(uri, None)
        timer = self._timers.pop(uri, None)
        if timer is not None:
            timer.cancel()

    def _start(self, uri: str) -> None:
        self._timers.pop(uri, None)
        if uri in self._running or uri not in self._waiting:
            return  # the job in flight starts the waiting one when it ends
        item = self._waiting.pop(uri)
        log.debug("%s: start %s version %d", self.name, uri, item.version)
        self._running.add(uri)
        future = self.submit(self._job, *item.args)
        future.add_done_callback(lambda f: self._done(uri, item.version, f))

    def _done(self, uri: str, version: int, future: asyncio.Future[Any]) -> None:
        log.debug("%s: done %s version %d", self.name, uri, version)
        self._running.discard(uri)
        if future.cancelled() or self._closed:
            return
        exc = future.exception()
        if isinstance(exc, WorkerDied):  # the next job starts another worker
            log.error("the %s worker died: %s", self.name, exc)
        elif exc is not None:
            log.error("%s job failed: %r", self.name, exc)
        else:
            self._deliver(uri, version, future.result())
        if uri in self._waiting and uri not in self._timers:
            self._start(uri)

    def shutdown(self) -> None:
        self._closed = True
        for timer in self._timers.values():
            timer.cancel()
        self._timers.clear()
        self._waiting.clear()
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
