"""One mission, one seed, one set of options: identical outputs, bit for bit (issue 7), in
every mode. Timing fields and channels (wall clock) are the only exceptions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.engine import RunOptions, run_mission
from sotlang.compiler import compile_mission

SHOWCASE = Path(__file__).resolve().parents[2] / "missions" / "grasp_while_walking.sot"
TIMING = {"wall_time_s", "setup_s", "loop_s", "real_time_factor", "tick_ms", "solve_ms", "out"}


def run(out: Path, mode: str, perception: str) -> Path:
    plan = compile_mission(sotlang.load(SHOWCASE))
    options = RunOptions(
        out=out,
        mode=mode,
        perception=perception,
        video=False,
        frames=False,
        plots=False,
        max_time=2.6,  # the first steps of the walk, the ball drifting
    )
    run_mission(plan, options)
    return out


@pytest.mark.slow
@pytest.mark.parametrize(("mode", "perception"), [("kinematic", "oracle"), ("dynamic", "camera")])
def test_two_runs_are_identical(tmp_path, mode, perception):
    a = run(tmp_path / "a", mode, perception)
    b = run(tmp_path / "b", mode, perception)
    assert (a / "events.jsonl").read_bytes() == (b / "events.jsonl").read_bytes()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert {k: v for k, v in sa.items() if k not in TIMING} == {
        k: v for k, v in sb.items() if k not in TIMING
    }
    la, lb = np.load(a / "log.npz"), np.load(b / "log.npz")
    assert la.files == lb.files
    for name in la.files:
        if name in ("solve_ms", "tick_ms"):
            continue
        assert np.array_equal(la[name], lb[name], equal_nan=la[name].dtype.kind == "f"), name
    moved = np.linalg.norm(la["object/ball/world"][-1] - la["object/ball/world"][0])
    assert moved > 1e-3 and la["base"][-1, 0] > 0.02  # the ball drifted and the robot walked
