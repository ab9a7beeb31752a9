"""Where a mission run spends its wall time, stage by stage, measured in one run.

    python benchmarks/bench_engine.py [MISSION] [--runs kinematic/oracle dynamic/camera ...]
                                      [--max-time S] [--rounds 30]

Runs ``MISSION`` (default: the showcase) through :func:`runtime.engine.run_mission` in each
``mode/perception`` asked for (``mode/perception/video`` also writes the video), with every stage
of the tick wrapped in a timer, and prints:

* **outside the loop**: the setup (robot, scene with its convex finger pieces, GL context,
  walking pattern, tasks, the first key frames) and the reports after the loop (log, plots),
  each timed apart;
* **per stage of the tick** (DESIGN.md §4.1 order): the stage's own time (nested stages
  subtracted: the rows add up to the loop), wall and CPU, in ms per tick and per simulated
  second, its share of the loop's CPU time, and its CPU cost in units of the baseline tick of
  ``benchmarks/bench_solvers.py`` (the paper's stack: Jacobians + plain numpy eq. (1)) measured in
  the same process (``× np tick``); ``× np eq1`` is the same against the baseline solve alone;
* the real-time factor (simulated time over the loop's wall time, as ``summary.json`` says), the
  one the CPU time allows (what a run gets on free cores), and both without the key frames and
  the video rendered inside the loop.

CPU time (the process's, the software renderer's threads included) is the measure because the
machine is shared: wall time includes the waits for a core. The baselines are measured before and
after the missions, in rounds; their median CPU times are the unit. Timers cost about 1 µs per
wrapped call, some 35 calls per tick: on a 1 ms kinematic tick that is a fifth of it, so each
``mode/perception`` is also run bare (no timer) ``--bare`` times (default 3) and its real-time
factor printed last, as ``sotlang run`` would get it: the median, with the lowest and the highest
(on a shared machine one run's CPU time per tick varies by a quarter from one run to the next).
"""

from __future__ import annotations

import argparse
import functools
import math
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

T_IMPORT = time.perf_counter()
import sotlang  # noqa: E402
from runtime.engine import RunOptions, run_mission  # noqa: E402
from sotlang.compiler import compile_mission  # noqa: E402

IMPORT_S = time.perf_counter() - T_IMPORT
SHOWCASE = Path(__file__).resolve().parents[1] / "missions" / "grasp_while_walking.sot"
ESTIMATOR_STAGE = "estimate: base, CoM, ZMP (estimator)"


@dataclass
class StageTimer:
    """Inclusive and exclusive (own) wall and CPU time of named, possibly nested stages.

    CPU time is the calling thread's (``time.thread_time``): on a machine shared with other work
    it varies much less than wall time, which includes the waits for a core. Stages of the
    control loop run in the main thread; those that run in another thread (the camera and
    reports workers) are kept apart, per thread name, with their own nesting. The process's CPU
    time over the loop (every thread: the workers and the software renderer's too) is kept too.
    """

    loop_stage: str = "tick: other"  # stages nested in this one are the loop's
    own: dict[str, float] = field(default_factory=dict)  # loop stages, wall s
    own_cpu: dict[str, float] = field(default_factory=dict)  # loop stages, CPU s
    outside: dict[str, float] = field(default_factory=dict)  # setup and reports, wall s
    calls: dict[str, int] = field(default_factory=dict)
    worker: dict[str, list[float]] = field(default_factory=dict)  # name -> wall, CPU, calls
    loop_process_cpu: list[float] = field(default_factory=lambda: [math.nan, math.nan])
    _local: threading.local = field(default_factory=threading.local)
    _depth_in_loop: int = 0

    def _stack(self) -> list[list[float]]:
        stack = getattr(self._local, "stack", None)
        if stack is None:
            stack = self._local.stack = []
        return stack

    def enter(self, name: str) -> list[float]:
        """Start stage ``name``; give the returned frame to :meth:`exit`."""
        frame = [time.perf_counter(), 0.0, time.thread_time(), 0.0]
        self._stack().append(frame)
        if _in_main_thread() and name == self.loop_stage:
            self._depth_in_loop += 1
            if math.isnan(self.loop_process_cpu[0]):
                self.loop_process_cpu[0] = time.process_time()
        return frame

    def exit(self, name: str, frame: list[float]) -> None:
        """End stage ``name`` (its own time: the elapsed time less its nested stages')."""
        elapsed = time.perf_counter() - frame[0]
        cpu = time.thread_time() - frame[2]
        stack = self._stack()
        stack.pop()
        if stack:
            stack[-1][1] += elapsed
            stack[-1][3] += cpu
        if not _in_main_thread():
            entry = self.worker.setdefault(
                f"{threading.current_thread().name.split('_')[0]}: {name}", [0.0, 0.0, 0]
            )
            entry[0] += elapsed - frame[1]
            entry[1] += cpu - frame[3]
            entry[2] += 1
            return
        in_loop = self._depth_in_loop > 0
        if name == self.loop_stage:
            self._depth_in_loop -= 1
            self.loop_process_cpu[1] = time.process_time()
        bucket = self.own if in_loop else self.outside
        bucket[name] = bucket.get(name, 0.0) + elapsed - frame[1]
        if in_loop:
            self.own_cpu[name] = self.own_cpu.get(name, 0.0) + cpu - frame[3]
            self.calls[name] = self.calls.get(name, 0) + 1

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        frame = self.enter(name)
        try:
            yield
        finally:
            self.exit(name, frame)

    def wrap(self, owner: Any, attr: str, name: str) -> Callable[[], None]:
        """Time every call of ``owner.attr`` as stage ``name``; returns the undo."""
        original = getattr(owner, attr)
        enter, exit_ = self.enter, self.exit

        @functools.wraps(original)
        def timed(*args: Any, **kwargs: Any) -> Any:
            frame = enter(name)
            try:
                return original(*args, **kwargs)
            finally:
                exit_(name, frame)

        setattr(owner, attr, timed)
        return lambda: setattr(owner, attr, original)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _targets() -> list[tuple[Any, str, str]]:
    """(owner, attribute, stage) of every timed stage, outermost first."""
    import runtime.engine.engine as eng
    import runtime.stack.controller as ctl
    from runtime.balance.stabilizer import Stabilizer
    from runtime.engine.camera_ticks import CameraTicks
    from runtime.engine.grasps import GraspBook
    from runtime.engine.logrow import LogRow
    from runtime.engine.recorder import Recorder
    from runtime.engine.report_frames import ReportFrames
    from runtime.engine.world import EngineWorld
    from runtime.estimation.base import BaseEstimator
    from runtime.estimation.grasp import GraspDetector
    from runtime.perception.base import Perception
    from runtime.reports import plots
    from runtime.rules.engine import RuleEngine
    from runtime.sim.port import SimulationPort
    from runtime.sim.render import OffscreenRenderer
    from runtime.sim.simulation import Simulation
    from runtime.tasks.base import TASK_KINDS
    from runtime.walking.pattern import WalkingPattern

    targets: list[tuple[Any, str, str]] = [
        (eng.Engine, "tick", "tick: other"),
        (WalkingPattern, "leg_reference", "walking reference"),
        (eng, "KinematicState", "kinematic state (Pinocchio)"),
        (SimulationPort, "read", "sense: port read (sensors)"),
        (BaseEstimator, "update", ESTIMATOR_STAGE),
        (CameraTicks, "sense", "sense: other"),
        (Simulation, "render", "sense: render cameras"),
        (Perception, "observe", "sense: perception observe (30 Hz)"),
        (Perception, "predict", "sense: perception predict"),
        (Perception, "estimates", "perception estimates"),
        (GraspBook, "observe", "grasp events"),
        (GraspDetector, "update", "grasp detection (gripper sensors)"),
        (Stabilizer, "correct", "balance stabiliser (on the estimate)"),
        (EngineWorld, "refresh", "rule world refresh"),
        (RuleEngine, "step", "rules: evaluation"),
        (eng, "apply_firings", "rules: actions"),
        (ReportFrames, "key_images", "key frames (render)"),
        (eng.Engine, "save_key_frames", "key frames (grab)"),
        (OffscreenRenderer, "render", "render an image"),
        (Perception, "_process", "perception: frame to stereo points"),
        (Recorder, "key_frames", "key frames (write png)"),
        (ctl.StackController, "step", "solve: controller other"),
        (ctl, "nullspace_decompose", "solve: eq. (1) solver"),
        (ctl, "hqp_solve", "solve: HQP solver"),
        (ReportFrames, "video", "video: render"),
        (Recorder, "video_frame", "video: compose and encode"),
        (Simulation, "step", "simulation step"),
        (LogRow, "build", "log row"),
        (Recorder, "tick", "log append + checkpoint"),
        (Recorder, "finish", "after loop: save log, close video"),
        (plots, "write_plots", "after loop: plots"),
    ]
    for cls in TASK_KINDS.values():
        targets.append((cls, "evaluate", "solve: task e, J"))
        targets.append((cls, "reference", "solve: task e, J"))
    return targets


def _setup_targets() -> list[tuple[Any, str, str]]:
    import runtime.engine.setup as setup
    import runtime.sim.simulation as simulation
    from runtime.sim.render import OffscreenRenderer

    return [
        (setup, "load_robot", "setup: robot model"),
        (simulation, "build_scene", "setup: scene (convex finger pieces)"),
        (setup, "leg_reference_provider", "setup: walking pattern"),
        (setup, "make_task", "setup: tasks"),
        (OffscreenRenderer, "__init__", "setup: GL context"),
    ]


@dataclass(frozen=True)
class RunResult:
    label: str
    summary: dict[str, Any]
    own: dict[str, float]
    own_cpu: dict[str, float]
    outside: dict[str, float]
    calls: dict[str, int]
    compile_s: float
    worker: dict[str, list[float]]
    loop_process_cpu: float


def _options(out: str, label: str, args: argparse.Namespace) -> RunOptions:
    """The run options of a ``mode/perception[/video][/record]`` label (``record``: the
    sensor stream recorded, as ``sotlang run`` does by default)."""
    mode, perception, *rest = label.split("/")
    unknown = set(rest) - {"video", "record"}
    if unknown:
        raise SystemExit(f"bench_engine: {label}: unknown {', '.join(sorted(unknown))}")
    return RunOptions(
        out=Path(out),
        mode=mode,
        perception=perception,
        video="video" in rest,
        record="record" in rest,
        max_time=args.max_time,
    )


def run_once(mission: Path, label: str, args: argparse.Namespace) -> RunResult:
    timer = StageTimer()
    undo = [timer.wrap(*t) for t in _targets() + _setup_targets()]
    try:
        t0 = time.perf_counter()
        plan = compile_mission(sotlang.load(mission))
        compile_s = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as out, timer.stage("run_mission: other"):
            summary = run_mission(plan, _options(out, label, args))
    finally:
        for u in reversed(undo):
            u()
    first, last = timer.loop_process_cpu
    return RunResult(
        label,
        summary,
        timer.own,
        timer.own_cpu,
        timer.outside,
        timer.calls,
        compile_s,
        timer.worker,
        last - first,
    )


def bare_factor(mission: Path, label: str, args: argparse.Namespace) -> float:
    """The real-time factor of the run without any timer (what ``sotlang run`` reports)."""
    plan = compile_mission(sotlang.load(mission))
    with tempfile.TemporaryDirectory() as out:
        return float(run_mission(plan, _options(out, label, args))["real_time_factor"])


def baselines(rounds: int) -> dict[str, list[float]]:
    """CPU seconds per call of bench_solvers' baselines: numpy eq. (1), and Jacobians + it."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_solvers import PaperStack, eq1_numpy

    from runtime.robots.model import load_robot
    from runtime.robots.sampling import random_configuration

    robot = load_robot("talos")
    stack = PaperStack(robot)
    qs = [robot.q_reference.copy()] + [
        random_configuration(robot, s, spread=0.1, tilt=0.05) for s in range(5)
    ]
    levels = [stack.levels(q) for q in qs]
    out: dict[str, list[float]] = {"solve": [], "tick": []}
    batch = 20
    for r in range(rounds):
        i = r % len(qs)
        t0 = time.process_time()
        for _ in range(batch):
            eq1_numpy(levels[i])
        out["solve"].append((time.process_time() - t0) / batch)
        t0 = time.process_time()
        for _ in range(batch):
            eq1_numpy(stack.levels(qs[i]))
        out["tick"].append((time.process_time() - t0) / batch)
    return out


def report(result: RunResult, base_tick: float, base_solve: float) -> None:
    s = result.summary
    ticks, sim_s, loop_s = s["ticks"], s["sim_time_s"], s["loop_s"]
    loop_cpu = sum(result.own_cpu.values())
    worker_cpu = sum(cpu for _, cpu, _ in result.worker.values())
    print(
        f"\n== {result.label}: {s['outcome']} at t = {sim_s:.3f} s, {ticks} ticks; "
        f"real-time factor {s['real_time_factor']:.2f}× (loop {loop_s:.2f} s wall); CPU over "
        f"the loop: control thread {loop_cpu:.2f} s ({sim_s / loop_cpu:.2f}× if it had a core "
        f"to itself), workers {worker_cpu:.2f} s, whole process {result.loop_process_cpu:.2f} s "
        f"(the software renderer's threads too); setup {s['setup_s']:.2f} s, run_mission "
        f"{s['wall_time_s']:.2f} s, compile {result.compile_s:.2f} s"
    )
    for name, sec in sorted(result.outside.items(), key=lambda kv: -kv[1]):
        print(f"   outside the loop: {name:44s} {sec:8.3f} s")
    print(
        f"   {'stage (own time)':40s} {'calls':>6s} {'ms/tick':>8s} {'CPU ms':>7s} "
        f"{'ms/sim s':>9s} {'CPU ms/sim s':>12s} {'% CPU':>6s} {'× np tick':>10s} {'× np eq1':>9s}"
    )
    wall_total = 0.0
    for name, cpu in sorted(result.own_cpu.items(), key=lambda kv: -kv[1]):
        wall = result.own[name]
        wall_total += wall
        per_tick = cpu / ticks
        print(
            f"   {name:40s} {result.calls[name]:6d} {1e3 * wall / ticks:8.3f} "
            f"{1e3 * per_tick:7.3f} {1e3 * wall / sim_s:9.1f} {1e3 * cpu / sim_s:12.1f} "
            f"{100 * cpu / loop_cpu:5.1f}% {per_tick / base_tick:10.3f} "
            f"{per_tick / base_solve:9.3f}"
        )
    print(
        f"   {'sum of stages':40s} {'':6s} {1e3 * wall_total / ticks:8.3f} "
        f"{1e3 * loop_cpu / ticks:7.3f} {1e3 * wall_total / sim_s:9.1f} "
        f"{1e3 * loop_cpu / sim_s:12.1f} {'':6s} {loop_cpu / ticks / base_tick:10.3f}"
    )
    for name, (wall, cpu, calls) in sorted(result.worker.items(), key=lambda kv: -kv[1][1]):
        print(
            f"   in a worker: {name:53s} {calls:6d} calls, {1e3 * wall / calls:7.2f} ms wall "
            f"each, {1e3 * cpu / sim_s:7.1f} CPU ms/sim s (its thread)"
        )
    if ESTIMATOR_STAGE in result.own_cpu:
        cpu = result.own_cpu[ESTIMATOR_STAGE] / result.calls[ESTIMATOR_STAGE]
        wall = result.own[ESTIMATOR_STAGE] / result.calls[ESTIMATOR_STAGE]
        print(
            f"   the estimator's cost per tick: {1e6 * cpu:.1f} µs CPU ({1e6 * wall:.1f} µs wall), "
            f"{100 * cpu * ticks / loop_cpu:.1f} % of the loop's CPU"
        )
    images = sum(result.own.get(k, 0.0) for k in _IMAGE_STAGES)
    images_cpu = sum(result.own_cpu.get(k, 0.0) for k in _IMAGE_STAGES)
    print(
        f"   key frames and video in the loop: {images:.2f} s wall, {images_cpu:.2f} s CPU; "
        f"without them the real-time factor would be {sim_s / (loop_s - images):.2f}× "
        f"({sim_s / (loop_cpu - images_cpu):.2f}× with a core to itself)"
    )


_IMAGE_STAGES = (
    "key frames (render)",
    "key frames (grab)",
    "key frames (write png)",
    "video: render",
    "video: compose and encode",
)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("mission", nargs="?", type=Path, default=SHOWCASE)
    parser.add_argument(
        "--runs",
        nargs="+",
        default=["kinematic/oracle", "dynamic/camera"],
        metavar="MODE/PERCEPTION[/video][/record]",
    )
    parser.add_argument("--max-time", type=float, default=120.0, help="end the mission here (s)")
    parser.add_argument("--rounds", type=int, default=30, help="rounds of each baseline")
    parser.add_argument("--bare", type=int, default=3, help="bare runs of each MODE/PERCEPTION")
    args = parser.parse_args()

    samples = baselines(args.rounds)
    results = [run_once(args.mission, label, args) for label in args.runs]
    bare = [
        [bare_factor(args.mission, label, args) for _ in range(max(1, args.bare))]
        for label in args.runs
    ]
    after = baselines(args.rounds)
    base_solve = statistics.median(samples["solve"] + after["solve"])
    base_tick = statistics.median(samples["tick"] + after["tick"])
    print(
        f"{args.mission.name}: imports {IMPORT_S:.2f} s; baselines of bench_solvers (median "
        f"CPU time): numpy eq.(1) {1e6 * base_solve:.0f} µs, tick = Jacobians + numpy eq.(1) "
        f"{1e6 * base_tick:.0f} µs"
    )
    for result in results:
        report(result, base_tick, base_solve)
    factors = ", ".join(f"{r.label} {r.summary['real_time_factor']:.2f}×" for r in results)
    print(f"\nreal-time factors, timed runs: {factors}")
    factors = ", ".join(
        f"{r.label} {statistics.median(f):.2f}× ({min(f):.2f}–{max(f):.2f})"
        for r, f in zip(results, bare, strict=True)
    )
    runs = len(bare[0])
    print(f"real-time factors, bare runs (no timers; median of {runs}, lowest–highest): {factors}")


if __name__ == "__main__":
    main()
