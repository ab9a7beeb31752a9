"""``sweep.json`` and the paragraph ``sotlang sweep`` prints at the end.

``sweep.json`` (format 1) holds::

    sweep_format, mission {name, path, seed}, options {runs, jobs, backend, address, mode,
    perception, solver, set, fault, faults_forwarded, video, timeout_s,
    vary [{name, kind, target, range, low, high, unit, labels}]}, master_seed, out,
    started_at, wall_time_s, complete, interrupted, stopped_by (SIGINT, SIGTERM or null),
    unfinished [indices], unfinished_runs [{index, name, why, run_dir}],
    runs [{index, name, seed, varied {name: SI value}, outcome, reason,
           metrics {sim_time_s, wall_time_s, real_time_factor, fell, held, grasp_time_s,
                    grasped_at_s, centering_px_median},
           run_dir (relative to the sweep directory), worker_wall_s,
           native_stack (only when a native crash left one: relative to the sweep directory)}],
    aggregate {runs, counts {success, failure, error, interrupted}, fell, success_rate,
               wilson_95 [low, high], failures [{outcome, reason, count, runs, examples}]}

It is rewritten (atomically) after every finished run, so an interrupted sweep leaves a
readable record of what it did; ``complete`` says whether it ran to its end.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sotlang.printable import printable

if TYPE_CHECKING:
    from sotlang.checked import CheckedMission
    from sotlang.sweep.draws import Draw
    from sotlang.sweep.runner import SweepOptions
    from sotlang.sweep.vary import Varied

__all__ = ["SWEEP_FORMAT", "describe_sweep", "run_entry", "skeleton", "vary_entry", "write_report"]

SWEEP_FORMAT = 1


def _clean(x: Any) -> Any:
    """JSON without NaN or infinities (null instead), so every JSON reader accepts the file."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, Mapping):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def write_report(path: Path, report: Mapping[str, Any]) -> None:
    """Write ``report`` to ``path`` atomically (a reader never sees half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(_clean(report), indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def vary_entry(v: Varied) -> dict[str, Any]:
    return {
        "name": v.name,
        "kind": v.kind,
        "target": v.target,
        "range": v.text,
        "low": list(v.low),
        "high": list(v.high),
        "unit": v.dimension.si_unit,
        "labels": list(v.labels()),
    }


def skeleton(
    path: Path, mission: CheckedMission, o: SweepOptions, varied: list[Varied], jobs: int
) -> dict[str, Any]:
    """``sweep.json`` before any run: the mission, the options, the master seed."""
    from sotlang.sweep.work import faults_supported

    return {
        "sweep_format": SWEEP_FORMAT,
        "mission": {"name": mission.name, "path": str(path), "seed": mission.seed},
        "options": {
            "runs": o.runs,
            "jobs": jobs,
            "backend": o.backend,
            "address": o.address,
            "mode": o.mode,
            "perception": o.perception,
            "solver": o.solver,
            "set": dict(o.sets),
            "fault": dict(o.faults),
            "faults_forwarded": not o.faults or faults_supported(),
            "video": o.video,
            "timeout_s": o.timeout,
            "vary": [vary_entry(v) for v in varied],
        },
        "master_seed": o.seed if o.seed is not None else mission.seed,
        "out": "",
        "started_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "wall_time_s": 0.0,
        "complete": False,
        "interrupted": False,
        "stopped_by": None,
        "unfinished": [],
        "unfinished_runs": [],
        "runs": [],
        "aggregate": {},
    }


def run_entry(record: Mapping[str, Any], d: Draw, name: str) -> dict[str, Any]:
    """One run of ``sweep.json``: its draw and what its worker reported."""
    entry = {
        "index": d.index,
        "name": name,
        "seed": d.seed,
        "varied": {k: list(v) if isinstance(v, tuple) else v for k, v in d.values.items()},
        "outcome": record["outcome"],
        "reason": record.get("reason", ""),
        "metrics": record.get("metrics", {}),
        "run_dir": name,
        "worker_wall_s": record.get("worker_wall_s"),
    }
    if record.get("native_stack"):
        entry["native_stack"] = f"{name}/{record['native_stack']}"
    return entry


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.1f} %"


def _duration(s: float) -> str:
    if s < 90:
        return f"{s:.1f} s"
    minutes, seconds = divmod(round(s), 60)
    if minutes < 90:
        return f"{minutes} min {seconds:02d} s"
    return f"{minutes // 60} h {minutes % 60:02d} min"


def describe_sweep(report: Mapping[str, Any]) -> str:
    """One paragraph: how many runs, the success rate and its interval, what went wrong, where."""
    agg = report["aggregate"]
    opts = report["options"]
    counts = agg["counts"]
    low, high = agg["wilson_95"]
    varied = ", ".join(f"{v['name']} in {v['range']}" for v in opts["vary"]) or "nothing but seeds"
    parts = [
        f"{report['mission']['name']}: {agg['runs']} run{'s' if agg['runs'] != 1 else ''} "
        f"({opts['mode']}, {opts['perception']}, {opts['solver']}; varied: {varied}; "
        f"master seed {report['master_seed']}).",
        f"{counts['success']} succeeded, {counts['failure']} failed, {counts['error']} "
        f"ended in error{_interrupted(counts)}: success rate {_pct(agg['success_rate'])} "
        f"(95 % Wilson interval {_pct(low)}–{_pct(high)}).",
    ]
    if agg.get("fell"):
        parts.append(f"The robot fell in {agg['fell']} run{'s' if agg['fell'] != 1 else ''}.")
    for g in agg["failures"][:5]:
        runs = ", ".join(str(i) for i in g["runs"][:8]) + (", ..." if len(g["runs"]) > 8 else "")
        parts.append(printable(f"{g['count']}× {g['outcome']} '{g['reason']}' (runs {runs})."))
    stacks = [e["native_stack"] for e in report.get("runs", []) if e.get("native_stack")]
    if stacks:
        shown = ", ".join(stacks[:3]) + (", ..." if len(stacks) > 3 else "")
        parts.append(f"Native crashes left their stacks in {shown}.")
    if len(agg["failures"]) > 5:
        parts.append(f"{len(agg['failures']) - 5} more kinds of failure in sweep.json.")
    if report.get("interrupted"):
        by = report.get("stopped_by") or "an interrupt"
        parts.append(f"Stopped by {by}: {len(report.get('unfinished', []))} runs did not finish.")
    if not opts.get("faults_forwarded", True):
        parts.append("The --fault options were not applied: this sotlang run has no faults yet.")
    parts.append(
        f"Wall time {_duration(float(report.get('wall_time_s') or 0.0))} on "
        f"{opts['jobs']} {opts['backend']} worker{'s' if opts['jobs'] != 1 else ''}."
    )
    out = report.get("out")
    files = "sweep.html, sweep.json, sweep.png"
    where = f"\nSweep directory: {printable(out)} ({files})" if out else ""
    return " ".join(parts) + where


def _interrupted(counts: Mapping[str, int]) -> str:
    n = counts.get("interrupted", 0)
    return f", {n} interrupted" if n else ""
