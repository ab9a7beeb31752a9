"""The page's data: the paper's figures from a log, every panel's channels chosen as the PNG
figures choose them, long logs thinned, the stack and the phases over time from the events."""

from __future__ import annotations

import json

import numpy as np
from runs import synthetic_events, synthetic_log

from runtime.reports.page_data import MAX_POINTS, page_data, rounded, stacks_over_time
from runtime.reports.plots import ImageView


def test_rounded_keeps_significant_digits_and_writes_nan_as_null() -> None:
    assert rounded(np.array([1.234567, 0.000123456, np.nan, np.inf])) == [
        1.2346,
        0.0001,
        None,
        None,
    ]
    assert rounded(np.array([[123456.7, 2.0]])) == [[123457.0, 2.0]]  # whole digits kept
    assert rounded(np.zeros(0)) == []
    assert rounded(np.full(2, np.nan)) == [None, None]


def test_every_figure_of_the_paper_is_a_panel() -> None:
    log = synthetic_log()
    data = page_data(log, synthetic_events(log))
    ids = [p["id"] for p in data["panels"]]
    assert ids == [
        "stack", "image", "image_rate", "gripper", "gripper_rate", "joints", "zmp_x", "zmp_y",
        "zmp_top",
    ]  # fmt: skip
    assert data["skipped"] == {}
    assert data["stride"] == 1 and len(data["time"]) == 600
    json.dumps(data, allow_nan=False)  # plain JSON: what the page's script parses
    panel = {p["id"]: p for p in data["panels"]}
    joints = [s["name"] for s in panel["joints"]["series"]]
    assert joints == ["torso_1", "head_1", "arm_right_1"]  # chest, head, right arm (Fig. 5)
    measured = panel["image"]["points"][0]
    assert len(measured["t"]) == len(range(0, 600, 7))  # the frames that saw the ball, kept whole
    assert panel["gripper"]["title"] == "ball in the right_gripper frame (paper Fig. 4)"


def test_the_stack_s_spans_follow_active_and_its_order_the_events() -> None:
    log = synthetic_log()
    events = synthetic_events(log)
    data = page_data(log, events)
    stack = data["panels"][0]
    assert stack["tasks"] == ["e_walk", "e_G", "e_3D"]
    assert stack["spans"][2] == [[1.0, 2.0]]  # ticks 200 to 400 at 5 ms
    assert stack["spans"][0] == [[0.0, float(log["t"][-1])]]
    assert data["stacks"] == [
        [0.0, ["e_walk", "e_G"]],
        [1.0, ["e_walk", "e_G", "e_3D"]],
        [2.0, ["e_walk", "e_G"]],
    ]
    assert data["phases"] == [
        {"name": "approach", "from": None, "t0": 0.0, "t1": 1.5},
        {"name": "grasp", "from": "approach", "t0": 1.5, "t1": float(log["t"][-1])},
    ]
    assert [data["events"][i]["action"] for i in data["marks"]] == ["push", "pop"]


def test_stacks_over_time_keeps_a_change_only() -> None:
    events = [{"t": 0.0, "stack": ["a"]}, {"t": 1.0, "stack": ["a"]}, {"t": 2.0, "stack": []}]
    assert stacks_over_time([*events, {"t": 3.0}]) == [[0.0, ["a"]], [2.0, []]]


def test_a_long_log_is_drawn_every_kth_tick_and_its_rates_from_every_tick() -> None:
    n = 3 * MAX_POINTS + 10
    log = synthetic_log(n)
    log["pixel_estimate/left/ball"][:, 0] = 0.0
    log["pixel_estimate/left/ball"][5, 0] = 1.0  # a tick that is not drawn: 100 px/s at tick 4
    data = page_data(log, [])
    assert data["stride"] == 4 and len(data["time"]) <= MAX_POINTS + 1
    assert data["time"][-1] == float(log["t"][-1])  # the last tick is always drawn
    rate = {p["id"]: p for p in data["panels"]}["image_rate"]["series"][0]["y"]
    assert rate[1] == 100.0  # tick 4: central differences of every tick, not of those drawn


def test_a_log_without_channels_leaves_panels_out_with_the_reason() -> None:
    log = synthetic_log()
    for name in ("zmp", "pixel/left/ball", "qdot"):
        del log[name]
    data = page_data(log, [])
    assert data["skipped"] == {
        "image": "the log has no pixel/* channel",
        "joints": "the log has no qdot",
        "zmp": "the log has no zmp",
    }
    assert [p["id"] for p in data["panels"]] == ["stack", "gripper", "gripper_rate"]
    assert page_data({}, [])["skipped"] == {"*": "the log has no ticks"}


def test_the_image_panel_shows_the_centring_task_longest_in_the_stack() -> None:
    log = synthetic_log()
    log["pixel/right/cube"] = np.c_[40 + log["t"], 200 - log["t"]]
    views = [ImageView("e_G", "right", "cube"), ImageView("e_3D", "left", "ball")]
    image = page_data(log, [], views)["panels"][1]
    assert image["title"] == "cube in the right image (e_G) (paper Fig. 3)"
    assert image["series"][0]["y"][0] == 40.0
