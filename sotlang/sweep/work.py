"""One run of a sweep, as a work item a worker process executes: :func:`run_item`.

A :class:`WorkItem` holds everything a run needs as plain, picklable values: the mission's
text (so that every run sees the same text even if the file changes during the sweep), the
constant overrides as language text in SI (``{"d_max": "0.6234 m"}``, fixed ``--set`` and
drawn values alike, units checked again by the checker), the object start positions (applied
by :func:`~sotlang.sweep.placement.with_object_positions`), the seed and the run options.
:func:`run_item` never raises: whatever happens it returns a record with an ``outcome``
(``success``, ``failure`` or ``error``), a ``reason`` and the key metrics of the run's
``summary.json``. The run's own stdout and stderr (C libraries included) go to
``output.log`` in its run directory, which the worker claims first (:mod:`runtime.io.rundir`:
the same rules as ``sotlang run --out``).

A worker that dies of a native fault (SIGSEGV, SIGFPE, SIGABRT, SIGBUS, SIGILL) first writes
the Python traceback of every thread (:mod:`faulthandler`) to :data:`CRASH_FILE` in the run's
directory: during a run, :func:`run_item` points faulthandler at that file (whatever the
backend: a local worker, a Ray worker that has its own faulthandler), and removes it when the
run ends without a crash. :func:`error_record` names it (``native_stack``) when it is there, so
that a rare crash says where it was. Between runs, :func:`enable_fault_tracebacks` sends a
crash to the worker's stderr.

Test hook (documented in docs/sweep.md): ``SOTLANG_SWEEP_TEST_CRASH="3:exit,5:kill,6:hang"``
makes the worker of run 3 call ``os._exit(70)``, that of run 5 SIGKILL itself, that of run 6
sleep forever (for the timeout), ``N:segv`` makes it read address 0 (a segmentation fault),
``N:kill_mid_run`` SIGKILLs it once its run's log has written its first chunk, and
``N:raise`` raises inside the run. It exists so that the tests can check that a dying worker
costs one run, not the sweep.
"""

from __future__ import annotations

import contextlib
import ctypes
import faulthandler
import inspect
import os
import shlex
import signal
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "CRASH_ENV",
    "CRASH_FILE",
    "WorkItem",
    "enable_fault_tracebacks",
    "error_record",
    "faults_supported",
    "key_metrics",
    "run_item",
    "salvage_killed_run",
]

CRASH_ENV = "SOTLANG_SWEEP_TEST_CRASH"
CRASH_FILE = "crash.txt"  # in a run's directory: where a native crash leaves its stacks
OUTPUT_FILE = "output.log"  # in a run's directory: the run's stdout and stderr


@dataclass(frozen=True)
class WorkItem:
    index: int
    name: str  # "run-0007": the run directory's name under the sweep directory
    out: str  # the run directory
    seed: int
    source: str  # the mission's text
    path: str  # the mission's path (for diagnostics and summary.json's "source")
    overrides: Mapping[str, str] = field(default_factory=dict)  # const -> value text
    positions: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    mode: str = "dynamic"
    perception: str = "camera"
    solver: str = "nullspace"
    video: bool = False
    faults: Mapping[str, str] = field(default_factory=dict)  # --fault NAME=VALUE, unparsed


def rerun_command(item: WorkItem) -> str:
    """The ``sotlang run`` command line that runs this run again, as a shell would read it:
    its seed, its constants and its objects' starts (``--set OBJECT.at``, floats written
    exactly), its mode, perception, solver and faults. It writes to a new directory of runs/
    (not the sweep's), with the video; a profile found through ``--robots`` needs the same
    ``--robots``."""
    from runtime.run_options import RunOptions

    words = ["sotlang", "run", item.path, "--seed", str(item.seed)]
    defaults = RunOptions()  # what sotlang run takes without the option
    for option in ("mode", "perception", "solver"):
        value = getattr(item, option)
        if value != getattr(defaults, option):
            words += [f"--{option}", value]
    for name, value in item.overrides.items():
        words += ["--set", f"{name}={value}"]
    for name, at in item.positions.items():
        words += ["--set", f"{name}.at=({', '.join(repr(float(v)) for v in at)}) m"]
    for name, value in item.faults.items():
        words += ["--fault", f"{name}={value}"]
    return shlex.join(words)  # with the video a sweep's run skips: a run is re-run to be seen


def faults_supported() -> bool:
    """True when :func:`sotlang.run` takes ``faults`` (``sotlang run --fault``)."""
    from sotlang.api import run

    return "faults" in inspect.signature(run).parameters


def run_item(item: WorkItem) -> dict[str, Any]:
    """Run one work item to its end; never raises. The record's keys: see :func:`_record`."""
    from runtime.io.rundir import RunDirectory, RunDirectoryError

    out = Path(item.out)
    try:
        directory = RunDirectory.claim(out)
        directory.own(OUTPUT_FILE, CRASH_FILE)
    except RunDirectoryError as exc:
        return error_record(item, f"cannot use the run directory: {exc}")
    wall0 = time.perf_counter()
    try:
        with _output_to(out / OUTPUT_FILE), _crash_stacks_to(out / CRASH_FILE):
            try:
                _test_hook(item.index, out)
                summary = _run(item)
            except Exception as exc:  # a run is an island: any failure is this run's outcome
                return error_record(item, _describe(exc), time.perf_counter() - wall0)
    finally:
        directory.release()
    return _record(item, summary, time.perf_counter() - wall0)


def _run(item: WorkItem) -> Mapping[str, Any]:
    from sotlang.api import loads, run
    from sotlang.sweep.placement import with_object_positions

    mission = with_object_positions(loads(item.source, item.path, item.overrides), item.positions)
    extra: dict[str, Any] = {}
    if item.faults and faults_supported():
        extra["faults"] = dict(item.faults)
    return run(
        mission,
        out=item.out,
        mode=item.mode,
        perception=item.perception,
        seed=item.seed,
        video=item.video,
        solver=item.solver,
        progress=False,
        # not recorded: a sweep's hundred streams would fill the disk, and its missions are
        # the file with drawn positions, which a recording's text does not hold
        record=False,
        **extra,
    )


def _describe(exc: Exception) -> str:
    from sotlang.errors import MissionError

    if isinstance(exc, MissionError):
        errors = [d for d in exc.diagnostics if d.is_error]
        first = errors[0] if errors else None
        return f"invalid mission with these values: {first}" if first else str(exc)
    return f"internal error: {type(exc).__name__}: {exc}"


def key_metrics(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The figures a sweep keeps from a run's ``summary.json`` (None where not measured)."""
    grasps = [g for g in summary.get("grasps") or [] if g.get("push_to_hold_s") is not None]
    centring = [c for c in (summary.get("centering_px") or {}).values() if c]
    return {
        "sim_time_s": summary.get("sim_time_s"),
        "wall_time_s": summary.get("wall_time_s"),
        "real_time_factor": summary.get("real_time_factor"),
        "fell": bool(summary.get("fell", False)),
        "held": list(summary.get("held") or []),
        "grasp_time_s": grasps[0]["push_to_hold_s"] if grasps else None,
        "grasped_at_s": grasps[0]["t"] if grasps else None,
        "centering_px_median": centring[0]["median"] if centring else None,
    }


def _record(item: WorkItem, summary: Mapping[str, Any], wall: float) -> dict[str, Any]:
    outcome = str(summary.get("outcome", "error"))
    if outcome not in ("success", "failure", "error", "interrupted"):
        outcome = "error"
    return {
        "index": item.index,
        "outcome": outcome,
        "reason": str(summary.get("reason", "")),
        "seed": summary.get("seed", item.seed),
        "metrics": key_metrics(summary),
        "worker_wall_s": wall,
        "worker_pid": os.getpid(),
    }


def error_record(item: WorkItem, reason: str, wall: float | None = None) -> dict[str, Any]:
    """The record of a run that did not produce a summary (it crashed, timed out, ...); it
    names the run's :data:`CRASH_FILE` (``native_stack``) when a native crash left one."""
    record: dict[str, Any] = {
        "index": item.index,
        "outcome": "error",
        "reason": reason,
        "seed": item.seed,
        "metrics": key_metrics({}),
        "worker_wall_s": wall,
        "worker_pid": None,
    }
    with contextlib.suppress(OSError):
        if (Path(item.out) / CRASH_FILE).stat().st_size > 0:
            record["native_stack"] = CRASH_FILE
    return record


def salvage_killed_run(item: WorkItem) -> None:
    """After the worker of ``item`` was killed (SIGKILL past its timeout's grace, a crash):
    merge the log chunks it left into ``log.npz`` (:func:`runtime.io.merge_log_parts`) and
    remove its crash file if no crash wrote to it. Never raises."""
    from runtime.io.logload import merge_log_parts

    out = Path(item.out)
    with contextlib.suppress(Exception):
        merge_log_parts(out)
    with contextlib.suppress(OSError):
        if (out / CRASH_FILE).stat().st_size == 0:
            (out / CRASH_FILE).unlink()


@contextlib.contextmanager
def _crash_stacks_to(path: Path) -> Iterator[None]:
    """A native crash during the run writes every thread's stack to ``path`` (which is removed
    if the run ends without one); afterwards, crashes go to stderr again."""
    with open(path, "w", encoding="utf-8") as file:
        faulthandler.enable(file=file, all_threads=True)
        try:
            yield
        finally:
            enable_fault_tracebacks()
    with contextlib.suppress(OSError):
        if path.stat().st_size == 0:
            path.unlink()


@contextlib.contextmanager
def _output_to(path: Path) -> Iterator[None]:
    """File descriptors 1 and 2 (Python's and C libraries' output) appended to ``path``."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    try:
        with open(path, "ab") as log:
            os.dup2(log.fileno(), 1)
            os.dup2(log.fileno(), 2)
            try:
                yield
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
    finally:
        os.close(saved[0])
        os.close(saved[1])


def enable_fault_tracebacks() -> None:
    """On a native fault, dump every thread's Python traceback to the worker's stderr (during
    a run, :func:`run_item` sends it to the run's :data:`CRASH_FILE` instead)."""
    faulthandler.enable(file=sys.__stderr__ or sys.stderr, all_threads=True)


def _test_hook(index: int, out: Path) -> None:
    """The crash injection of the tests (see the module docstring); a no-op without the env."""
    spec = os.environ.get(CRASH_ENV)
    if not spec:
        return
    for part in spec.split(","):
        where, _, how = part.partition(":")
        if where.strip() != str(index):
            continue
        how = how.strip()
        if how == "exit":
            os._exit(70)
        elif how == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        elif how == "segv":
            ctypes.string_at(0)  # reads address 0: SIGSEGV
        elif how == "hang":
            while True:
                time.sleep(3600)
        elif how == "kill_mid_run":  # SIGKILL once the run's log has its first chunk
            threading.Thread(target=_kill_at_first_chunk, args=(out,), daemon=True).start()
        elif how == "raise":
            raise RuntimeError(f"{CRASH_ENV} asked run {index} to raise")


def _kill_at_first_chunk(out: Path) -> None:
    while not (out / "log.parts" / "part-000000.npz").exists():
        time.sleep(0.01)
    os.kill(os.getpid(), signal.SIGKILL)
