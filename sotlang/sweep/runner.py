"""A whole sweep: check, draw, run on a backend, aggregate, write ``sweep.json`` and the plot.

:func:`sweep` checks the mission with the fixed ``--set`` overrides, resolves every ``--vary``
against it (units checked), checks that the mission is still valid at every corner of the
ranges (:mod:`sotlang.sweep.corners`, lint and compile level), draws every run's seed and
values from the master seed (:mod:`sotlang.sweep.draws`), then hands the work items to the
backend (``local``: worker processes; ``ray``: Ray tasks). Each finished run updates
``sweep.json``; at the end the aggregate (:mod:`sotlang.sweep.stats`) and ``sweep.png`` are
written and the report returned.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sotlang.checked import CheckedMission
from sotlang.sweep.draws import Draw, draw_runs
from sotlang.sweep.report import run_entry, skeleton, write_report
from sotlang.sweep.stats import aggregate
from sotlang.sweep.vary import SweepUsageError, Varied, resolve_vary, si_text
from sotlang.sweep.work import WorkItem, faults_supported, rerun_command

__all__ = ["BACKENDS", "SweepOptions", "SweepStopped", "default_jobs", "sweep"]

BACKENDS = ("local", "ray")


def default_jobs() -> int:
    """The CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class SweepOptions:
    runs: int
    jobs: int | None = None  # worker processes (or Ray tasks in flight); None: the CPUs
    vary: tuple[str, ...] = ()  # "NAME=LOW..HIGH" or "NAME=±DELTA"
    seed: int | None = None  # the master seed; None: the mission's seed
    out: Path | None = None  # the sweep directory; None: runs/<mission>-sweep-<date>-<time>
    backend: str = "local"  # one of BACKENDS
    address: str | None = None  # a Ray cluster to join
    mode: str = "dynamic"
    perception: str = "camera"
    solver: str = "nullspace"
    sets: Mapping[str, str] = field(default_factory=dict)  # fixed const overrides
    faults: Mapping[str, str] = field(default_factory=dict)  # --fault NAME=VALUE, forwarded
    video: bool = False
    timeout: float | None = None  # s of wall time per run; None: no limit
    progress: bool | None = None  # None: a live bar on a terminal, plain lines elsewhere


def _validate(o: SweepOptions) -> None:
    from runtime.run_options import RunOptions

    if o.runs < 1:
        raise SweepUsageError(f"--runs must be at least 1, got {o.runs}")
    if o.jobs is not None and o.jobs < 1:
        raise SweepUsageError(f"--jobs must be at least 1, got {o.jobs}")
    if o.backend not in BACKENDS:
        raise SweepUsageError(f"--backend must be one of {', '.join(BACKENDS)}, not {o.backend!r}")
    if o.timeout is not None and not o.timeout > 0:
        raise SweepUsageError(f"--timeout must be > 0 s, got {o.timeout}")
    if o.seed is not None and not 0 <= o.seed < 2**63:
        raise SweepUsageError(f"--seed must be a whole number ≥ 0, got {o.seed}")
    try:
        RunOptions(mode=o.mode, perception=o.perception, solver=o.solver)
    except ValueError as exc:
        raise SweepUsageError(str(exc)) from None
    if o.faults and faults_supported():
        from sotlang.faults import FaultError, parse_faults

        try:
            parse_faults(dict(o.faults), o.mode)  # the runs would each refuse a bad one
        except FaultError as exc:
            raise SweepUsageError(str(exc)) from None


def _overrides(o: SweepOptions, varied: list[Varied], d: Draw) -> dict[str, str]:
    out = dict(o.sets)
    for v in varied:
        if v.kind == "const":
            out[v.target] = si_text(d.values[v.name], v.dimension)
    return out


def _positions(varied: list[Varied], d: Draw) -> dict[str, tuple[float, float, float]]:
    out = {}
    for v in varied:
        if v.kind == "object":
            at = d.values[v.name]
            assert isinstance(at, tuple)  # a position: a 3-tuple (vary.resolve_vary)
            out[v.target] = (at[0], at[1], at[2])
    return out


def _corners(text: str, path: str, o: SweepOptions, varied: list[Varied]) -> str | None:
    """The mission must stay valid at every corner of the varied box, for the checker and
    the compiler (a radius stays > 0, a step stays one the legs can take):
    :mod:`sotlang.sweep.corners`. Returns the note that says when not every corner was."""
    from sotlang.api import loads
    from sotlang.compiler import compile_mission
    from sotlang.sweep.corners import check_corners
    from sotlang.sweep.placement import with_object_positions

    def load(corner: Draw) -> CheckedMission:
        mission = loads(text, path, _overrides(o, varied, corner))
        return with_object_positions(mission, _positions(varied, corner))

    return check_corners(varied, load, compile_mission)


def _prepare(path: Path, o: SweepOptions) -> tuple[str, CheckedMission, list[Varied]]:
    from sotlang.api import loads
    from sotlang.source import decode

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SweepUsageError(f"cannot read {path}: {exc.strerror or exc}") from None
    text, problem = decode(data, str(path))
    if text is None:
        raise SweepUsageError(f"cannot read {path}: {problem}")
    mission = loads(text, str(path), dict(o.sets))  # MissionError: the caller shows it
    varied = [resolve_vary(spec, mission) for spec in o.vary]
    names = [v.name for v in varied]
    for name in names:
        if names.count(name) > 1:
            raise SweepUsageError(f"--vary {name} is given twice")
    for v in varied:
        if v.kind == "const" and v.target in o.sets:
            raise SweepUsageError(f"{v.target} is both fixed (--set) and varied (--vary)")
    note = _corners(text, str(path), o, varied)
    if note is not None:
        print(f"sotlang sweep: note: {note}", file=sys.stderr)
    return text, mission, varied


SWEEP_LOCK = "sweep.lock"


def _out_dir(o: SweepOptions, mission: CheckedMission) -> tuple[Path, Any]:
    """The sweep directory, locked for this sweep: refused if it is a file, holds a sweep
    already, holds anything else (no command overwrites what it did not write), cannot be
    written, or another sweep is writing it."""
    from runtime.io.rundir import DirectoryLock, RunDirectoryError, describe_entries
    from sotlang.execution import default_run_dir

    out = o.out or default_run_dir(f"{mission.name}-sweep")
    if out.exists() and not out.is_dir():
        raise SweepUsageError(f"--out {out} is a file, not a directory; choose another --out")

    def refuse_taken() -> None:
        if (out / "sweep.json").exists():
            raise SweepUsageError(f"{out} already holds a sweep (sweep.json); choose another --out")
        there = [e for e in _entries(out) if e != SWEEP_LOCK]
        if there:
            raise SweepUsageError(
                f"--out {out} is not empty: it holds {describe_entries(there)}; a sweep writes "
                "only into a new or empty directory: choose another --out"
            )

    refuse_taken()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SweepUsageError(f"cannot create the sweep directory {out}: {exc}") from None
    try:
        lock = DirectoryLock(out, SWEEP_LOCK, "sweep")
    except RunDirectoryError as exc:
        raise SweepUsageError(str(exc)) from None
    try:
        refuse_taken()  # again, now that no other sweep can start on it
    except BaseException:
        lock.release()
        raise
    return out, lock


def _entries(out: Path) -> list[str]:
    try:
        return os.listdir(out)
    except (FileNotFoundError, NotADirectoryError):
        return []
    except OSError as exc:
        raise SweepUsageError(f"cannot read {out}: {exc.strerror or exc}") from None


class SweepStopped(KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped the sweep; ``signal`` names it (``SIGINT``, ``SIGTERM``)."""

    def __init__(self, signal_name: str) -> None:
        super().__init__(signal_name)
        self.signal = signal_name


@contextlib.contextmanager
def _stopped_by_signals() -> Iterator[None]:
    """The first SIGTERM or Ctrl-C raises :class:`SweepStopped` (the workers are then stopped
    and ``sweep.json`` written); later ones are ignored until the sweep has wound down, so
    that they cannot cut that short (it takes at most the grace of the runs' SIGTERM)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    raised = False

    def handler(signum: int, frame: object) -> None:
        nonlocal raised
        if not raised:
            raised = True
            raise SweepStopped(signal.Signals(signum).name)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def sweep(mission_path: str | os.PathLike[str], options: SweepOptions) -> dict[str, Any]:
    """Run a sweep and return its report (``sweep.json``'s content).

    Raises SweepUsageError (or RayMissing) when it cannot start as asked, MissionError when
    the mission is invalid; KeyboardInterrupt stops the workers, leaves ``sweep.json``
    (``complete`` false) and propagates.
    """
    _validate(options)
    if options.backend == "ray":
        from sotlang.sweep.ray_backend import require_ray

        require_ray()
    path = Path(mission_path)
    text, mission, varied = _prepare(path, options)
    jobs = min(options.jobs or default_jobs(), options.runs)
    report = skeleton(path, mission, options, varied, jobs)
    draws = draw_runs(report["master_seed"], options.runs, varied)
    out, lock = _out_dir(options, mission)
    report["out"] = str(out)
    width = max(4, len(str(options.runs - 1)))
    names = {d.index: f"run-{d.index:0{width}d}" for d in draws}
    items = [_item(options, text, path, varied, d, out / names[d.index]) for d in draws]
    if options.faults and not report["options"]["faults_forwarded"]:
        print(
            "sotlang sweep: warning: this sotlang run takes no faults yet; "
            f"--fault {', '.join(options.faults)} recorded in sweep.json but not applied",
            file=sys.stderr,
        )
    try:
        with _stopped_by_signals():
            return _execute(report, items, draws, names, out, options, jobs)
    finally:
        lock.release()


def _item(
    o: SweepOptions, text: str, path: Path, varied: list[Varied], d: Draw, run_dir: Path
) -> WorkItem:
    return WorkItem(
        index=d.index,
        name=run_dir.name,
        out=str(run_dir),
        seed=d.seed,
        source=text,
        path=str(path),
        overrides=_overrides(o, varied, d),
        positions=_positions(varied, d),
        mode=o.mode,
        perception=o.perception,
        solver=o.solver,
        video=o.video,
        faults=dict(o.faults),
    )


def _execute(
    report: dict[str, Any],
    items: list[WorkItem],
    draws: tuple[Draw, ...],
    names: dict[int, str],
    out: Path,
    o: SweepOptions,
    jobs: int,
) -> dict[str, Any]:
    from sotlang.sweep.progress import SweepProgress

    wall0 = time.perf_counter()
    by_index: dict[int, dict[str, Any]] = {}
    json_path = out / "sweep.json"

    commands = {item.index: rerun_command(item) for item in items}

    def entries() -> list[dict[str, Any]]:
        return [
            {**run_entry(by_index[i], draws[i], names[i]), "command": commands[i]}
            for i in sorted(by_index)
        ]

    def update() -> None:
        report["runs"] = entries()
        report["aggregate"] = aggregate(report["runs"])
        report["unfinished"] = [d.index for d in draws if d.index not in by_index]
        report["unfinished_runs"] = [
            _unfinished(report, names[i], out) for i in report["unfinished"]
        ]
        report["wall_time_s"] = time.perf_counter() - wall0
        write_report(json_path, report)

    update()
    with SweepProgress(f"{report['mission']['name']} ×{o.runs}", o.runs, o.progress) as bar:

        def on_record(record: dict[str, Any]) -> None:
            index = int(record["index"])
            if index in by_index:
                return
            by_index[index] = record
            bar.done(record, names[index])
            update()

        try:
            _backend(o, items, jobs, on_record)
        except KeyboardInterrupt as exc:
            report["interrupted"] = True
            report["stopped_by"] = getattr(exc, "signal", "SIGINT")
            update()
            _page(report, out)
            raise
    report["complete"] = True
    update()
    _plot(report, out)
    _page(report, out)
    return report


def _unfinished(report: dict[str, Any], name: str, out: Path) -> dict[str, Any]:
    """A run without a record, and why: not started yet, running, or stopped by a signal."""
    started = (out / name).exists()
    stopped = report.get("stopped_by")
    if not started:
        why = f"not started: the sweep was stopped by {stopped}" if stopped else "not started"
    elif stopped:
        why = f"running when the sweep was stopped by {stopped}; its run directory has what it did"
    else:
        why = "running"
    return {"index": int(name.rsplit("-", 1)[1]), "name": name, "why": why, "run_dir": name}


def _backend(o: SweepOptions, items: list[WorkItem], jobs: int, on_record: Any) -> None:
    if o.backend == "ray":
        from sotlang.sweep.ray_backend import run_ray

        run_ray(items, jobs, on_record, o.timeout, o.address)
    else:
        from sotlang.sweep.local import run_local

        run_local(items, jobs, on_record, o.timeout)


def _page(report: dict[str, Any], out: Path) -> None:
    """``sweep.html``, last: like the plot, a failure of it is noted, never fatal."""
    from sotlang.sweep.page import write_sweep_page

    try:
        write_sweep_page(report, out)
    except Exception as exc:
        report["page_error"] = f"{type(exc).__name__}: {exc}"
        write_report(out / "sweep.json", report)


def _plot(report: dict[str, Any], out: Path) -> None:
    from sotlang.sweep.plot import plot_sweep

    try:
        plot_sweep(report, out / "sweep.png")
    except Exception as exc:  # a figure must never hide the outcome of the sweep
        report["plot_error"] = f"{type(exc).__name__}: {exc}"
        write_report(out / "sweep.json", report)
