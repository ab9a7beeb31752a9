"""The floor under a control tick: the compiled calls it makes, each timed alone.

    python benchmarks/bench_floor.py [MISSION] [--mode kinematic] [--perception oracle]
                                     [--max-time S] [--top 25]

Runs ``MISSION`` (default: the showcase) three times in one process, with no video, key frames
or plots:

1. **counted**: every module-level function of Pinocchio, every ``mujoco.mj_*`` function, the
   ``numpy.linalg`` solvers, the LAPACK drivers called as ``scipy.linalg.lapack.<name>`` and
   the project's own compiled (numba) kernels (``COMPILED``) are wrapped; during
   :meth:`Engine.tick` (the control loop, not the setup) each call is counted and the
   arguments of its first few calls are kept;
2. **profiled**: ``sys.setprofile`` counts the Python function calls and the C calls the loop
   makes;
3. **plain**: the run as ``sotlang run`` makes it, for its real-time factor and the control
   loop's CPU time per tick.

Then each wrapped function is timed alone on its kept arguments (CPU time, median of rounds),
and the table gives calls per tick, µs per call and µs per tick. Their sum is the **floor**:
what a tick would cost if nothing but those calls ran, no Python around them (numpy's array
arithmetic, ``@`` and indexing, is not in it: it cannot be wrapped, and each such operation is
mostly dispatch). The floor's real-time factor (control period over the floor) bounds what any
rewrite of the Python around the same calls could reach; the rest of the measured tick is that
Python (the stages of ``benchmarks/bench_engine.py``).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

import sotlang
from runtime.engine import RunOptions, run_mission
from runtime.engine.engine import Engine
from runtime.perception import stereo_kernel
from runtime.solvers import nullspace
from sotlang.compiler import compile_mission

SHOWCASE = Path(__file__).resolve().parents[1] / "missions" / "grasp_while_walking.sot"
LINALG = ("solve", "svd", "inv", "pinv", "lstsq", "eigh", "eigvalsh", "cholesky", "qr", "norm")
LAPACK = ("dgesdd", "dgesvd", "dgesv", "dposv", "dpotrf", "dgeqrf")  # as ``lapack.<name>`` only
SAMPLES = 3  # arguments kept per function (its first calls in the loop)
COMPILED = (
    (nullspace, "eq1"),
    (stereo_kernel, "triangulate_core"),
    (stereo_kernel, "covariance_core"),
)  # (module that calls it, name): the project's numba kernels


class NativeCounter:
    """Wraps the compiled entry points; counts them (and keeps arguments) while ``active``."""

    def __init__(self) -> None:
        self.active = False
        self.calls: Counter[str] = Counter()
        self.samples: dict[str, list[tuple[Callable[..., Any], tuple, dict]]] = {}
        self._undo: list[tuple[Any, str, Any]] = []

    def entry_points(self) -> Iterator[tuple[Any, str, str]]:
        """(module, attribute, label) of every function to wrap."""
        for name in dir(pin):
            kind = type(getattr(pin, name))
            if kind.__name__ == "function" and kind.__module__ == "Boost.Python":
                yield pin, name, f"pin.{name}"
        for name in dir(mujoco):
            if name.startswith("mj_") and callable(getattr(mujoco, name)):
                yield mujoco, name, f"mujoco.{name}"
        for name in LINALG:
            yield np.linalg, name, f"np.linalg.{name}"
        for name in LAPACK:
            yield lapack, name, f"scipy lapack.{name}"
        for module, name in COMPILED:  # the project's own compiled kernels (numba)
            yield module, name, f"{module.__name__.rsplit('.', 1)[-1]}.{name} (numba)"

    def install(self) -> None:
        for owner, attr, label in self.entry_points():
            original = getattr(owner, attr)
            self._undo.append((owner, attr, original))
            setattr(owner, attr, self._wrap(original, label))

    def uninstall(self) -> None:
        for owner, attr, original in reversed(self._undo):
            setattr(owner, attr, original)
        self._undo.clear()

    def _wrap(self, f: Callable[..., Any], label: str) -> Callable[..., Any]:
        def counted(*args: Any, **kwargs: Any) -> Any:
            if self.active:
                self.calls[label] += 1
                kept = self.samples.setdefault(label, [])
                if len(kept) < SAMPLES:
                    kept.append((f, _copy(args), _copy(kwargs)))
            return f(*args, **kwargs)

        return counted


def _copy(x: Any) -> Any:
    """numpy arrays copied (a later tick changes them in place); models and data shared."""
    if isinstance(x, np.ndarray):
        return x.copy()
    if isinstance(x, tuple):
        return tuple(_copy(v) for v in x)
    if isinstance(x, list):
        return [_copy(v) for v in x]
    if isinstance(x, dict):
        return {k: _copy(v) for k, v in x.items()}
    try:
        return copy.copy(x) if isinstance(x, pin.SE3 | pin.Motion) else x
    except TypeError:
        return x


@contextmanager
def _during_ticks(on: Callable[[], None], off: Callable[[], None]) -> Iterator[list[float]]:
    """Calls ``on``/``off`` around every Engine.tick; yields [ticks, CPU s in ticks]."""
    original = Engine.tick
    totals = [0.0, 0.0]

    def tick(self: Engine) -> None:
        c0 = time.thread_time()
        on()
        try:
            original(self)
        finally:
            off()
            totals[0] += 1
            totals[1] += time.thread_time() - c0

    Engine.tick = tick  # type: ignore[method-assign]
    try:
        yield totals
    finally:
        Engine.tick = original  # type: ignore[method-assign]


def _run(args: argparse.Namespace) -> dict[str, Any]:
    plan = compile_mission(sotlang.load(args.mission))
    with tempfile.TemporaryDirectory() as out:
        options = RunOptions(
            out=Path(out),
            mode=args.mode,
            perception=args.perception,
            video=False,
            frames=False,
            plots=False,
            max_time=args.max_time,
        )
        return run_mission(plan, options)


def _time_alone(samples: list[tuple[Callable[..., Any], tuple, dict]], rounds: int = 7) -> float:
    """CPU seconds per call, median over rounds, of the kept calls in turn."""
    n = max(20, 2000 // len(samples))
    per_call = []
    for _ in range(rounds):
        c0 = time.process_time()
        for _ in range(n):
            for f, a, k in samples:
                f(*a, **k)
        per_call.append((time.process_time() - c0) / (n * len(samples)))
    return statistics.median(per_call)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mission", nargs="?", type=Path, default=SHOWCASE)
    parser.add_argument("--mode", default="kinematic")
    parser.add_argument("--perception", default="oracle")
    parser.add_argument("--max-time", type=float, default=120.0)
    parser.add_argument("--top", type=int, default=25, help="rows of the table")
    args = parser.parse_args()

    counter = NativeCounter()
    counter.install()
    try:
        with _during_ticks(lambda: setattr(counter, "active", True), lambda: None) as counted:
            _run(args)
            counter.active = False
    finally:
        counter.uninstall()
    ticks = int(counted[0])

    events: Counter[str] = Counter()

    def profile(frame: Any, event: str, arg: Any) -> None:
        events[event] += 1

    with _during_ticks(lambda: sys.setprofile(profile), lambda: sys.setprofile(None)):
        _run(args)

    with _during_ticks(lambda: None, lambda: None) as plain:
        summary = _run(args)
    dt = summary["sim_time_s"] / summary["ticks"]

    rows = []
    for label, n in counter.calls.items():
        cost = _time_alone(counter.samples[label])
        rows.append((n / ticks * cost, label, n / ticks, cost))
    rows.sort(reverse=True)
    floor = sum(r[0] for r in rows)
    tick_cpu = plain[1] / plain[0]
    py_calls, c_calls = events["call"] / ticks, events["c_call"] / ticks
    budget = dt / 10.0
    lines = [
        f"{args.mission.name}, {args.mode}/{args.perception}: {ticks} control ticks of "
        f"{1e3 * dt:.1f} ms",
        f"{'compiled call':40s} {'calls/tick':>10s} {'µs/call':>9s} {'µs/tick':>9s}",
        *(
            f"{label:40s} {calls:10.2f} {1e6 * cost:9.2f} {1e6 * per_tick:9.1f}"
            for per_tick, label, calls, cost in rows[: args.top]
        ),
        f"{f'the other {max(len(rows) - args.top, 0)} functions':61s} "
        f"{1e6 * sum(r[0] for r in rows[args.top :]):9.1f}",
        f"floor (the compiled calls alone): {1e6 * floor:.0f} µs per tick, at most "
        f"{dt / floor:.0f}× real time with no Python around them",
        f"measured tick (control thread CPU, plain run): {1e6 * tick_cpu:.0f} µs, "
        f"{tick_cpu / floor:.1f}× the floor; real-time factor {summary['real_time_factor']:.2f}×",
        f"Python around them, per tick: {py_calls:.0f} Python function calls and {c_calls:.0f} "
        "other C calls (sys.setprofile)",
        f"a 10× real-time tick has {1e6 * budget:.0f} µs: {1e6 * (budget - floor):.0f} µs beside "
        f"the floor, {1e6 * (budget - floor) / max(py_calls, 1.0):.2f} µs per Python call as the "
        f"tick is now ({1e6 * (tick_cpu - floor) / max(py_calls, 1.0):.2f} µs measured)",
    ]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
