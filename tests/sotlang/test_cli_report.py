"""``sotlang report RUN_DIR`` and the page ``sotlang run`` writes last (``--no-report`` to skip
it): the exit codes of the command line, the manifest, and a page that fails or is cut by a
signal never costs the run's record. Short missions in kinematic/oracle mode."""

from __future__ import annotations

import fcntl
import html
import json
import os
import re
import signal
from pathlib import Path

import numpy as np
import pytest

from sotlang.cli import main

STAND = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"
FAST = ["--mode", "kinematic", "--perception", "oracle", "--no-video"]


def _paragraph(page: Path) -> str:
    found = re.search(r'<pre id="outcome" class="\w+">(.*?)</pre>', page.read_text(), re.S)
    assert found
    return html.unescape(found[1])


def test_a_run_writes_its_page_and_sotlang_report_writes_it_again(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", str(STAND), *FAST, "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "report_skipped" not in summary
    files = json.loads((tmp_path / "manifest.json").read_text())["files"]
    assert "report.html" in files
    in_run = _paragraph(tmp_path / "report.html")  # its times: all but the page's own writing
    assert in_run.split(" s simulated")[0] == printed.split(" s simulated")[0]
    assert main(["report", str(tmp_path)]) == 0
    assert "report.html (" in capsys.readouterr().out
    assert _paragraph(tmp_path / "report.html") + "\n" == printed  # sotlang run's, word for word
    assert json.loads((tmp_path / "manifest.json").read_text())["files"] == files


def test_no_report_writes_no_page(tmp_path: Path) -> None:
    assert main(["run", str(STAND), *FAST, "--out", str(tmp_path), "--no-report"]) == 0
    assert not (tmp_path / "report.html").exists()
    assert "report.html" not in (tmp_path / "manifest.json").read_text()


def test_a_page_that_fails_is_noted_and_the_run_kept(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import runtime.reports.page as page

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("no room for the page")

    monkeypatch.setattr(page, "write_report", broken)
    assert main(["run", str(STAND), *FAST, "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["outcome"] == "success"
    assert summary["report_skipped"] == "report failed: RuntimeError: no room for the page"
    assert np.load(tmp_path / "log.npz")["t"].size == summary["ticks"] > 0
    assert len(list((tmp_path / "plots").glob("*.png"))) == 4  # no gripper frame: no Fig. 4


def test_a_signal_while_the_page_is_made_skips_it_alone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import runtime.reports.page as page

    def interrupted(*args: object, **kwargs: object) -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        raise AssertionError("the signal did not cut the page")

    monkeypatch.setattr(page, "write_report", interrupted)
    assert main(["run", str(STAND), *FAST, "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["report_skipped"] == "skipped: SIGTERM while the run directory was written"
    assert "*" not in summary["plots_skipped"]  # the figures were drawn before it
    assert len(list((tmp_path / "plots").glob("*.png"))) == 4


def _finished_run(where: Path) -> Path:
    where.mkdir()
    (where / "summary.json").write_text(json.dumps({"mission": "m", "outcome": "success"}))
    manifest = {"sotlang_run_directory": 1, "files": ["summary.json", "run.lock"]}
    (where / "manifest.json").write_text(json.dumps(manifest))
    return where


@pytest.mark.parametrize(
    ("make", "said"),
    [
        (lambda p: p / "nothing", "does not exist"),
        (lambda p: (p / "f").write_text("x") and p / "f", "is not a directory"),
        (lambda p: p, "it has no summary.json"),
    ],
)
def test_sotlang_report_refuses_what_is_not_a_run_s_directory(
    make: object, said: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    where = make(tmp_path)  # type: ignore[operator]
    assert main(["report", str(where)]) == 2
    assert said in capsys.readouterr().err


def test_sotlang_report_refuses_a_directory_a_run_is_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    where = _finished_run(tmp_path / "run")
    with (where / "run.lock").open("w") as held:  # as a run in another process holds it
        fcntl.flock(held, fcntl.LOCK_EX)
        held.write("4242\n")
        held.flush()
        assert main(["report", str(where)]) == 2
    assert "being written by another run (process 4242)" in capsys.readouterr().err
    assert not (where / "report.html").exists()
    assert main(["report", str(where)]) == 0  # once it is free
    assert (where / "report.html").stat().st_size > 1000
