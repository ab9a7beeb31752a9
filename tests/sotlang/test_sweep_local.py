"""The local worker pool: a timed-out or raising run is recorded as that run's error."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from sotlang.sweep.local import run_local
from sotlang.sweep.work import CRASH_ENV, WorkItem


def _item(i: int, tmp_path: Path) -> WorkItem:
    return WorkItem(
        index=i, name=f"run-{i}", out=str(tmp_path / f"run-{i}"), seed=i, source="", path="x"
    )


@pytest.mark.slow
def test_timeout_and_raise_cost_their_run_only(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(CRASH_ENV, "0:hang,1:raise")
    records: list[dict[str, Any]] = []
    run_local([_item(0, tmp_path), _item(1, tmp_path), _item(2, tmp_path)], 2, records.append, 3.0)
    by_index = {r["index"]: r for r in records}
    assert sorted(by_index) == [0, 1, 2] and len(records) == 3
    assert by_index[0]["outcome"] == "error" and by_index[0]["reason"] == "timed out after 3 s"
    assert (
        by_index[1]["reason"] == f"internal error: RuntimeError: {CRASH_ENV} asked run 1 to raise"
    )
    # Run 2 is an empty mission text: an invalid mission is that run's error, not the pool's.
    assert by_index[2]["outcome"] == "error"
    assert by_index[2]["reason"].startswith("invalid mission with these values:")
    assert (tmp_path / "run-2" / "output.log").exists()
