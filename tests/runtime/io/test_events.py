"""The events file survives a crash: every record is on disk as soon as it is written."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np

from runtime.io import EventLog, read_events, write_json_atomic


def test_records_round_trip_with_numpy_and_nan(tmp_path):
    path = tmp_path / "events.jsonl"
    with EventLog(path) as log:
        log.write({"t": np.float64(0.25), "stack": ("a", "b"), "why": [np.array([1.0, np.nan])]})
        log.write({"t": 0.3, "action": "pop"})
    records = read_events(path)
    assert records == [
        {"t": 0.25, "stack": ["a", "b"], "why": [[1.0, None]]},
        {"t": 0.3, "action": "pop"},
    ]


def test_a_killed_process_keeps_what_it_wrote(tmp_path):
    path = tmp_path / "events.jsonl"
    child = textwrap.dedent(
        f"""
        import os, signal
        from pathlib import Path
        from runtime.io import EventLog
        log = EventLog(Path({str(path)!r}))
        for k in range(5):
            log.write({{"tick": k}})
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", child], check=False)
    assert proc.returncode == -9
    assert [r["tick"] for r in read_events(path)] == [0, 1, 2, 3, 4]


def test_a_torn_last_line_is_skipped(tmp_path):
    path = tmp_path / "events.jsonl"
    path.write_text('{"tick": 0}\n{"tick": 1}\n{"ti', encoding="utf-8")
    assert read_events(path) == [{"tick": 0}, {"tick": 1}]


def test_summary_is_replaced_atomically(tmp_path):
    path = tmp_path / "summary.json"
    write_json_atomic(path, {"outcome": "success", "tick_ms": {"max": float("inf")}})
    assert json.loads(path.read_text()) == {"outcome": "success", "tick_ms": {"max": None}}
    assert not os.path.exists(str(path) + ".tmp")
