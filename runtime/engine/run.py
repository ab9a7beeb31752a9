"""Run a mission to its end and write its run directory (DESIGN.md §5.3).

:func:`run_mission` never loses what it wrote: events are durable as they happen, the log goes
to disk in chunks about once per wall second (:mod:`runtime.io.ticklog`) and is merged into
``log.npz`` at the end, and ``summary.json`` is written whatever happened — a success, a failure
(a ``fail`` rule, a fall, the time limit), an internal error (outcome ``error``, with
``error.txt`` holding the traceback), or an interrupt (Ctrl-C or SIGTERM: outcome
``interrupted``, ``signal`` naming it).

An interrupt ends the run *between* two ticks: the signal handler only asks, and the loop stops
before its next tick. An exception raised by a handler in the middle of a tick could land inside
a compiled kernel (numba's eq. (1) and triangulation), which then fails with a ``SystemError``
instead of the interrupt. A second signal, while the first is pending, interrupts at once (a
setup that hangs).

The handlers stay installed until the run directory is written: once the run has ended (the
*record* phase) a signal is noted and never raises, so a second Ctrl-C, or a sweep's SIGTERM
after its timeout, cannot cut the writing of ``summary.json`` and ``log.npz``. Only the figures,
drawn last, and the page, are cut short by a signal (``plots_skipped``, ``report_skipped`` say
so). The order of the record: ``summary.json`` first (small), then ``log.npz`` (the chunks stay
readable until it is whole), the video's end, the figures, ``report.html`` (its times are those
of the record before it), and ``summary.json`` again with the final wall time.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from runtime.analysis.run_warnings import run_warnings
from runtime.choices import LABELS
from runtime.engine.engine import Engine
from runtime.engine.estimation_errors import estimation_errors
from runtime.engine.events import Event
from runtime.engine.logrow import CAMERA_POSITIONS, CAMERA_XMATS
from runtime.engine.metrics import mission_metrics, timing_stats
from runtime.engine.plan import MissionPlan
from runtime.engine.recorder import Recorder
from runtime.engine.recording import recording_meta
from runtime.engine.replay import replay_summary
from runtime.engine.rules_apply import Outcome
from runtime.errors import RuntimeFault
from runtime.run_options import OptionError, RunOptions, time_limit

__all__ = ["LABELS", "Progress", "run_mission"]


@dataclass(frozen=True)
class Progress:
    """What a progress display shows, every tenth of a simulated second."""

    t: float  # simulated time, s
    ticks: int
    wall_s: float  # wall time of the control loop so far, s
    stack: tuple[str, ...]

    @property
    def real_time_factor(self) -> float:
        """Simulated time over the control loop's wall time (as ``summary.json``'s)."""
        return self.t / self.wall_s if self.wall_s > 0 else float("nan")


def run_mission(
    plan: MissionPlan,
    options: RunOptions,
    progress: Callable[[Progress], None] | None = None,
) -> dict[str, Any]:
    """Run ``plan`` with ``options``; write ``options.out``; return the summary.

    The wall time is split in three: ``setup_s`` (the scene, the walking pattern, the first
    images), ``loop_s`` (the control loop) and ``record_s`` (closing the workers, writing the
    log, the video's end and the figures); ``wall_time_s`` is their sum. ``real_time_factor`` is
    simulated time over ``loop_s``. Raises :class:`runtime.io.RunDirectoryError` (before anything
    runs) when ``options.out`` cannot be this run's directory.
    """
    wall0 = time.perf_counter()
    if options.out is None:
        raise OptionError("run_mission needs the run directory: RunOptions(out=...)")
    recorder = Recorder(options.out, options.video_fps if options.video else None, options.frames)
    stop = _Stop()
    try:
        with _signals_stop(stop):
            return _run(plan, options, progress, recorder, stop, wall0)
    finally:
        recorder.release()


def _run(
    plan: MissionPlan,
    options: RunOptions,
    progress: Callable[[Progress], None] | None,
    recorder: Recorder,
    stop: _Stop,
    wall0: float,
) -> dict[str, Any]:
    events: list[dict[str, Any]] = []
    engine: Engine | None = None
    outcome: Outcome
    timing = {"setup_s": 0.0, "loop_s": 0.0, "record_s": 0.0}

    def on_event(event: Event) -> None:
        record = event.as_json()  # the line of events.jsonl, which the metrics read
        recorder.event(record)
        events.append(record)

    try:
        try:
            record_dir = recorder.recording_dir() if options.record else None
            engine = Engine.build(plan, options, record_dir)
            engine.on_event = on_event
            engine.log = recorder.log
            if engine.reports is not None:
                engine.reports.on_frames = recorder.key_frames
                engine.reports.on_video = recorder.video_frame
            _static_channels(recorder, engine)
            on_event(_record(engine, "start", []))
            if options.frames:
                engine.save_key_frames("t000.00s_start")
            timing["setup_s"] = time.perf_counter() - wall0
            _loop(engine, plan.control_dt, progress, timing, stop)
            assert engine.outcome is not None  # the loop ends only with an outcome
            outcome = engine.outcome
            if options.frames:
                engine.save_key_frames(f"t{engine.t:06.2f}s_end")
        finally:
            stop.record()  # from here on a signal never raises: the record is written whole
    except KeyboardInterrupt:
        outcome = Outcome("interrupted", f"interrupted by {stop.signal_name or 'SIGINT'}")
    except RuntimeFault as exc:
        outcome = Outcome("error", str(exc))
        recorder.error(traceback.format_exc())
    except Exception as exc:  # an internal fault: keep the run directory readable
        outcome = Outcome("error", f"internal error: {type(exc).__name__}: {exc}")
        recorder.error(traceback.format_exc())
    if not timing["setup_s"]:
        timing["setup_s"] = time.perf_counter() - wall0 - timing["loop_s"]
    if engine is not None:  # first: the video worker writes the frames it holds
        with contextlib.suppress(Exception):
            engine.close()
        on_event(_record(engine, outcome.status, [outcome.reason]))
    summary = _summary(plan, options, engine, outcome, events, recorder, timing)
    if outcome.status == "interrupted":
        summary["signal"] = stop.signal_name or "SIGINT"
    _set_wall_time(summary, timing, wall0)
    recorder.summary(summary)
    try:
        recorder.save_log()
        if engine is not None and engine.c.recording is not None:
            _save_recording(engine, plan, options, recorder)
            summary["recording"] = engine.c.recording.summary()
    finally:
        with contextlib.suppress(Exception):
            recorder.close_video()
    if options.plots:
        _plots(recorder, events, summary, plan, stop)
    if options.report:
        _set_wall_time(summary, timing, wall0)  # the page's times: all but its own writing
        _report(recorder, events, summary, plan, stop)
    recorder.events.close()
    _set_wall_time(summary, timing, wall0)
    recorder.summary(summary)
    return summary


def _save_recording(
    engine: Engine, plan: MissionPlan, options: RunOptions, recorder: Recorder
) -> None:
    """``recording/``: the stream the controller received and sent, with what a replay needs
    to run it again (:mod:`runtime.engine.recording`)."""
    writer = engine.c.recording
    assert writer is not None
    private = recorder.log.private_arrays()
    meta = recording_meta(plan, options, engine.c.controlled, engine.c.truth.camera_index)
    writer.save(meta, {"xmat": private[CAMERA_XMATS], "position": private[CAMERA_POSITIONS]})


def _set_wall_time(summary: dict[str, Any], timing: dict[str, float], wall0: float) -> None:
    """``wall_time_s`` = ``setup_s`` + ``loop_s`` + ``record_s``, the record taking the rest."""
    wall = time.perf_counter() - wall0
    summary["wall_time_s"] = wall
    summary["record_s"] = max(0.0, wall - summary["setup_s"] - summary["loop_s"])


def _loop(
    engine: Engine,
    dt: float,
    progress: Callable[[Progress], None] | None,
    timing: dict[str, float],
    stop: _Stop,
) -> None:
    every = max(1, round(0.1 / dt))
    loop0 = time.perf_counter()
    try:
        while engine.outcome is None:
            if stop.is_set():
                raise KeyboardInterrupt
            engine.tick()
            if progress is not None and engine.k % every == 0:
                wall = time.perf_counter() - loop0
                progress(Progress(engine.t, engine.k, wall, tuple(engine.stack)))
    finally:
        timing["loop_s"] = time.perf_counter() - loop0


def _record(engine: Engine, action: str, why: list[str]) -> Event:
    """An event that no rule made: the start and the outcome."""
    return Event(engine.t, engine.k, action, engine.stack.tasks, tuple(why))


def _static_channels(recorder: Recorder, engine: Engine) -> None:
    log = recorder.log
    log.set_static("task_names", list(engine.c.tasks))
    log.set_static("controlled_joints", list(engine.c.controlled))
    for group, joints in engine.robot.profile.joint_groups.items():
        if set(joints) <= set(engine.c.controlled):
            cols = [engine.c.controlled.index(j) for j in joints]
            log.set_static(f"group/{group}", np.array(cols, dtype=np.int64))
    log.set_static("figure/joint_velocities", list(engine.robot.profile.figure_groups))


def _summary(
    plan: MissionPlan,
    options: RunOptions,
    engine: Engine | None,
    outcome: Outcome,
    events: list[dict[str, Any]],
    recorder: Recorder,
    timing: dict[str, float],
) -> dict[str, Any]:
    log = recorder.log.arrays()
    sim_time = engine.t if engine is not None else 0.0
    fell = bool(engine is not None and engine.backend.fell())
    holders = sorted(
        (obj, gripper)
        for (gripper, obj), now in (engine.grippers_held.items() if engine else [])
        if now
    )
    held = sorted({obj for obj, _ in holders})
    held_by = {obj: " and ".join(g for o, g in holders if o == obj) for obj in held}
    seed = plan.seed if options.seed is None else options.seed
    limit, source = time_limit(plan.time_limit, options)
    summary: dict[str, Any] = {
        "mission": plan.name,
        "robot": plan.robot,
        "outcome": outcome.status,
        "reason": outcome.reason,
        "mode": options.mode,
        "mode_label": LABELS[options.mode]
        if options.replay is None
        else f"replay of a recorded run ({LABELS[options.mode]})",
        "perception": options.perception,
        "perception_label": LABELS.get(options.perception, options.perception),
        "solver": options.solver,
        "seed": seed,
        "sim_time_s": sim_time,
        "wall_time_s": None,  # s, setup_s + loop_s + record_s: set by run_mission
        "setup_s": timing["setup_s"],  # s, models, scene, walking pattern, first images
        "loop_s": timing["loop_s"],  # s, the control loop
        "record_s": timing["record_s"],  # s, the run directory once the run ended
        # simulated time over loop_s (the setup and the record are not the robot's time)
        "real_time_factor": sim_time / timing["loop_s"] if timing["loop_s"] > 0 else None,
        "time_limit_s": limit,  # s, the run ends in failure there
        "time_limit_source": source,  # "mission" (its `limit`), "default" or "run" (an option)
        "time_limit_default": source == "default",
        "ended_by_time_limit": _ended_by_time_limit(plan, limit, engine, outcome),
        "ticks": engine.k if engine is not None else 0,
        "fell": fell,
        "held": held,
        "held_by": held_by,  # object -> the gripper holding it ("a and b" for two)
        "tick_ms": timing_stats(np.asarray(log.get("tick_ms", []), float)),
        "solve_ms": timing_stats(np.asarray(log.get("solve_ms", []), float)),
        "events": len(events),
        "source": plan.source_path,
        "out": str(options.out),
        "faults": options.faults.describe() if options.faults.any else None,
        # what the controller drove: the simulation, or a recorded run's stream (a replay)
        "backend": "replay" if options.replay is not None else "simulation",
    }
    if options.replay is not None and engine is not None:
        summary["replay"] = replay_summary(options.replay, engine.c.port)
    if engine is not None:
        summary.update(mission_metrics(plan, engine.robot.profile, log, events))
        summary["perception_stats"] = engine.c.perception.summary()
        summary["estimation"] = estimation_errors(log, plan.control_dt)
    summary["warnings"] = run_warnings(plan, log, events, summary)  # what a success may hide
    return summary


def _ended_by_time_limit(
    plan: MissionPlan, limit: float, engine: Engine | None, outcome: Outcome
) -> bool:
    """Whether the engine's time limit (s), not a rule or a fall, ended the run."""
    if engine is None or outcome.status != "failure":
        return False
    at_limit = engine.k * plan.control_dt >= limit - 1e-9
    return at_limit and outcome.reason.startswith("no rule ended the mission within")


def _plots(
    recorder: Recorder,
    events: list[dict[str, Any]],
    summary: dict[str, Any],
    plan: MissionPlan,
    stop: _Stop,
) -> None:
    """The figures, unless a signal came once the run ended: then, or if one comes while they
    are drawn, they are skipped (the summary and the log are already written)."""
    from runtime.reports.plots import centring_views, write_plots

    skipped: dict[str, str] = {}
    try:
        if stop.late_signal is None:
            try:
                stop.phase = _PLOTS
                views = centring_views(plan.tasks)  # Fig. 3: the centring task's object, camera
                log = recorder.log.arrays()
                _, skipped = write_plots(log, events, recorder.plots_dir(), views)
            finally:
                stop.phase = _RECORD
    except _PlotsCut:
        pass
    except Exception as exc:  # a figure must never hide the outcome of the run
        skipped = {"*": f"plotting failed: {type(exc).__name__}: {exc}"}
    if stop.late_signal is not None:
        skipped = {"*": f"skipped: {stop.late_signal} while the run directory was written"}
    if skipped:
        summary["plots_skipped"] = skipped


def _report(
    recorder: Recorder,
    events: list[dict[str, Any]],
    summary: dict[str, Any],
    plan: MissionPlan,
    stop: _Stop,
) -> None:
    """``report.html`` (:mod:`runtime.reports.page`), last of all: a signal once the run ended,
    or a failure of the page, skips it alone (``report_skipped`` says why)."""
    from runtime.reports.page import write_report
    from runtime.reports.plots import centring_views

    skipped = None
    try:
        if stop.late_signal is None:
            try:
                stop.phase = _PLOTS
                write_report(
                    recorder.report_dir(),
                    summary=summary,
                    events=events,
                    log=recorder.log.arrays(),
                    views=centring_views(plan.tasks),
                )
            finally:
                stop.phase = _RECORD
    except _PlotsCut:
        pass
    except Exception as exc:  # the page must never hide the outcome of the run
        skipped = f"report failed: {type(exc).__name__}: {exc}"
    if stop.late_signal is not None:
        skipped = f"skipped: {stop.late_signal} while the run directory was written"
    if skipped:
        summary["report_skipped"] = skipped


class _PlotsCut(Exception):
    """A signal while the figures or the page are made: they are given up."""


_RUN, _RECORD, _PLOTS = "run", "record", "plots"


class _Stop:
    """What the signal handlers ask, by phase of the run.

    ``run``: the first SIGTERM or Ctrl-C sets the stop (the loop ends before its next tick), a
    second raises KeyboardInterrupt at once. ``record`` (the run has ended, its directory is
    being written): a signal is noted and never raises. ``plots``: a signal raises
    :class:`_PlotsCut`, which gives up the figures alone.
    """

    def __init__(self) -> None:
        self._event = threading.Event()
        self.phase = _RUN
        self.signal_name: str | None = None  # the signal that stopped the run
        self.late_signal: str | None = None  # the first signal once the run had ended

    def is_set(self) -> bool:
        return self._event.is_set()

    def record(self) -> None:
        self.phase = _RECORD

    def handle(self, signum: int, frame: object) -> None:
        name = signal.Signals(signum).name
        if self.phase == _RUN:
            if self._event.is_set():
                raise KeyboardInterrupt
            self.signal_name = name
            self._event.set()
            return
        self.late_signal = self.late_signal or name
        if self.phase == _PLOTS:
            raise _PlotsCut


@contextlib.contextmanager
def _signals_stop(stop: _Stop) -> Iterator[None]:
    """SIGTERM and Ctrl-C go to ``stop`` until the run directory is written (:class:`_Stop`).
    Ctrl-C is left alone where it is ignored (a sweep's worker: its parent handles it)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    signals = [signal.SIGTERM]
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signals.append(signal.SIGINT)
    previous = {sig: signal.signal(sig, stop.handle) for sig in signals}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
