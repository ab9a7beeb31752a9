"""Every shipped mission runs to success (kinematic world, oracle perception: fast), and the
run says what the mission meant: its events, its stack, its log channels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sotlang
from runtime.io import read_events
from runtime.robots.model import load_robot

MISSIONS = sorted((Path(__file__).resolve().parents[2] / "missions").glob("*.sot"))


@pytest.fixture(scope="module", params=MISSIONS, ids=[p.stem for p in MISSIONS])
def run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param.stem)
    summary = sotlang.run(
        request.param, out=out, mode="kinematic", perception="oracle", video=False, progress=False
    )
    return request.param, summary, out


@pytest.mark.slow
def test_mission_succeeds_without_falling(run):
    path, summary, _ = run
    assert summary["outcome"] == "success", (path.name, summary["reason"])
    assert summary["fell"] is False
    assert summary["mode"] == "kinematic" and summary["perception"] == "oracle"


@pytest.mark.slow
def test_events_follow_the_rules(run):
    path, summary, out = run
    mission = sotlang.load(path)
    events = read_events(out / "events.jsonl")
    # a phase's entry (its stack, its entry actions) is written at the line of its 'phase'
    lines = {r.line for r in mission.rules} | {p.span.line for p in mission.phases.values()}
    first = next(iter(mission.phases.values()), None)
    start = first.stack if first is not None and first.stack is not None else mission.stack
    assert events[0]["action"] == "start" and events[0]["stack"] == list(start)
    assert events[-1]["action"] == "success"
    for e in events[1:-1]:
        if e["rule"] is not None:
            assert e["rule"] in lines
            assert e["why"], e
        if e["action"] in ("push", "pop") and e["changed"]:
            assert (e["task"] in e["stack"]) == (e["action"] == "push")
    assert summary["events"] == len(events)  # every record of events.jsonl
    for name in summary["held"]:
        held = [e for e in events if e["action"] == "holding" and e["object"] == name]
        assert held, f"{name} held at the end but never grasped"


@pytest.mark.slow
def test_log_channels_cover_the_mission(run):
    path, summary, out = run
    mission = sotlang.load(path)
    log = np.load(out / "log.npz")
    n = summary["ticks"]
    nq = load_robot(summary["robot"]).model.nq  # the free flyer's 7 and the robot's joints
    assert log["t"].shape == (n,) and log["q"].shape == (n, nq)
    assert list(log["task_names"]) == list(mission.tasks)
    assert log["active"].shape == (n, len(mission.tasks))
    for task in mission.tasks:
        assert log[f"error/{task}"].shape[0] == n
    for obj in mission.objects:
        assert np.isfinite(log[f"object/{obj}/world"]).all()
        assert np.isfinite(log[f"object/{obj}/estimate"]).all()
    assert np.isfinite(log["qdot"]).all() and np.isfinite(log["com"]).all()


@pytest.mark.slow
def test_a_shipped_mission_runs_clean_no_chatter_and_its_limit_rules_act(run):
    """A success hides nothing (no run warning), no task is toggled back and forth (at most
    two push/pop cycles of a task in the whole run), and a ``pop best of`` rule removed a
    task — read from the events themselves."""
    path, summary, out = run
    assert summary["warnings"] == [], (path.name, summary["warnings"])
    events = read_events(out / "events.jsonl")
    changes: dict[str, int] = {}
    for e in events:
        if e["action"] in ("push", "pop", "pop best of") and e.get("changed") and e["task"]:
            changes[e["task"]] = changes.get(e["task"], 0) + 1
    assert all(n <= 4 for n in changes.values()), (path.name, changes)
    mission = sotlang.load(path)
    for rule in mission.rules:
        if "pop best of" in rule.text:
            acted = [e for e in events if e["rule"] == rule.line and e.get("changed")]
            assert acted, f"{path.name}: the pop best of rule at line {rule.line} never acted"
