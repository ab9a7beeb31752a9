"""sotlang sweep end to end, on worker processes: the drawn values and the faults reach the
runs, and a worker that dies costs its run only. Short missions in kinematic/oracle mode:
seconds per sweep."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest

from sotlang.cli import main
from sotlang.sweep.work import CRASH_ENV

FIXTURE = str(Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot")
FAST = ["--mode", "kinematic", "--perception", "oracle"]

pytestmark = pytest.mark.slow


def test_varied_values_and_seeds_reach_every_run(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    args = ["--runs", "4", "--jobs", "2", "--seed", "11", "--out", str(out)]
    args += ["--fault", "drop_frames=0.3"]
    code = main(
        ["sweep", FIXTURE, *FAST, *args, "--vary", "wait=0.3s..0.6s", "--vary", "ball.at=±10cm"]
    )
    assert code == 0
    report = json.loads((out / "sweep.json").read_text())
    assert report["complete"] and report["aggregate"]["counts"]["success"] == 4
    assert (out / "sweep.png").exists()
    waits = set()
    for e in report["runs"]:
        run = out / e["run_dir"]
        summary = json.loads((run / "summary.json").read_text())
        assert summary["outcome"] == "success" and summary["seed"] == e["seed"]
        assert summary["mode"] == "kinematic" and summary["perception"] == "oracle"
        assert summary["perception_stats"]["noise"]["drop_rate"] == 0.3  # --fault reached it
        assert e["metrics"]["sim_time_s"] == summary["sim_time_s"]
        wait = e["varied"]["wait"]
        waits.add(wait)
        # The rule `when time > wait: succeed` fired against the drawn threshold ...
        events = [json.loads(line) for line in (run / "events.jsonl").read_text().splitlines()]
        (fired,) = [ev for ev in events if ev["action"] == "succeed"]
        assert fired["why"] == [f"time = {fired['t']:.4g} > {wait:.4g}"]
        assert wait < fired["t"] <= wait + 0.006  # the first tick (5 ms) past it
        # ... and the ball started where it was drawn.
        with np.load(run / "log.npz") as log:
            start = log["object/ball/world"][0]
        np.testing.assert_allclose(start, e["varied"]["ball.at"], atol=1e-9)
        assert (run / "output.log").exists() and not (run / "video.mp4").exists()
    assert len(waits) == 4


def test_a_dying_worker_costs_one_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(CRASH_ENV, "0:kill,1:exit,2:segv")
    out = tmp_path / "sweep"
    code = main(["sweep", FIXTURE, *FAST, "--runs", "4", "--jobs", "2", "--out", str(out)])
    assert code == 1
    report = json.loads((out / "sweep.json").read_text())
    runs = report["runs"]
    outcomes = [e["outcome"] for e in runs]
    assert report["complete"] and outcomes == ["error", "error", "error", "success"]
    assert runs[0]["reason"] == "worker process killed by SIGKILL"
    assert runs[1]["reason"] == "worker process died (exit code 70)"
    assert runs[2]["reason"] == "worker process killed by SIGSEGV"
    # the segmentation fault left every thread's stack in the run's directory, named by the
    # sweep's record and its paragraph
    stacks = (out / "run-0002" / "crash.txt").read_text()
    assert "Segmentation fault" in stacks and "_test_hook" in stacks
    assert runs[2]["native_stack"] == "run-0002/crash.txt"
    assert all("native_stack" not in e for i, e in enumerate(runs) if i != 2)
    assert not (out / "run-0003" / "crash.txt").exists()  # no crash: no file
    assert json.loads((out / "run-0003" / "summary.json").read_text())["outcome"] == "success"
    assert report["aggregate"]["counts"] == {
        "success": 1,
        "failure": 0,
        "error": 3,
        "interrupted": 0,
    }


def test_a_worker_killed_mid_run_leaves_its_log_merged(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """SIGKILL in the middle of a run (as a timeout's grace ends, or the OOM killer): the
    sweep merges the log chunks the run left into its log.npz."""
    monkeypatch.setenv(CRASH_ENV, "0:kill_mid_run")
    out = tmp_path / "sweep"
    args = ["--runs", "1", "--jobs", "1", "--set", "wait=60 s", "--out", str(out)]
    assert main(["sweep", FIXTURE, *FAST, *args]) == 1
    (entry,) = json.loads((out / "sweep.json").read_text())["runs"]
    assert entry["reason"] == "worker process killed by SIGKILL"
    run = out / "run-0000"
    assert not (run / "log.parts").exists() and not (run / "summary.json").exists()
    with np.load(run / "log.npz") as log:
        t = log["t"]
    assert t.size > 0 and t[-1] < 60.0
    np.testing.assert_allclose(np.diff(t), 0.005)


def test_a_run_of_a_sweep_runs_again_from_its_command(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    args = ["--runs", "1", "--seed", "5", "--out", str(out), "--vary", "ball.at=±10cm"]
    assert main(["sweep", FIXTURE, *FAST, *args, "--vary", "wait=0.3s..0.6s"]) == 0
    (entry,) = json.loads((out / "sweep.json").read_text())["runs"]
    words = shlex.split(entry["command"])
    assert words[:3] == ["sotlang", "run", FIXTURE]
    assert ["--seed", str(entry["seed"])] == words[3:5]
    again = tmp_path / "again"
    assert main([*words[1:], "--out", str(again), "--no-video"]) == 0
    first = np.load(out / entry["run_dir"] / "log.npz")
    second = np.load(again / "log.npz")
    for name in ("t", "q", "q_ref", "object/ball/world"):
        assert np.array_equal(first[name], second[name]), name
    ball = json.loads((again / "summary.json").read_text())
    assert ball["seed"] == entry["seed"]
