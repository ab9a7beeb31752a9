"""plot_walking writes a figure from a pattern or from a run log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from runtime.walking import WalkingError, WalkingPattern, plot_walking


def test_plot_from_a_pattern(straight_pattern: WalkingPattern, tmp_path: Path) -> None:
    out = plot_walking(straight_pattern, tmp_path / "plots" / "walk.png")
    assert out.is_file() and out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_from_a_log_mapping(straight_pattern: WalkingPattern, tmp_path: Path) -> None:
    p = straight_pattern
    log = {"t": p.t, "zmp_ref": p.zmp_ref, "zmp": p.zmp_multibody, "com": p.com}
    out = plot_walking(log, tmp_path / "walk.svg", footprints=p.footprints)
    text = out.read_text()
    assert "<svg" in text


def test_plot_rejects_a_log_without_the_series(tmp_path: Path) -> None:
    with pytest.raises(WalkingError, match="missing com"):
        plot_walking({"t": np.zeros(3), "zmp_ref": np.zeros((3, 2))}, tmp_path / "x.png")
