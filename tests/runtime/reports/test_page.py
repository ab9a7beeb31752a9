"""report.html without a browser: self-contained, the run's paragraph and summary in it, the
run's strings escaped, the video embedded within its budget or linked, the manifest told."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import pytest
from runs import make_run, synthetic_summary

from runtime.io.rundir import RunDirectoryError
from runtime.reports.page import REPORT, ReportError, report_run_directory, write_report
from runtime.reports.summary_text import describe


def _scripts(page: str) -> dict[str, str]:
    found = re.findall(r'<script id="(report-\w+)" type="application/json">(.*?)</script>', page,
                       re.S)  # fmt: skip
    return dict(found)


def test_the_page_holds_everything_it_shows(run_dir: Path) -> None:
    page = write_report(run_dir).read_text(encoding="utf-8")
    assert "default-src 'none'" in page  # the browser may load nothing
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)
    assert "<link" not in page and page.count("<script") == 3  # data, media, the code
    scripts = _scripts(page)
    data, media = json.loads(scripts["report-data"]), json.loads(scripts["report-media"])
    assert [p["id"] for p in data["panels"]][:2] == ["stack", "image"]
    assert media["video"]["why"] is None and len(media["video"]["frames"]) == 45
    assert [f["src"][:23] for f in media["frames"]] == ["data:image/jpeg;base64,"] * 2
    assert '<a href="video.mp4">video.mp4</a>' in page  # the file itself, for a media player


def test_the_outcome_paragraph_and_the_warnings_are_the_run_s(run_dir: Path) -> None:
    summary = json.loads((run_dir / "summary.json").read_text())
    page = write_report(run_dir).read_text(encoding="utf-8")
    shown = re.search(r'<pre id="outcome" class="success">(.*?)</pre>', page, re.S)
    assert shown and html.unescape(shown[1]) == describe(summary)
    assert "R101" in describe(summary) and "<b>R101</b>: an object no camera saw" in page
    assert "<td>real_time_factor</td><td>6</td>" in page  # the summary, key by key


def test_a_run_s_strings_cannot_add_markup(tmp_path: Path) -> None:
    evil = "</script><script>alert(1)</script><img src=x onerror=alert(2)>"
    out = tmp_path / "run"
    summary = synthetic_summary(out, outcome="failure", reason=evil, mission="m<b>")
    events = [{"t": 0.0, "action": "start", "stack": [evil], "message": evil}]
    page = write_report(make_run(out, summary=summary, events=events)).read_text()
    assert page.count("<script") == 3 and "<img src=x" not in page
    assert evil not in page and "m&lt;b&gt;" in page
    data = json.loads(_scripts(page)["report-data"])  # still the same text once parsed
    assert data["events"][0]["message"] == evil and data["stacks"] == [[0.0, [evil]]]


def test_a_video_past_the_budget_is_linked_and_the_page_says_so(run_dir: Path) -> None:
    page = write_report(run_dir, video_budget=1000).read_text()
    assert json.loads(_scripts(page)["report-media"])["video"]["frames"] == []
    assert "Video not embedded: its frames would take about" in page
    assert '<a href="video.mp4">video.mp4</a>' in page


def test_a_run_without_log_or_video_still_gets_a_page(tmp_path: Path) -> None:
    out = make_run(tmp_path / "run", video_frames=0)
    (out / "log.npz").unlink()
    page = write_report(out).read_text()
    assert json.loads(_scripts(page)["report-data"])["skipped"] == {"*": "the log has no ticks"}
    assert "Video not embedded: the run has no video (--no-video)" in page


def test_sotlang_report_lists_the_page_in_the_manifest(run_dir: Path) -> None:
    path = report_run_directory(run_dir)
    assert path == run_dir / REPORT and path.stat().st_size > 10_000
    files = json.loads((run_dir / "manifest.json").read_text())["files"]
    assert {"report.html", "report.html.tmp"} <= set(files)
    assert report_run_directory(run_dir) == path  # again: the page is the run's own file now


def test_what_is_not_a_finished_run_s_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ReportError, match="does not exist"):
        report_run_directory(tmp_path / "nothing")
    with pytest.raises(ReportError, match="is not a directory"):
        (tmp_path / "file").write_text("x")
        report_run_directory(tmp_path / "file")
    with pytest.raises(ReportError, match=r"no summary\.json"):
        report_run_directory(tmp_path)
    (tmp_path / "summary.json").write_text("{not json")
    with pytest.raises(ReportError, match="cannot read"):
        report_run_directory(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"outcome": "success"}))
    with pytest.raises(ReportError, match=r"no manifest\.json"):
        report_run_directory(tmp_path)


def test_a_user_s_report_html_is_never_overwritten(run_dir: Path) -> None:
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert "report.html" not in manifest["files"]
    (run_dir / "report.html").write_text("mine")
    with pytest.raises(RunDirectoryError, match="which that run did not write"):
        report_run_directory(run_dir)
    assert (run_dir / "report.html").read_text() == "mine"
