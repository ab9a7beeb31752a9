"""One worker process, as an :class:`~concurrent.futures.Executor`: jobs run one at a time.

Why not a ``ProcessPoolExecutor``: its workers outlive a shutdown until their job ends (the
interpreter's exit waits for them), and a lint of a long mission takes seconds; an editor that
closes the server should not wait for it. This worker is a daemon process (``spawn``ed: the
server has threads, and a forked child would inherit their locks), terminated at shutdown and
when the server exits; one thread of the server feeds it jobs and collects their results. A
worker that dies (killed, out of memory) fails its job with :class:`WorkerDied`; the next job
starts a new one.
"""

from __future__ import annotations

import multiprocessing
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Executor, Future
from multiprocessing.connection import Connection
from typing import Any

__all__ = ["WorkerDied", "WorkerProcess"]


class WorkerDied(RuntimeError):
    """The worker process ended while it ran a job."""


def _serve(conn: Connection, init: Callable[[], None] | None) -> None:
    """The worker's loop: receive a job, run it, send back its result or its exception."""
    if init is not None:
        init()
    while True:
        try:
            fn, args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            reply = (True, fn(*args))
        except BaseException as exc:  # sent back to the server, which reports it
            reply = (False, exc)
        conn.send(reply)


class WorkerProcess(Executor):
    def __init__(self, init: Callable[[], None] | None = None) -> None:
        self._init = init
        self._jobs: queue.Queue[tuple[Future[Any], Callable[..., Any], tuple[Any, ...]] | None]
        self._jobs = queue.Queue()
        self._process: Any = None
        self._conn: Connection | None = None
        self._closed = False
        self._thread = threading.Thread(target=self._pump, name="sotlang-lsp-worker", daemon=True)
        self._thread.start()

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        future: Future[Any] = Future()
        if self._closed:
            future.set_exception(RuntimeError("the worker was shut down"))
        else:
            self._jobs.put((future, fn, args))
        return future

    def _start(self) -> Connection:
        ctx = multiprocessing.get_context("spawn")
        mine, theirs = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(theirs, self._init), daemon=True)
        self._process.start()
        theirs.close()
        self._conn = mine
        return mine

    def _pump(self) -> None:
        while (job := self._jobs.get()) is not None:
            future, fn, args = job
            if not future.set_running_or_notify_cancel():
                continue
            try:
                conn = self._conn or self._start()
                conn.send((fn, args))
                ok, value = conn.recv()
            except (EOFError, OSError) as exc:
                self._conn = None
                future.set_exception(WorkerDied(f"the worker process ended: {exc!r}"))
                continue
            except BaseException as exc:  # the job or its result could not be pickled
                future.set_exception(exc)
                continue
            if ok:
                future.set_result(value)
            else:
                future.set_exception(value)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop the worker at once (a job in flight fails) and cancel what waits."""
        self._closed = True
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            if job is not None:
                job[0].cancel()
        self._jobs.put(None)
        if self._process is not None and self._process.is_alive():
            self._process.terminate()
            if wait:
                self._process.join(5)
