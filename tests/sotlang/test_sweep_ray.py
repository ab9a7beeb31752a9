"""The Ray backend for real: on a Ray the sweep starts, on one the caller started
(``ray.init()``), and on a cluster started with ``ray start --head`` on 127.0.0.1 and joined
with ``--address``. The same master seed gives the same runs as the local backend (seeds,
varied values, outcomes, simulated times), and a task whose worker dies costs its run only.

Ray is in CI's install (``.ci/run``: ``pip install -e '.[ray]'``), where these tests must run;
elsewhere a missing Ray skips them. Every Ray here is on the loopback
(``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``) and stopped by the test that started it.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from sotlang.cli import main
from sotlang.sweep.ray_backend import on_loopback
from sotlang.sweep.work import CRASH_ENV

FIXTURE = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"
FAST = ["--mode", "kinematic", "--perception", "oracle"]
LOOPBACK_ONLY = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        importlib.util.find_spec("ray") is None and not os.environ.get("CI"),
        reason="ray is not installed (pip install 'sotlang[ray]')",
    ),
]


@pytest.fixture(autouse=True)
def _loopback(monkeypatch: pytest.MonkeyPatch) -> None:
    """Ray reads its cluster mode when it is imported: off, it keeps every node on 127.0.0.1."""
    monkeypatch.setenv(LOOPBACK_ONLY, "0")


def _mission(tmp_path: Path) -> Path:
    """The standing fixture, with a deadline: a run whose drawn ``wait`` is past 0.35 s fails."""
    path = tmp_path / "wait_or_fail.sot"
    text = FIXTURE.read_text().replace("mission stand_and_succeed", "mission wait_or_fail")
    path.write_text(text + 'when time > 0.35 s: fail "too slow"\n')
    return path


def _sweep(mission: Path, out: Path, *args: str) -> tuple[int, dict[str, Any]]:
    code = main(["sweep", str(mission), *FAST, "--out", str(out), *args])
    return code, json.loads((out / "sweep.json").read_text())


def _runs(report: dict[str, Any]) -> list[tuple[Any, ...]]:
    """What the master seed decides: each run's seed, draws and outcome, and what it did."""
    return [
        (r["index"], r["seed"], r["varied"], r["outcome"], r["reason"], r["metrics"]["sim_time_s"])
        for r in report["runs"]
    ]


def test_on_loopback() -> None:
    assert on_loopback(None) and on_loopback("127.0.0.1:6379") and on_loopback("[::1]:6379")
    assert on_loopback("localhost:1") and on_loopback("ray://127.0.0.1:10001")
    assert not on_loopback("10.0.0.5:6379") and not on_loopback("head.example:6379")


def test_a_ray_the_sweep_starts_records_a_dying_worker_as_its_run_s_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(CRASH_ENV, "1:kill")
    out = tmp_path / "sweep"
    args = ["--runs", "3", "--jobs", "2", "--backend", "ray", "--out", str(out), "--seed", "3"]
    code = main(["sweep", str(FIXTURE), *FAST, *args])
    assert code == 1
    report = json.loads((out / "sweep.json").read_text())
    outcomes = [e["outcome"] for e in report["runs"]]
    assert report["complete"] and outcomes == ["success", "error", "success"]
    assert "WorkerCrashedError" in report["runs"][1]["reason"]
    summary = json.loads((out / "run-0002" / "summary.json").read_text())
    assert summary["seed"] == report["runs"][2]["seed"]


def test_a_ray_the_caller_started_gives_the_local_backend_s_runs(tmp_path: Path) -> None:
    import ray

    mission = _mission(tmp_path)
    args = ["--runs", "4", "--jobs", "2", "--seed", "5", "--vary", "wait=0.2s..0.5s"]
    local_code, local = _sweep(mission, tmp_path / "local", *args)
    ray.init(
        num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING
    )
    try:
        code, on_ray = _sweep(mission, tmp_path / "ray", *args, "--backend", "ray")
        assert ray.is_initialized()  # the caller's Ray: used, and left running
    finally:
        ray.shutdown()
    assert code == local_code == 1
    assert _runs(on_ray) == _runs(local)
    assert {r["outcome"] for r in local["runs"]} == {"success", "failure"}  # the draws decide
    page = (tmp_path / "ray" / "sweep.html").read_text()
    for r in on_ray["runs"]:  # each run's page, written on its Ray worker, linked from sweep.html
        assert (tmp_path / "ray" / r["run_dir"] / "report.html").is_file()
        assert f'<a href="{r["run_dir"]}/report.html">' in page


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _pids_of(marker: str) -> list[int]:
    """Processes whose command line names ``marker`` (this test's own Ray temp directory)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError):
                if marker in (entry / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(entry.name))
    return found


@pytest.fixture
def ray_cluster() -> Iterator[str]:
    """``ray start --head`` on 127.0.0.1 (2 CPUs) in a session of its own; its address. Stopped
    after: SIGTERM to its process group, SIGKILL 5 s later, then any process still naming its
    temporary directory (a worker in a session of its own) by its id."""
    temp = Path(tempfile.mkdtemp(prefix="sot-ray-", dir="/tmp"))  # Ray's socket paths are short
    port = _free_port()
    ray_cli = shutil.which("ray", path=str(Path(sys.executable).parent)) or "ray"
    command = [
        ray_cli, "start", "--head", "--block", "--node-ip-address", "127.0.0.1",
        "--port", str(port), "--num-cpus", "2", "--include-dashboard", "false",
        "--disable-usage-stats", "--temp-dir", str(temp),
    ]  # fmt: skip
    log = (temp / "start.log").open("w")
    head = subprocess.Popen(
        command,
        env={**os.environ, LOOPBACK_ONLY: "0"},
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while True:  # up once its node offers its CPUs
            status = subprocess.run(
                [ray_cli, "status", "--address", address],
                capture_output=True,
                text=True,
                env={**os.environ, LOOPBACK_ONLY: "0"},
                check=False,
            )
            if status.returncode == 0 and "2.0 CPU" in status.stdout:
                break
            assert head.poll() is None, (temp / "start.log").read_text()
            assert time.monotonic() < deadline, status.stdout + status.stderr
            time.sleep(1.0)
        yield address
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            head.wait(5)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGKILL)
        head.wait()
        for pid in _pids_of(str(temp)):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        log.close()
        shutil.rmtree(temp, ignore_errors=True)


def test_a_sweep_joins_a_cluster_with_address(tmp_path: Path, ray_cluster: str) -> None:
    mission = _mission(tmp_path)
    args = ["--runs", "3", "--jobs", "2", "--seed", "8", "--vary", "wait=0.2s..0.5s"]
    _, local = _sweep(mission, tmp_path / "local", *args)
    _, joined = _sweep(
        mission, tmp_path / "joined", *args, "--backend", "ray", "--address", ray_cluster
    )
    assert joined["complete"] and joined["options"]["address"] == ray_cluster
    assert _runs(joined) == _runs(local)
    assert {r["outcome"] for r in local["runs"]} == {"success", "failure"}
    for r in joined["runs"]:
        summary = json.loads((tmp_path / "joined" / r["run_dir"] / "summary.json").read_text())
        assert summary["seed"] == r["seed"] and summary["outcome"] == r["outcome"]
