"""Plots of a walk: ZMP reference, model ZMP, CoM and footprints (matplotlib, Agg, lazy import).

:func:`plot_walking` takes a :class:`~runtime.walking.pattern.WalkingPattern` or a run log (any
mapping with ``t`` (T,), ``zmp_ref`` (T, 2), ``com`` (T, 2 or 3) and optionally ``zmp`` and
``zmp_model`` (T, 2), as ``log.npz`` holds, DESIGN.md §5.3) and writes one figure: the
ground-plane view (footprints, ZMP reference, ZMPs, CoM) over the x(t) and y(t) time plots.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from runtime.errors import MissingDependencyError
from runtime.walking.errors import WalkingError
from runtime.walking.pattern import Footprint, WalkingPattern

__all__ = ["plot_walking"]


def plot_walking(
    source: WalkingPattern | Mapping[str, Any],
    path: str | Path,
    *,
    footprints: Sequence[Footprint] | None = None,
    title: str = "Walking: ZMP and CoM",
) -> Path:
    """Write the figure to ``path`` (PNG, SVG or PDF by its suffix) and return the path."""
    series = _series(source)
    if footprints is None and isinstance(source, WalkingPattern):
        footprints = source.footprints
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Polygon
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise MissingDependencyError(f"plot_walking needs matplotlib: {exc}") from exc
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(10, 8), constrained_layout=True)
    grid = fig.add_gridspec(3, 1, height_ratios=(2.0, 1.0, 1.0))
    top, ax_x, ax_y = (fig.add_subplot(grid[i]) for i in range(3))
    for fp in footprints or ():
        top.add_patch(
            Polygon(
                _rectangle(fp),
                closed=True,
                fill=False,
                color="tab:blue" if fp.side == "left" else "tab:red",
                lw=1.0,
            )
        )
    t = series["t"]
    styles = {
        "zmp_ref": ("ZMP reference", "k", "--"),
        "zmp_model": ("model ZMP (cart-table)", "tab:purple", ":"),
        "zmp": ("ZMP (multibody or measured)", "tab:green", "-"),
        "com": ("CoM", "tab:orange", "-"),
    }
    for key, (label, color, ls) in styles.items():
        if key not in series:
            continue
        xy = series[key]
        top.plot(xy[:, 0], xy[:, 1], ls, color=color, label=label, lw=1.2)
        ax_x.plot(t, xy[:, 0], ls, color=color, label=label, lw=1.2)
        ax_y.plot(t, xy[:, 1], ls, color=color, label=label, lw=1.2)
    top.set_aspect("equal", adjustable="datalim")
    top.set(xlabel="x (m)", ylabel="y (m)", title=title)
    top.legend(loc="best", fontsize=8)
    ax_x.set(xlabel="t (s)", ylabel="x (m)")
    ax_y.set(xlabel="t (s)", ylabel="y (m)")
    for ax in (top, ax_x, ax_y):
        ax.grid(True, alpha=0.3)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _series(source: WalkingPattern | Mapping[str, Any]) -> dict[str, np.ndarray]:
    if isinstance(source, WalkingPattern):
        return {
            "t": source.t,
            "zmp_ref": source.zmp_ref,
            "zmp_model": source.zmp_model,
            "zmp": source.zmp_multibody,
            "com": source.com[:, :2],
        }
    missing = [k for k in ("t", "zmp_ref", "com") if k not in source]
    if missing:
        raise WalkingError(
            f"plot_walking needs a WalkingPattern or a log with t, zmp_ref and com; "
            f"missing {', '.join(missing)} (keys: {', '.join(map(str, source))})"
        )
    out = {"t": np.asarray(source["t"], dtype=float).ravel()}
    for key in ("zmp_ref", "zmp_model", "zmp", "com"):
        if key in source:
            out[key] = np.asarray(source[key], dtype=float)[:, :2]
    return out


def _rectangle(fp: Footprint) -> np.ndarray:
    """Corners (4, 2) of a footprint's sole rectangle in the ground plane."""
    hl, hw = fp.size[0] / 2.0, fp.size[1] / 2.0
    c, s = math.cos(fp.pose.yaw), math.sin(fp.pose.yaw)
    local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
    return fp.pose.xy + local @ np.array([[c, s], [-s, c]])
