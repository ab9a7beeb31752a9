"""``sweep.html``: a sweep's page, self-contained like a run's ``report.html``.

It holds the sweep's paragraph (:func:`~sotlang.sweep.report.describe_sweep`), the success
table (counts, rate and its 95 % Wilson interval, the failures grouped by reason), the outcome
plot (``sweep.png``, embedded), and one row per run with its seed, its varied values, its
outcome and key metrics, and a link to its page (``run-0007/report.html``; its
``summary.json`` when the run wrote no page). Written at the end of the sweep, and when it is
stopped; ``sotlang report SWEEP_DIR`` writes it again from ``sweep.json``. No script: it is
a table and a picture. Every string of the sweep reaches the page through :func:`html.escape`.
"""

from __future__ import annotations

import base64
import html
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from runtime.errors import RuntimeFault
from runtime.reports.page import REPORT, stylesheet
from sotlang.sweep.report import describe_sweep

__all__ = ["SWEEP_PAGE", "is_sweep_directory", "sweep_page_of_directory", "write_sweep_page"]

SWEEP_PAGE = "sweep.html"
_E = html.escape


def is_sweep_directory(path: Path) -> bool:
    return (path / "sweep.json").is_file() and not (path / "summary.json").exists()


def _pct(x: Any) -> str:
    return f"{100 * x:.1f} %" if isinstance(x, int | float) else "n/a"


def _num(x: Any, unit: str = "") -> str:
    if isinstance(x, bool) or not isinstance(x, int | float):
        return "—" if x is None else _E(str(x))
    return f"{x:.4g}{unit}"


def _link(out: Path, run_dir: str) -> str:
    for name in (REPORT, "summary.json"):
        if (out / run_dir / name).is_file():
            return f'<a href="{_E(run_dir)}/{name}">{_E(run_dir)}</a>'
    return _E(run_dir)


def _varied(report: Mapping[str, Any]) -> list[tuple[str, str, int | None, str]]:
    """(header, --vary name, component or None, unit) for each varied component."""
    cols = []
    for v in report["options"]["vary"]:
        labels = v["labels"]
        for k, label in enumerate(labels):
            cols.append((label, v["name"], k if len(labels) > 1 else None, v["unit"]))
    return cols


def _runs_table(report: Mapping[str, Any], out: Path) -> str:
    cols = _varied(report)
    head = ["run", "seed", *(f"{c[0]} ({c[3]})" if c[3] else c[0] for c in cols)]
    head += ["outcome", "reason", "sim time (s)", "grasp (s)", "centring (px)", "wall (s)"]
    rows = []
    for r in report.get("runs", []):
        m = r.get("metrics") or {}
        cells = [_link(out, str(r.get("run_dir", r.get("name")))), _E(str(r.get("seed")))]
        for _, name, k, _unit in cols:
            value = (r.get("varied") or {}).get(name)
            cells.append(_num(value[k] if k is not None and isinstance(value, list) else value))
        outcome = str(r.get("outcome"))
        cells += [
            f'<span class="badge {_E(outcome)}">{_E(outcome)}</span>',
            _E(str(r.get("reason", ""))),
            _num(m.get("sim_time_s")),
            _num(m.get("grasp_time_s")),
            _num(m.get("centering_px_median")),
            _num(r.get("worker_wall_s")),
        ]
        rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    header = "".join(f"<th>{_E(h)}</th>" for h in head)
    return (
        f'<table id="runs"><thead><tr>{header}</tr></thead><tbody>{"".join(rows)}</tbody></table>'
    )


def _success_table(report: Mapping[str, Any]) -> str:
    agg = report.get("aggregate") or {}
    counts = agg.get("counts") or {}
    low, high = agg.get("wilson_95") or (None, None)
    rows = [("runs", str(agg.get("runs", 0)))]
    rows += [(k, str(counts.get(k, 0))) for k in ("success", "failure", "error", "interrupted")]
    rows += [
        ("fell", str(agg.get("fell", 0))),
        ("success rate", _pct(agg.get("success_rate"))),
        ("95 % Wilson interval", f"{_pct(low)} – {_pct(high)}"),
    ]
    body = "".join(f"<tr><td>{_E(k)}</td><td class='num'>{_E(v)}</td></tr>" for k, v in rows)
    groups = "".join(
        f"<tr><td>{_E(str(g['outcome']))}</td><td class='num'>{g['count']}</td>"
        f"<td>{_E(str(g['reason']))}</td><td>{_E(', '.join(str(i) for i in g['runs']))}</td></tr>"
        for g in agg.get("failures", [])
    )
    failures = (
        "<h3>Failures by reason</h3><table id='failures'><thead><tr><th>outcome</th>"
        f"<th class='num'>runs</th><th>reason</th><th>which</th></tr></thead>{groups}</table>"
        if groups
        else ""
    )
    return f'<table id="success" class="summary">{body}</table>{failures}'


def _plot(out: Path) -> str:
    path = out / "sweep.png"
    if not path.is_file():
        return '<p class="note">No outcome plot (sweep.png was not written).</p>'
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    alt = "outcomes against the varied values"
    return f'<img id="outcome-plot" alt="{alt}" src="data:image/png;base64,{data}">'


def render_sweep_page(report: Mapping[str, Any], out: Path) -> str:
    name = str(report["mission"]["name"])
    unfinished = "".join(
        f"<li>{_E(str(u.get('name')))}: {_E(str(u.get('why')))}</li>"
        for u in report.get("unfinished_runs", [])
    )
    csp = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy" content="{csp}">
<title>{_E(name)}: sweep of {len(report.get("runs", []))} runs — sotlang</title>
<style>
{stylesheet()}
#outcome-plot {{ max-width: 100%; border: 1px solid var(--line); }}
#runs {{ font-size: 13px; }}
</style>
</head>
<body>
<header><h1>{_E(name)} <span class="labels">sweep</span></h1></header>
<main>
<pre id="outcome">{_E(describe_sweep(report))}</pre>
<h2>Success</h2>
{_success_table(report)}
{f"<h3>Unfinished runs</h3><ul>{unfinished}</ul>" if unfinished else ""}
<h2>Outcomes against the varied values</h2>
{_plot(out)}
<h2>Runs</h2>
<p class="note">Each run's name links to its page (report.html).</p>
{_runs_table(report, out)}
<p class="files"><a href="sweep.json">sweep.json</a> <a href="sweep.png">sweep.png</a></p>
</main>
</body>
</html>
"""


def write_sweep_page(report: Mapping[str, Any], out: Path) -> Path:
    """Write ``out/sweep.html`` (atomically) from the sweep's report (``sweep.json``)."""
    target = out / SWEEP_PAGE
    tmp = target.with_name(SWEEP_PAGE + ".tmp")
    tmp.write_text(render_sweep_page(report, out), encoding="utf-8")
    os.replace(tmp, target)
    return target


class SweepPageError(RuntimeFault):
    """A sweep directory whose page cannot be written (its ``sweep.json`` is unreadable)."""


def sweep_page_of_directory(out: Path) -> Path:
    """``sotlang report SWEEP_DIR``: ``sweep.html`` again from ``sweep.json``, refused while a
    sweep writes the directory (its ``sweep.lock``)."""
    from runtime.io.rundir import DirectoryLock
    from sotlang.sweep.runner import SWEEP_LOCK

    try:
        report = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
        report["mission"]["name"], report["options"]["vary"], report["aggregate"]["counts"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SweepPageError(f"cannot read {out / 'sweep.json'}: {exc}") from None
    lock = DirectoryLock(out, SWEEP_LOCK, "sweep")
    try:
        return write_sweep_page(report, out)
    finally:
        lock.release()
