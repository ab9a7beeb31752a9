"""The Ray backend on a local Ray (skipped where ray is not installed): same records, and a
task whose worker dies costs its run only."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sotlang.cli import main
from sotlang.sweep.work import CRASH_ENV

FIXTURE = str(Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot")


@pytest.mark.slow
def test_ray_backend_runs_the_sweep(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("ray")
    monkeypatch.setenv(CRASH_ENV, "1:kill")
    out = tmp_path / "sweep"
    args = ["--runs", "3", "--jobs", "2", "--backend", "ray", "--out", str(out), "--seed", "3"]
    code = main(["sweep", FIXTURE, "--mode", "kinematic", "--perception", "oracle", *args])
    assert code == 1
    report = json.loads((out / "sweep.json").read_text())
    outcomes = [e["outcome"] for e in report["runs"]]
    assert report["complete"] and outcomes == ["success", "error", "success"]
    assert "WorkerCrashedError" in report["runs"][1]["reason"]
    summary = json.loads((out / "run-0002" / "summary.json").read_text())
    assert summary["seed"] == report["runs"][2]["seed"]
