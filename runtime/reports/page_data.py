"""What ``report.html`` plots, as plain JSON-able values: the paper's figures from a run's log.

The page (:mod:`runtime.reports.page`) draws these with its own script; this module chooses the
channels and shapes them, as :mod:`runtime.reports.plots` does for the PNG figures:

- ``stack`` — each task's time in the stack (intervals, s) with the phases (Fig. 2);
- ``image``, ``image_rate`` — the centring task's object in its camera's image, filtered and
  measured (px), and the filtered point's rate (px/s) (Fig. 3);
- ``gripper``, ``gripper_rate`` — the object in the gripper frame (m, m/s) (Fig. 4);
- ``joints`` — the velocities (rad/s) of the profile's figure groups (Fig. 5);
- ``zmp_x``, ``zmp_y``, ``zmp_top`` — ZMP reference, measured ZMP and CoM over time (m), and
  from above.

The lines share one time axis, every ``stride``-th tick of the log so that a page holds at most
:data:`MAX_POINTS` samples per line (rates are computed on every tick first); the stack's
intervals and the measured image points (a few per camera frame) are kept whole. Values are
rounded to :data:`DIGITS` significant digits: the page is read by a person, not re-analysed.
A panel whose channels the log lacks is left out, with the reason in ``skipped``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from runtime.io.events import jsonable
from runtime.reports import channels as ch
from runtime.reports.plots import ImageView, figure_joints, image_view

__all__ = ["DIGITS", "MAX_EVENTS", "MAX_POINTS", "page_data", "rounded", "stacks_over_time"]

MAX_POINTS = 4000
"""Samples per line at most: a longer log is plotted every ``stride``-th tick."""
DIGITS = 5
"""Significant digits kept for each plotted value."""
MAX_EVENTS = 2000
"""Events listed at most (a chattering rule can write thousands); the page says how many more."""

Log = Mapping[str, np.ndarray]
Events = Sequence[Mapping[str, Any]]
_STACK_ACTIONS = {"push", "pop", "pop best of", "close", "open"}
_EVENT_KEYS = (
    "t",
    "tick",
    "rule",
    "rule_text",
    "action",
    "task",
    "changed",
    "message",
    "why",
    "stack",
    "phase",
    "from",
    "plan",
)


class _Skip(Exception):
    """A panel cannot be drawn from this log (the reason is the message)."""


def rounded(a: np.ndarray, digits: int = DIGITS) -> list[Any]:
    """``a`` as nested lists, each finite value to ``digits`` significant digits of the
    largest one, NaN and infinities as None (JSON has no NaN)."""
    x = np.asarray(a, float)
    finite = np.isfinite(x)
    scale = float(np.max(np.abs(x[finite]))) if finite.any() else 0.0
    decimals = digits - 1 - math.floor(math.log10(scale)) if scale > 0 else 0
    r = np.round(x, min(max(decimals, 0), 15))
    out = r.astype(object)
    out[~finite] = None
    return out.tolist()


def _need(log: Log, *names: str) -> None:
    missing = [n for n in names if n not in log]
    if missing:
        raise _Skip(f"the log has no {', '.join(missing)}")


def _first(log: Log, prefix: str, suffix: str = "") -> str:
    for name in log:
        if name.startswith(prefix) and name.endswith(suffix):
            return name
    raise _Skip(f"the log has no {prefix}*{suffix} channel")


def _rate(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """dy/dt on every tick (a log of one tick has none)."""
    if len(t) < 2:
        return np.full_like(y, np.nan)
    return np.gradient(y, t, axis=0)


class _Builder:
    def __init__(self, log: Log, stride: int) -> None:
        self.log = log
        self.t = np.asarray(log["t"], float)
        n = len(self.t)
        idx = np.arange(0, n, stride)
        if n and idx[-1] != n - 1:
            idx = np.r_[idx, n - 1]
        self.idx = idx

    def lines(
        self, pid: str, title: str, unit: str, series: Sequence[tuple[str, np.ndarray]]
    ) -> dict[str, Any]:
        return {
            "id": pid,
            "kind": "lines",
            "title": title,
            "unit": unit,
            "series": [{"name": name, "y": rounded(np.asarray(y)[self.idx])} for name, y in series],
        }


def _image(b: _Builder, views: Sequence[ImageView] | None) -> list[dict[str, Any]]:
    log = b.log
    if views is None:
        name = _first(log, "pixel/")  # the first camera's first object
        title = f"{ch.parse(name)[2]} in the {ch.parse(name)[1]} image"
    else:
        if not views:
            raise _Skip("the mission has no centring task")
        view = image_view(log, views)
        name = ch.pixel(view.camera, view.object)
        _need(log, name)
        title = f"{view.object} in the {view.camera} image ({view.task})"
    px = np.asarray(log[name], float)
    est_name = name.replace("pixel/", "pixel_estimate/", 1)
    est = np.asarray(log[est_name], float) if est_name in log else px
    seen = np.flatnonzero(np.isfinite(px).all(axis=1))
    image = b.lines(
        "image",
        f"{title} (paper Fig. 3)",
        "px",
        [("u (filtered)", est[:, 0]), ("v (filtered)", est[:, 1])],
    )
    image["points"] = [
        {"name": f"{c} (measured)", "of": k, "t": rounded(b.t[seen]), "y": rounded(px[seen, k])}
        for k, c in enumerate("uv")
    ]
    rate = _rate(est, b.t)
    image_rate = b.lines(
        "image_rate", "Image point's rate", "px/s", [("du/dt", rate[:, 0]), ("dv/dt", rate[:, 1])]
    )
    return [image, image_rate]


def _gripper(b: _Builder) -> list[dict[str, Any]]:
    name = _first(b.log, "object/", "gripper")
    p = np.asarray(b.log[name], float)
    parts = ch.parse(name)
    rate = _rate(p, b.t)
    return [
        b.lines(
            "gripper",
            f"{parts[1]} in the {parts[3]} frame (paper Fig. 4)",
            "m",
            [(c, p[:, k]) for k, c in enumerate("xyz")],
        ),
        b.lines(
            "gripper_rate",
            f"{parts[1]}'s velocity in the {parts[3]} frame",
            "m/s",
            [(f"d{c}/dt", rate[:, k]) for k, c in enumerate("xyz")],
        ),
    ]


def _joints(b: _Builder) -> list[dict[str, Any]]:
    _need(b.log, "qdot", "controlled_joints")
    qdot = np.asarray(b.log["qdot"], float)
    try:
        shown, title = figure_joints(b.log)
    except ValueError as exc:
        raise _Skip(str(exc)) from None
    return [
        b.lines(
            "joints",
            title,
            "rad/s",
            [(n.removesuffix("_joint"), qdot[:, i]) for i, n in shown],
        )
    ]


def _zmp(b: _Builder) -> list[dict[str, Any]]:
    _need(b.log, "com", "zmp_ref", "zmp")
    com, ref, zmp = (np.asarray(b.log[n], float) for n in ("com", "zmp_ref", "zmp"))
    panels = [
        b.lines(
            f"zmp_{axis}",
            f"ZMP and CoM, {axis}",
            "m",
            [("ZMP reference", ref[:, j]), ("ZMP (measured)", zmp[:, j]), ("CoM", com[:, j])],
        )
        for j, axis in enumerate("xy")
    ]
    panels.append(
        {
            "id": "zmp_top",
            "kind": "xy",
            "title": "ZMP reference and CoM from above",
            "unit": "m",
            "series": [
                {"name": "ZMP reference", "x": rounded(ref[b.idx, 0]), "y": rounded(ref[b.idx, 1])},
                {"name": "CoM", "x": rounded(com[b.idx, 0]), "y": rounded(com[b.idx, 1])},
            ],
        }
    )
    return panels


def _stack(b: _Builder, events: Events) -> dict[str, Any]:
    _need(b.log, "active", "task_names")
    t, active = b.t, np.asarray(b.log["active"], bool)
    names = [str(n) for n in b.log["task_names"]]
    spans = []
    for i in range(len(names)):
        edges = np.flatnonzero(np.diff(np.r_[0, active[:, i].astype(int), 0]))
        spans.append(
            [
                [float(t[a]), float(t[min(e, len(t) - 1)])]
                for a, e in zip(edges[::2], edges[1::2], strict=True)
            ]
        )
    return {
        "id": "stack",
        "kind": "stack",
        "title": "Tasks in the stack (paper Fig. 2)",
        "tasks": names,
        "spans": spans,
    }


def stacks_over_time(events: Events) -> list[list[Any]]:
    """``[t, stack]`` at each event that changed the stack (the start first): the stack in
    priority order (highest first) from that time on."""
    out: list[list[Any]] = []
    for e in events:
        stack = e.get("stack")
        if not isinstance(stack, list) or e.get("t") is None:
            continue
        if not out or out[-1][1] != stack:
            out.append([float(e["t"]), [str(s) for s in stack]])
    return out


def _phases(events: Events, end: float) -> list[dict[str, Any]]:
    entries = [e for e in events if e.get("action") == "phase" and e.get("t") is not None]
    return [
        {
            "name": str(e.get("phase")),
            "from": e.get("from"),
            "t0": float(e["t"]),
            "t1": float(entries[k + 1]["t"]) if k + 1 < len(entries) else end,
        }
        for k, e in enumerate(entries)
    ]


def page_data(log: Log, events: Events, views: Sequence[ImageView] | None = None) -> dict[str, Any]:
    """The page's plots, events, stacks and phases (keys: ``time``, ``stride``, ``t0``, ``t1``,
    ``panels``, ``skipped``, ``events``, ``events_left_out``, ``marks``, ``stacks``,
    ``phases``). ``views``: the mission's centring tasks, for Fig. 3 (None: the first object
    in the left image, as :func:`runtime.reports.plots.plot_image`)."""
    panels: list[dict[str, Any]] = []
    skipped: dict[str, str] = {}
    if "t" not in log or not len(log["t"]):
        b = None
        skipped["*"] = "the log has no ticks"
    else:
        b = _Builder(log, max(1, math.ceil(len(log["t"]) / MAX_POINTS)))
        makers = {
            "stack": lambda: [_stack(b, events)],
            "image": lambda: _image(b, views),
            "gripper": lambda: _gripper(b),
            "joints": lambda: _joints(b),
            "zmp": lambda: _zmp(b),
        }
        for key, make in makers.items():
            try:
                panels.extend(make())
            except _Skip as why:
                skipped[key] = str(why)
    t = b.t if b is not None else np.zeros(0)
    end = float(t[-1]) if len(t) else 0.0
    listed = [{k: e[k] for k in _EVENT_KEYS if k in e} for e in events[:MAX_EVENTS]]
    marks = [
        i
        for i, e in enumerate(listed)
        if e.get("action") in _STACK_ACTIONS and e.get("changed", True)
    ]
    return {
        "time": rounded(t[b.idx], 9) if b is not None else [],
        "stride": int(b.idx[1] - b.idx[0]) if b is not None and len(b.idx) > 1 else 1,
        "t0": float(t[0]) if len(t) else 0.0,
        "t1": end,
        "panels": panels,
        "skipped": skipped,
        "events": jsonable(listed),
        "events_left_out": max(0, len(events) - MAX_EVENTS),
        "marks": marks,  # the events drawn on every plot: those that changed the stack
        "stacks": stacks_over_time(events),
        "phases": _phases(events, end),
    }
