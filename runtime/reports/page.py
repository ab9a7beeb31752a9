"""``report.html``: one self-contained page of a run (DESIGN.md §5.1 ``sotlang report``).

The page holds everything it shows, so that it opens with no network and no other file: its
stylesheet and script (``assets/``, written for it: no library), the run's data as JSON
(:mod:`runtime.reports.page_data`: the paper's figures from ``log.npz``, the events, the stack
over time, the phases), the key frames and the video's frames as JPEG
(:mod:`runtime.reports.media`). A Content-Security-Policy forbids it to load anything. What it
says in words is the final paragraph of ``sotlang run`` (:func:`~runtime.reports.summary_text.
describe`, warnings included) and ``summary.json`` as a table.

:func:`write_report` writes the page into a run directory whose files its caller owns (the
run itself, at the end of :func:`runtime.engine.run_mission`); :func:`report_run_directory`
claims a finished run's directory first (``sotlang report``), so that the manifest lists the
page and a run still writing is refused. Every string of the run (a ``fail`` reason, a task's
name) reaches the page escaped: as HTML text, or inside JSON read by ``textContent``.
"""

from __future__ import annotations

import html
import json
import os
import time
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from string import Template
from typing import Any

import numpy as np

from runtime.errors import RuntimeFault
from runtime.io.events import jsonable, read_events
from runtime.reports.media import VIDEO_BUDGET, key_frames, video_frames
from runtime.reports.page_data import page_data
from runtime.reports.plots import ImageView
from runtime.reports.summary_text import describe

__all__ = [
    "REPORT",
    "REPORT_FILES",
    "ReportError",
    "read_summary",
    "render_report",
    "report_run_directory",
    "stylesheet",
    "write_report",
]

REPORT = "report.html"
REPORT_FILES = (REPORT, f"{REPORT}.tmp")
"""What writing the page may leave in a run directory (the manifest lists both)."""
_LINKED = ("summary.json", "events.jsonl", "log.npz", "video.mp4", "error.txt", "manifest.json")


class ReportError(RuntimeFault):
    """A directory the page cannot be made of (not a run's, no readable ``summary.json``)."""


def _asset(name: str) -> str:
    return resources.files("runtime.reports").joinpath("assets", name).read_text("utf-8")


def stylesheet() -> str:
    """The pages' stylesheet (``report.html``'s, and a sweep's ``sweep.html``)."""
    return _asset("report.css")


def _script_json(value: Any) -> str:
    """JSON safe inside ``<script>``: every ``<`` (only ever inside a JSON string) written
    ``\\u003c``, so that no ``</script>`` or ``<!--`` of the run's strings ends the element."""
    text = json.dumps(jsonable(value), separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c")


def read_summary(run_dir: Path) -> dict[str, Any]:
    """``summary.json`` of ``run_dir``; :class:`ReportError` saying what is wrong otherwise."""
    if not run_dir.is_dir():
        what = "does not exist" if not run_dir.exists() else "is not a directory"
        raise ReportError(f"{run_dir} {what}: give the directory of a run (sotlang run --out)")
    path = run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ReportError(
            f"{run_dir} is not a run directory: it has no summary.json (a run writes it once "
            "it has ended)"
        ) from None
    except (OSError, ValueError) as exc:
        raise ReportError(f"cannot read {path}: {exc}") from None
    if not isinstance(summary, dict) or "outcome" not in summary:
        raise ReportError(f"{path} is not a run's summary (it has no outcome)")
    return summary


def _value(v: Any) -> str:
    if isinstance(v, dict | list):
        return f"<code>{html.escape(json.dumps(jsonable(v), indent=1))}</code>"
    if isinstance(v, float):
        return html.escape(f"{v:.6g}")
    return html.escape(str(v))


def _summary_table(summary: Mapping[str, Any]) -> str:
    rows = [
        f"<tr><td>{html.escape(str(k))}</td><td>{_value(v)}</td></tr>" for k, v in summary.items()
    ]
    return f'<table class="summary">{"".join(rows)}</table>'


def _warnings(summary: Mapping[str, Any]) -> str:
    found = summary.get("warnings") or []
    if not found:
        return ""
    items = "".join(
        f"<li><b>{html.escape(str(w.get('code')))}</b>: {html.escape(str(w.get('message')))}</li>"
        for w in found
        if isinstance(w, Mapping)
    )
    return f'<ul class="warnings" id="warnings">{items}</ul>'


def _video(run_dir: Path, frames: Any) -> str:
    link = '<a href="video.mp4">video.mp4</a>' if (run_dir / "video.mp4").is_file() else ""
    if not frames.frames:
        why = html.escape(frames.why or "")
        return f'<div id="video"><p class="note">Video not embedded: {why}. {link}</p></div>'
    shown = frames.fps / frames.stride
    return (
        '<div id="video"><figure><img id="video-frame" alt="the external view at the cursor" '
        f'width="{frames.width}" height="{frames.height}"></figure>'
        '<div class="video-controls"><button type="button" id="video-play">▶ play</button>'
        '<select id="video-speed" aria-label="speed"><option value="0.25">×0.25</option>'
        '<option value="0.5">×0.5</option><option value="1" selected>×1</option>'
        '<option value="2">×2</option></select>'
        f"<span>{len(frames.frames)} frames at {shown:.3g} fps, embedded; the file: {link}"
        "</span></div></div>"
    )


def _files(run_dir: Path) -> str:
    names = [n for n in _LINKED if (run_dir / n).is_file()]
    names += sorted(f"plots/{p.name}" for p in (run_dir / "plots").glob("*.png"))
    return " ".join(f'<a href="{html.escape(n)}">{html.escape(n)}</a>' for n in names)


def render_report(
    run_dir: Path,
    summary: Mapping[str, Any],
    events: Sequence[Mapping[str, Any]],
    log: Mapping[str, np.ndarray],
    views: Sequence[ImageView] | None = None,
    video_budget: int = VIDEO_BUDGET,
) -> str:
    """The page's text: ``summary``, ``events`` and ``log`` of the run in ``run_dir`` (its
    frames and video are read from there)."""
    data = page_data(log, events, views)
    frames = key_frames(run_dir)
    video = video_frames(run_dir / "video.mp4", video_budget)
    outcome = str(summary.get("outcome", "?"))
    mission = str(summary.get("mission", run_dir.name))
    labels = " · ".join(
        str(summary[k]) for k in ("mode_label", "perception_label") if summary.get(k)
    )
    stride = data["stride"]
    stride_note = (
        f'<p class="note">The lines are drawn every {stride}th tick of the log (at most '
        f"{len(data['time'])} points a line); log.npz has every tick.</p>"
        if stride > 1
        else ""
    )
    shown = [f for f in frames if f.jpeg]
    frames_note = (
        f'<p class="note">{len(frames) - len(shown)} more key frames in frames/ are not '
        "embedded (the page's budget for them is spent).</p>"
        if len(shown) < len(frames)
        else ""
    )
    if not frames:
        frames_note = '<p class="note">This run saved no key frames.</p>'
    made = time.strftime("%Y-%m-%d %H:%M:%S")
    fields = {
        "title": html.escape(f"{mission}: {outcome} — sotlang report"),
        "css": _asset("report.css"),
        "mission": html.escape(mission),
        "outcome": html.escape(outcome),
        "outcome_class": html.escape(outcome),
        "labels": html.escape(labels),
        "paragraph": html.escape(describe(summary)),
        "warnings": _warnings(summary),
        "stride_note": stride_note,
        "video": _video(run_dir, video),
        "frames_note": frames_note,
        "summary": _summary_table(summary),
        "files": _files(run_dir),
        "made": html.escape(f"Made by sotlang report on {made} from {run_dir.name}/."),
        "data": _script_json(data),
        "media": _script_json(
            {"video": video.jsonable(), "frames": [f.jsonable() for f in frames]}
        ),
        "script": _asset("report.js"),
    }
    return Template(_asset("report.html")).substitute(fields)


def write_report(
    run_dir: Path,
    *,
    summary: Mapping[str, Any] | None = None,
    events: Sequence[Mapping[str, Any]] | None = None,
    log: Mapping[str, np.ndarray] | None = None,
    views: Sequence[ImageView] | None = None,
    video_budget: int = VIDEO_BUDGET,
) -> Path:
    """Write ``run_dir/report.html`` (atomically) and return its path. What is not given is
    read from the directory: ``summary.json``, ``events.jsonl``, the log
    (:func:`runtime.io.load_log`: ``log.npz`` or a killed run's chunks; a run without either
    gets a page without plots). ``views``: the mission's centring tasks, for Fig. 3 (None: the
    first object in the left image). The caller owns :data:`REPORT_FILES` in the directory."""
    from runtime.io.logload import load_log

    if summary is None:
        summary = read_summary(run_dir)
    if events is None:
        path = run_dir / "events.jsonl"
        events = read_events(path) if path.is_file() else []
    if log is None:
        try:
            log = load_log(run_dir)
        except (FileNotFoundError, OSError, ValueError):
            log = {}
    text = render_report(run_dir, summary, events, log, views, video_budget)
    target = run_dir / REPORT
    tmp = target.with_name(REPORT + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, target)
    return target


def report_run_directory(run_dir: Path, views: Sequence[ImageView] | None = None) -> Path:
    """``sotlang report RUN_DIR``: claim the finished run's directory (refused while a run
    writes it, :class:`runtime.io.RunDirectoryError`), list the page in its manifest, write it."""
    from runtime.io.rundir import MANIFEST, RunDirectory

    summary = read_summary(run_dir)
    if not (run_dir / MANIFEST).is_file():
        raise ReportError(
            f"{run_dir} has no {MANIFEST}: it was not written by a run of this sotlang, and "
            "a report would write into a directory no run owns"
        )
    with RunDirectory.claim(run_dir, REPORT_FILES) as directory:
        directory.own(*REPORT_FILES)
        return write_report(run_dir, summary=summary, views=views)
