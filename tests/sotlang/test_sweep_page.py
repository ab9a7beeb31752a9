"""sweep.html: the success table, the outcome plot embedded, a row per run linking to its page;
written at the end of a sweep and again by ``sotlang report SWEEP_DIR`` (a fake backend: no
simulation)."""

from __future__ import annotations

import fcntl
import json
import re
from pathlib import Path
from typing import Any

import pytest

import sotlang.sweep.runner as runner
from sotlang.cli import main
from sotlang.sweep.work import WorkItem, key_metrics

FIXTURE = str(Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot")
FAST = ["--mode", "kinematic", "--perception", "oracle"]


def fake_backend(o: Any, items: list[WorkItem], jobs: int, on_record: Any) -> None:
    """Run 1 fails; each run leaves a directory, run 0 with its page, run 2 a summary only."""
    for item in items:
        out = Path(item.out)
        out.mkdir(parents=True)
        (out / ("report.html" if item.index == 0 else "summary.json")).write_text("{}")
        outcome = "failure" if item.index == 1 else "success"
        on_record(
            {
                "index": item.index,
                "outcome": outcome,
                "reason": "ball <not> grasped" if outcome == "failure" else "done",
                "metrics": key_metrics({"sim_time_s": 0.5, "fell": False}),
                "worker_wall_s": 1.5,
            }
        )


def test_a_sweep_writes_its_page(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(runner, "_backend", fake_backend)
    out = tmp_path / "s"
    args = ["--runs", "3", "--seed", "4", "--vary", "wait=±0.1s", "--vary", "ball.at=±1cm"]
    assert main(["sweep", FIXTURE, *FAST, "--out", str(out), *args]) == 1
    page = (out / "sweep.html").read_text()
    assert "default-src 'none'" in page and "<script" not in page
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)
    assert page.count('src="data:image/png;base64,') == 1  # sweep.png, embedded
    assert '<a href="run-0000/report.html">run-0000</a>' in page
    assert '<a href="run-0002/summary.json">run-0002</a>' in page  # no page: its summary
    assert "ball &lt;not&gt; grasped" in page and "<not>" not in page
    assert "<th>ball.at[x] (m)</th>" in page and "<th>wait (s)</th>" in page
    assert "<td>success rate</td><td class='num'>66.7 %</td>" in page
    assert len(re.findall(r"<tr><td><a href=", page)) == 3  # a row per run


def test_sotlang_report_writes_a_sweep_s_page_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(runner, "_backend", fake_backend)
    out = tmp_path / "s"
    main(["sweep", FIXTURE, *FAST, "--out", str(out), "--runs", "2"])
    (out / "sweep.html").unlink()
    assert main(["report", str(out)]) == 0
    assert "sweep.html" in capsys.readouterr().out
    assert "run-0001" in (out / "sweep.html").read_text()
    with (out / "sweep.lock").open("w") as held:  # a sweep writing it
        fcntl.flock(held, fcntl.LOCK_EX)
        assert main(["report", str(out)]) == 2
    report = json.loads((out / "sweep.json").read_text())
    (out / "sweep.json").write_text(json.dumps({**report, "mission": None}))
    assert main(["report", str(out)]) == 2
    assert "cannot read" in capsys.readouterr().err
