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
  subtracted: the rows add up to the loop) in ms per tick and in ms of wall time per simulated
  second, its share of the loop, and its cost in units of the baseline tick of
  ``benchmarks/bench_solvers.py`` (the paper's stack: Jacobians + plain numpy eq. (1)) measured in
  the same process (``× np tick``); ``× np eq1`` is the same against the baseline solve alone;
* the real-time factor (simulated time over the loop's wall time, as ``summary.json`` says), and
  what it would be without the key frames and the video rendered inside the loop.

The baselines are measured before and after the missions, interleaved in rounds; their medians
are the unit, so the ratios hold on a loaded machine where the absolute times do not. Timers cost
about 1 µs per wrapped call, so a run is ~1-2 % slower than bare.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import tempfile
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


@dataclass
class StageTimer:
    """Inclusive and exclusive (own) time of named, possibly nested stages."""

    loop_stage: str = "tick: other"  # stages nested in this one are the loop's
    own: dict[str, float] = field(default_factory=dict)  # loop stages
    outside: dict[str, float] = field(default_factory=dict)  # setup and reports
    calls: dict[str, int] = field(default_factory=dict)
    _stack: list[list[float]] = field(default_factory=list)  # [start, time of children]
    _depth_in_loop: int = 0

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        frame = [time.perf_counter(), 0.0]
        self._stack.append(frame)
        entering = name == self.loop_stage
        self._depth_in_loop += entering
        in_loop = self._depth_in_loop > 0
        try:
            yield
        finally:
            elapsed = time.perf_counter() - frame[0]
            self._stack.pop()
            self._depth_in_loop -= entering
            if self._stack:
                self._stack[-1][1] += elapsed
            bucket = self.own if in_loop else self.outside
            bucket[name] = bucket.get(name, 0.0) + elapsed - frame[1]
            if in_loop:
                self.calls[name] = self.calls.get(name, 0) + 1

    def wrap(self, owner: Any, attr: str, name: str) -> Callable[[], None]:
        """Time every call of ``owner.attr`` as stage ``name``; returns the undo."""
        original = getattr(owner, attr)

        @functools.wraps(original)
        def timed(*args: Any, **kwargs: Any) -> Any:
            with self.stage(name):
                return original(*args, **kwargs)

        setattr(owner, attr, timed)
        return lambda: setattr(owner, attr, original)


def _targets() -> list[tuple[Any, str, str]]:
    """(owner, attribute, stage) of every timed stage, outermost first."""
    import runtime.engine.engine as eng
    import runtime.stack.controller as ctl
    from runtime.engine.recorder import Recorder
    from runtime.engine.world import EngineWorld
    from runtime.perception.base import Perception
    from runtime.reports import plots
    from runtime.rules.engine import RuleEngine
    from runtime.sim.simulation import Simulation
    from runtime.tasks.base import TASK_KINDS
    from runtime.walking.pattern import WalkingPattern

    targets: list[tuple[Any, str, str]] = [
        (eng.Engine, "tick", "tick: other"),
        (WalkingPattern, "leg_reference", "walking reference"),
        (eng, "KinematicState", "kinematic state (Pinocchio)"),
        (eng.Engine, "_sense", "sense: other"),
        (Simulation, "render", "sense: render cameras"),
        (Perception, "observe", "sense: perception observe (30 Hz)"),
        (Perception, "predict", "sense: perception predict"),
        (Perception, "estimates", "perception estimates"),
        (eng.Engine, "_observe_grasps", "grasp events"),
        (EngineWorld, "refresh", "rule world refresh"),
        (RuleEngine, "step", "rules: evaluation"),
        (eng, "apply_firings", "rules: actions"),
        (eng.Engine, "key_images", "key frames (render)"),
        (Recorder, "key_frames", "key frames (write png)"),
        (ctl.StackController, "step", "solve: controller other"),
        (ctl, "nullspace_decompose", "solve: eq. (1) solver"),
        (ctl, "hqp_solve", "solve: HQP solver"),
        (eng.Engine, "_video", "video: render"),
        (Recorder, "video_frame", "video: compose and encode"),
        (Simulation, "step", "simulation step"),
        (eng.Engine, "_row", "log row"),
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
    outside: dict[str, float]
    calls: dict[str, int]
    compile_s: float


def run_once(mission: Path, label: str, args: argparse.Namespace) -> RunResult:
    mode, perception, *rest = label.split("/")
    timer = StageTimer()
    undo = [timer.wrap(*t) for t in _targets() + _setup_targets()]
    try:
        t0 = time.perf_counter()
        plan = compile_mission(sotlang.load(mission))
        compile_s = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as out:
            options = RunOptions(
                out=Path(out),
                mode=mode,
                perception=perception,
                video=rest == ["video"],
                max_time=args.max_time,
            )
            with timer.stage("run_mission: other"):
                summary = run_mission(plan, options)
    finally:
        for u in reversed(undo):
            u()
    return RunResult(label, summary, timer.own, timer.outside, timer.calls, compile_s)


def baselines(rounds: int) -> dict[str, list[float]]:
    """Seconds per call of bench_solvers' baselines: numpy eq. (1), and Jacobians + it."""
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
        t0 = time.perf_counter()
        for _ in range(batch):
            eq1_numpy(levels[i])
        out["solve"].append((time.perf_counter() - t0) / batch)
        t0 = time.perf_counter()
        for _ in range(batch):
            eq1_numpy(stack.levels(qs[i]))
        out["tick"].append((time.perf_counter() - t0) / batch)
    return out


def report(result: RunResult, base_tick: float, base_solve: float) -> None:
    s = result.summary
    ticks, sim_s, loop_s = s["ticks"], s["sim_time_s"], s["loop_s"]
    print(
        f"\n== {result.label}: {s['outcome']} at t = {sim_s:.3f} s, {ticks} ticks; "
        f"real-time factor {s['real_time_factor']:.2f}× (loop {loop_s:.2f} s, setup "
        f"{s['setup_s']:.2f} s, run_mission {s['wall_time_s']:.2f} s + compile "
        f"{result.compile_s:.2f} s)"
    )
    for name, sec in sorted(result.outside.items(), key=lambda kv: -kv[1]):
        print(f"   outside the loop: {name:44s} {sec:8.3f} s")
    print(
        f"   {'stage (own time)':44s} {'calls':>6s} {'ms/tick':>8s} {'ms/sim s':>9s} "
        f"{'% loop':>7s} {'× np tick':>10s} {'× np eq1':>9s}"
    )
    total = 0.0
    for name, sec in sorted(result.own.items(), key=lambda kv: -kv[1]):
        per_tick = sec / ticks
        total += sec
        print(
            f"   {name:44s} {result.calls[name]:6d} {1e3 * per_tick:8.3f} "
            f"{1e3 * sec / sim_s:9.1f} {100 * sec / loop_s:6.1f}% "
            f"{per_tick / base_tick:10.3f} {per_tick / base_solve:9.3f}"
        )
    print(
        f"   {'sum of stages':44s} {'':6s} {1e3 * total / ticks:8.3f} {1e3 * total / sim_s:9.1f} "
        f"{100 * total / loop_s:6.1f}% {total / ticks / base_tick:10.3f}"
    )
    images = sum(result.own.get(k, 0.0) for k in _IMAGE_STAGES)
    print(
        f"   key frames and video in the loop: {images:.2f} s; without them the real-time "
        f"factor would be {sim_s / (loop_s - images):.2f}×"
    )


_IMAGE_STAGES = (
    "key frames (render)",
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
        metavar="MODE/PERCEPTION[/video]",
    )
    parser.add_argument("--max-time", type=float, default=120.0, help="end the mission here (s)")
    parser.add_argument("--rounds", type=int, default=30, help="rounds of each baseline")
    args = parser.parse_args()

    samples = baselines(args.rounds)
    results = [run_once(args.mission, label, args) for label in args.runs]
    after = baselines(args.rounds)
    base_solve = statistics.median(samples["solve"] + after["solve"])
    base_tick = statistics.median(samples["tick"] + after["tick"])
    print(
        f"{args.mission.name}: imports {IMPORT_S:.2f} s; baselines of bench_solvers (medians): "
        f"numpy eq.(1) {1e6 * base_solve:.0f} µs, tick = Jacobians + numpy eq.(1) "
        f"{1e6 * base_tick:.0f} µs"
    )
    for result in results:
        report(result, base_tick, base_solve)
    factors = ", ".join(f"{r.label} {r.summary['real_time_factor']:.2f}×" for r in results)
    print(f"\nreal-time factors: {factors}")


if __name__ == "__main__":
    main()
