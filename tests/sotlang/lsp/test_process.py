"""The worker process: results and exceptions come back, a dead worker is replaced, and a
shutdown does not wait for the job in flight (an editor closing the server must not wait for
a long lint). The jobs are standard-library functions, which the spawned worker can import."""

from __future__ import annotations

import operator
import os
import time

import pytest

from sotlang.lsp.process import WorkerDied, WorkerProcess


@pytest.fixture
def worker():  # type: ignore[no-untyped-def]
    w = WorkerProcess()
    yield w
    w.shutdown()


def test_results_and_exceptions_come_back(worker: WorkerProcess) -> None:
    assert worker.submit(operator.add, 2, 3).result(60) == 5
    with pytest.raises(ValueError, match="invalid literal"):
        worker.submit(int, "x").result(60)
    assert worker.submit(operator.mul, 4, 5).result(60) == 20  # the worker is still there


def test_jobs_run_in_one_other_process(worker: WorkerProcess) -> None:
    first = worker.submit(os.getpid).result(60)
    assert first != os.getpid()
    assert worker.submit(os.getpid).result(60) == first


def test_a_dead_worker_fails_its_job_and_the_next_starts_another(worker: WorkerProcess) -> None:
    before = worker.submit(os.getpid).result(60)
    with pytest.raises(WorkerDied):
        worker.submit(os._exit, 1).result(60)
    after = worker.submit(os.getpid).result(60)
    assert after != before


def test_shutdown_does_not_wait_for_the_job_in_flight() -> None:
    w = WorkerProcess()
    w.submit(os.getpid).result(60)  # started
    long = w.submit(time.sleep, 60)
    waiting = w.submit(time.sleep, 60)
    time.sleep(0.2)  # the first has been sent to the worker
    started = time.perf_counter()
    w.shutdown(wait=True)
    assert time.perf_counter() - started < 10
    assert waiting.cancelled()
    with pytest.raises(WorkerDied):
        long.result(10)
    assert w.submit(os.getpid).exception(1) is not None  # nothing more runs
