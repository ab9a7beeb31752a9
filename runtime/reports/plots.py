"""The paper's figures, drawn from a run's ``log.npz`` and ``events.jsonl``.

- ``stack.png`` — tasks in the stack over time with the events (paper Fig. 2), the phases
  shaded and named;
- ``image.png`` — the centring task's object in its camera's image, pixels and pixel velocity
  (Fig. 3): with several centring tasks, the one longest in the stack (:func:`image_view`);
- ``gripper.png`` — the object in the gripper frame, position and velocity (Fig. 4);
- ``joint_velocities.png`` — the velocities of the joint groups the robot's profile names for
  it (Fig. 5: Talos's chest, head, right arm);
- ``zmp_com.png`` — ZMP reference, measured ZMP and CoM, over time and from above.

Each figure is a function of the log; one that lacks its channels is skipped with a reason.
matplotlib is imported lazily with the Agg backend (no display needed). Figures whose labels
are fixed words use fixed margins (:data:`MARGINS`); the constrained layout engine, which lays
out every text twice, is kept for the stack's task names only (it halves the time of a figure).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from runtime.reports import channels as ch

__all__ = [
    "FIGURES",
    "MARGINS",
    "ImageView",
    "centring_views",
    "figure_joints",
    "image_view",
    "write_plots",
]

Log = Mapping[str, np.ndarray]
Events = list[dict[str, Any]]


class _Skip(Exception):
    """A figure cannot be drawn from this log (the reason is the message)."""


def _need(log: Log, *names: str) -> None:
    missing = [n for n in names if n not in log]
    if missing:
        raise _Skip(f"the log has no {', '.join(missing)}")


def _mark_events(ax: Any, events: Events) -> None:
    marked = (e for e in events if e.get("action") in _STACK_ACTIONS and e.get("changed", True))
    for k, e in enumerate(marked):
        ax.axvline(e["t"], color="0.5", lw=0.8, ls="--")
        ax.annotate(
            f"({k + 1})",
            (e["t"], 1.0),
            xycoords=("data", "axes fraction"),
            fontsize=7,
            ha="left",
            va="top",
        )


_STACK_ACTIONS = {"push", "pop", "pop best of", "close", "open"}


def plot_stack(log: Log, events: Events, fig: Any) -> None:
    _need(log, "t", "active", "task_names")
    t, active, names = (
        log["t"],
        np.asarray(log["active"], bool),
        [str(n) for n in log["task_names"]],
    )
    ax = fig.add_subplot(1, 1, 1)
    for i in range(len(names)):
        on = active[:, i]
        edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
        spans = [
            (t[a], t[min(b, len(t) - 1)] - t[a])
            for a, b in zip(edges[::2], edges[1::2], strict=True)
        ]
        ax.broken_barh(spans, (i - 0.35, 0.7), color=f"C{i % 10}")
    ax.set_yticks(range(len(names)), names)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    ax.set_title("Tasks in the stack (paper Fig. 2)")
    _shade_phases(ax, events, float(t[-1]) if len(t) else 0.0)
    _mark_events(ax, events)


def _shade_phases(ax: Any, events: Events, end: float) -> None:
    """Each phase's time as a band behind the bars, alternately shaded, named at its top."""
    entries = [e for e in events if e.get("action") == "phase"]
    for k, e in enumerate(entries):
        start = float(e["t"])
        stop = float(entries[k + 1]["t"]) if k + 1 < len(entries) else end
        ax.axvspan(start, max(stop, start), color="0.93" if k % 2 == 0 else "0.85", zorder=0)
        ax.annotate(
            str(e.get("phase")),
            (start, 0.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, 2),
            textcoords="offset points",
            fontsize=7,
            ha="left",
            va="bottom",
            color="0.3",
        )


def _first(log: Log, prefix: str, suffix: str = "") -> str:
    for name in log:
        if name.startswith(prefix) and name.endswith(suffix):
            return name
    raise _Skip(f"the log has no {prefix}*{suffix} channel")


@dataclass(frozen=True)
class ImageView:
    """A centring task (``center(object, camera: c)``): what Fig. 3 shows."""

    task: str
    camera: str
    object: str


def centring_views(tasks: Mapping[str, Any]) -> list[ImageView]:
    """The views of a plan's ``center`` tasks (task name -> a value with ``kind`` and ``args``,
    as :class:`runtime.engine.TaskPlan`), in declaration order."""
    return [
        ImageView(name, str(task.args["camera"]), str(task.args["object"]))
        for name, task in tasks.items()
        if task.kind == "center"
    ]


def image_view(log: Log, views: Sequence[ImageView]) -> ImageView:
    """The view of the centring task longest in the stack (``active``), the first one on a tie
    or without the ``active`` channel."""
    if not views:
        raise _Skip("the mission has no centring task")
    names = [str(n) for n in log.get("task_names", [])]
    active = np.asarray(log.get("active", np.zeros((0, len(names)))), bool)

    def ticks(v: ImageView) -> int:
        if v.task not in names or active.ndim != 2 or active.shape[1] != len(names):
            return 0
        return int(active[:, names.index(v.task)].sum())

    return max(views, key=ticks)  # max keeps the first of equals


def plot_image(
    log: Log, events: Events, fig: Any, views: Sequence[ImageView] | None = None
) -> None:
    """The object in the image (paper Fig. 3). ``views``: the mission's centring tasks (their
    object and camera); None, for a log without a plan: the first object in the first camera's
    image."""
    _need(log, "t")
    if views is None:
        name = _first(log, "pixel/")  # the first camera's first object
        title = f"{ch.parse(name)[2]} in the {ch.parse(name)[1]} image"
    else:
        view = image_view(log, views)
        name = ch.pixel(view.camera, view.object)
        _need(log, name)
        title = f"{view.object} in the {view.camera} image ({view.task})"
    t, px = log["t"], np.asarray(log[name], float)
    est_name = name.replace("pixel/", "pixel_estimate/", 1)
    est = np.asarray(log[est_name], float) if est_name in log else px
    ax1, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2, sharex=None)
    for j, label in enumerate(("u", "v")):
        ax1.plot(t, est[:, j], color=f"C{j}", label=f"{label} (filtered)")
        ax1.plot(t, px[:, j], ".", ms=2, color=f"C{j}", alpha=0.4, label=f"{label} (measured)")
        ax2.plot(t, np.gradient(est[:, j], t), color=f"C{j}", label=f"d{label}/dt")
    ax1.set_ylabel("pixel")
    ax1.set_title(f"{title} (paper Fig. 3)")
    ax1.legend(fontsize=7, ncol=2)
    ax2.set_ylabel("pixel/s")
    ax2.set_xlabel("time (s)")
    ax2.legend(fontsize=7)
    _mark_events(ax1, events)


def plot_gripper(log: Log, events: Events, fig: Any) -> None:
    _need(log, "t")
    name = _first(log, "object/", "gripper")
    t, p = log["t"], np.asarray(log[name], float)
    ax1, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    for j, label in enumerate("xyz"):
        ax1.plot(t, p[:, j], color=f"C{j}", label=label)
        ax2.plot(t, np.gradient(p[:, j], t), color=f"C{j}", label=f"d{label}/dt")
    parts = ch.parse(name)
    ax1.set_title(f"{parts[1]} in the {parts[3]} frame (paper Fig. 4)")
    ax1.set_ylabel("m")
    ax2.set_ylabel("m/s")
    ax2.set_xlabel("time (s)")
    ax1.legend(fontsize=7)
    _mark_events(ax1, events)


def figure_joints(log: Log) -> tuple[list[tuple[int, str]], str]:
    """The joints of the joint-velocity figure (paper Fig. 5): (column of ``qdot``, name) of
    the robot profile's ``figures.joint_velocities`` groups, and the figure's title. A log
    written before the profile said (no ``figure/joint_velocities``) shows Talos's chest, head
    and right arm, by their names. ValueError when none of them is in the log."""
    names = [str(n) for n in log["controlled_joints"]]
    if "figure/joint_velocities" not in log:
        prefixes = ("torso", "head", "arm_right")
        shown = [(i, n) for i, n in enumerate(names) if n.startswith(prefixes)]
        label = "chest, head, right arm"
    else:
        groups = [str(g) for g in log["figure/joint_velocities"]]
        cols = [int(c) for g in groups if f"group/{g}" in log for c in log[f"group/{g}"]]
        shown = [(c, names[c]) for c in dict.fromkeys(cols)]
        label = ", ".join(groups)
    if not shown:
        raise ValueError(f"no {label} joints among the controlled joints")
    return shown, f"Joint velocities: {label} (paper Fig. 5)"


def plot_joint_velocities(log: Log, events: Events, fig: Any) -> None:
    _need(log, "t", "qdot", "controlled_joints")
    t, qdot = log["t"], np.asarray(log["qdot"], float)
    try:
        shown, title = figure_joints(log)
    except ValueError as exc:
        raise _Skip(str(exc)) from None
    ax = fig.add_subplot(1, 1, 1)
    for i, n in shown:
        ax.plot(t, qdot[:, i], lw=0.8, label=n.removesuffix("_joint"))
    ax.set_ylabel("rad/s")
    ax.set_xlabel("time (s)")
    ax.set_title(title)
    ax.legend(fontsize=6, ncol=4)
    _mark_events(ax, events)


def plot_zmp_com(log: Log, events: Events, fig: Any) -> None:
    _need(log, "t", "com", "zmp_ref", "zmp")
    t = log["t"]
    com, ref, zmp = (np.asarray(log[n], float) for n in ("com", "zmp_ref", "zmp"))
    for j, axis in enumerate("xy"):
        ax = fig.add_subplot(1, 3, j + 1)
        ax.plot(t, ref[:, j], label="ZMP reference")
        ax.plot(t, zmp[:, j], lw=0.7, label="ZMP (measured)")
        ax.plot(t, com[:, j], label="CoM")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{axis} (m)")
        ax.legend(fontsize=7)
    ax = fig.add_subplot(1, 3, 3)
    ax.plot(ref[:, 0], ref[:, 1], label="ZMP reference")
    ax.plot(com[:, 0], com[:, 1], label="CoM")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("from above", fontsize=9)


FIGURES: dict[str, tuple[Callable[[Log, Events, Any], None], tuple[float, float]]] = {
    "stack.png": (plot_stack, (8.0, 3.5)),
    "image.png": (plot_image, (8.0, 5.0)),
    "gripper.png": (plot_gripper, (8.0, 5.0)),
    "joint_velocities.png": (plot_joint_velocities, (8.0, 4.0)),
    "zmp_com.png": (plot_zmp_com, (12.0, 3.5)),
}
"""File name -> (drawing function, figure size in inches)."""

_TWO_ROWS = {"left": 0.1, "right": 0.985, "bottom": 0.095, "top": 0.95, "hspace": 0.2}
MARGINS: dict[str, dict[str, float]] = {
    "image.png": _TWO_ROWS,
    "gripper.png": _TWO_ROWS,
    "joint_velocities.png": {"left": 0.085, "right": 0.99, "bottom": 0.12, "top": 0.935},
    "zmp_com.png": {"left": 0.06, "right": 0.99, "bottom": 0.135, "top": 0.935, "wspace": 0.3},
}
"""File name -> fixed subplot margins (figure fractions); the others use constrained layout."""


def write_plots(
    log: Log, events: Events, out_dir: Path, views: Sequence[ImageView] | None = None
) -> tuple[list[Path], dict[str, str]]:
    """Draw every figure into ``out_dir``; return the files written and why others were skipped.
    ``views`` are the mission's centring tasks, for Fig. 3 (:func:`plot_image`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    written, skipped = [], {}
    for filename, (draw, size) in FIGURES.items():
        margins = MARGINS.get(filename)
        fig = plt.figure(figsize=size, layout=None if margins else "constrained")
        if margins:
            fig.subplots_adjust(**margins)
        if draw is plot_image:
            draw = partial(plot_image, views=views)
        try:
            draw(log, events, fig)
        except _Skip as why:
            skipped[filename] = str(why)
        else:
            fig.savefig(out_dir / filename, dpi=110)
            written.append(out_dir / filename)
        finally:
            plt.close(fig)
    return written, skipped
