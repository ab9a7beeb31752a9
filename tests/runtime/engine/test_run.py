"""A run writes the run directory of DESIGN.md §5.3 and applies rules as §3.2 says."""

from __future__ import annotations

import json

import numpy as np
import pytest
from engine_plans import look_plan

from runtime.engine import RunOptions, run_mission
from runtime.io import read_events


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    options = RunOptions(out=out, mode="kinematic", perception="oracle", video_fps=10.0)
    return run_mission(look_plan(), options), out


def test_summary_has_the_contract_fields(finished):
    summary, out = finished
    assert json.loads((out / "summary.json").read_text()) == summary
    for key in (
        "mission",
        "outcome",
        "reason",
        "mode",
        "perception",
        "seed",
        "sim_time_s",
        "wall_time_s",
        "real_time_factor",
        "ticks",
        "fell",
        "held",
        "tick_ms",
        "events",
    ):
        assert key in summary, key
    assert set(summary["tick_ms"]) == {"median", "p99", "max"}
    assert summary["outcome"] == "success" and summary["reason"] == "rule at line 13 succeeded"
    assert summary["mode"] == "kinematic" and "no physics" in summary["mode_label"]
    assert summary["perception"] == "oracle" and "no pixels" in summary["perception_label"]
    assert summary["ticks"] == 162 and summary["sim_time_s"] == pytest.approx(0.81)
    assert summary["fell"] is False and summary["held"] == [] and summary["held_by"] == {}


def test_log_channels(finished):
    summary, out = finished
    log = np.load(out / "log.npz")
    n = summary["ticks"]
    assert list(log["figure/joint_velocities"]) == ["torso", "neck", "right_arm"]  # Talos's
    for name, shape in {
        "t": (n,),
        "q": (n, 39),
        "qdot": (n, 30),
        "q_ref": (n, 30),
        "com": (n, 3),
        "zmp_ref": (n, 3),
        "zmp": (n, 3),
        "base": (n, 7),
        "active": (n, 3),
        "solve_ms": (n,),
        "error/e_G": (n, 2),
        "error/e_chest": (n, 2),
        "error/e_legs": (n, 12),
        "object/ball/world": (n, 3),
        "object/ball/estimate": (n, 3),
        "pixel/left/ball": (n, 2),
        "pixel/right/ball": (n, 2),
    }.items():
        assert log[name].shape == shape, name
    assert log["task_names"].tolist() == ["e_legs", "e_G", "e_chest"]
    t, active = log["t"], log["active"]
    np.testing.assert_allclose(np.diff(t), 0.005)
    # e_chest is in the stack from the tick after t > 0.2 s until the one after t > 0.5 s
    on = t[active[:, 2]]
    assert on[0] == pytest.approx(0.205) and on[-1] == pytest.approx(0.5)
    assert np.isnan(log["error/e_chest"][~active[:, 2]]).all()
    assert np.isfinite(log["error/e_chest"][active[:, 2]]).all()
    seen = np.isfinite(log["pixel/left/ball"][:, 0])
    assert 20 <= seen.sum() <= 26  # 30 Hz camera over 0.81 s; NaN between frames
    # the centring task converges: the ball ends near the image centre
    assert np.linalg.norm(log["error/e_G"][-1]) < 0.5 * np.linalg.norm(log["error/e_G"][0])


def test_events_record_every_action_with_its_reason(finished):
    _, out = finished
    events = read_events(out / "events.jsonl")
    for e in events:
        assert {"t", "tick", "rule", "action", "task", "stack", "why"} <= set(e)
    rows = [(e["action"], e["task"], e.get("changed")) for e in events]
    assert rows[0] == ("start", None, None)
    assert ("push", "e_chest", True) in rows
    assert ("push", "e_chest", False) in rows  # already in the stack: a logged no-op
    assert ("pop", "e_3D_absent", False) in rows
    closes = [e for e in events if e["action"] == "close"]
    assert [(e["rule"], e["changed"]) for e in closes] == [(15, True), (16, False)]
    assert closes[1]["message"] == "close left_gripper: already closed, no change"
    push = next(e for e in events if e["action"] == "push" and e["changed"])
    assert push["rule"] == 10 and push["stack"] == ["e_legs", "e_chest", "e_G"]
    assert push["why"] == ["time = 0.205 > 0.2"]
    log = next(e for e in events if e["action"] == "log")
    assert log["message"] == "hello"


def test_first_outcome_in_file_order_wins(finished):
    """Both the succeed (line 13) and the fail (line 14) fire on the same tick."""
    summary, out = finished
    events = read_events(out / "events.jsonl")
    assert [e["action"] for e in events[-3:]] == ["succeed", "fail", "success"]
    assert summary["outcome"] == "success"


def test_run_directory_has_plots_frames_and_video(finished):
    _, out = finished
    assert {p.name for p in (out / "plots").glob("*.png")} >= {"stack.png", "image.png"}
    frames = sorted(p.name for p in (out / "frames").glob("*.png"))
    assert "t000.00s_start_external.png" in frames and "t000.00s_start_left.png" in frames
    assert any("tick00041" in f for f in frames)  # the push of e_chest at t = 0.205 s
    assert (out / "video.mp4").stat().st_size > 1000


def _video_frames(path) -> list[np.ndarray]:
    import cv2

    capture, frames = cv2.VideoCapture(str(path)), []
    ok, frame = capture.read()
    while ok:
        frames.append(frame)
        ok, frame = capture.read()
    return frames


@pytest.mark.parametrize("perception", ["oracle", "camera"])
def test_the_reports_worker_writes_every_frame_in_order(tmp_path, perception):
    """Video frames and key frames rendered and written in their own thread: the same video
    and the same images as inline."""
    videos, frames = [], []
    for threaded in (True, False):
        out = tmp_path / str(threaded)
        options = RunOptions(
            out=out,
            mode="kinematic",
            perception=perception,
            plots=False,
            video_fps=20.0,
            max_time=0.5,
            vision_thread=threaded,
        )
        run_mission(look_plan(), options)
        videos.append(_video_frames(out / "video.mp4"))
        frames.append({p.name: p.read_bytes() for p in (out / "frames").glob("*.png")})
    threaded_frames, inline_frames = videos
    assert len(threaded_frames) == len(inline_frames) == 10
    assert all(np.array_equal(a, b) for a, b in zip(threaded_frames, inline_frames, strict=True))
    assert not np.array_equal(threaded_frames[0], threaded_frames[-1])  # the robot moved
    assert len(frames[0]) >= 6 and frames[0] == frames[1]  # start, the rules' events, end


def test_max_time_ends_a_mission_without_an_ending(tmp_path):
    plan = look_plan(rules=())
    options = RunOptions(
        out=tmp_path,
        mode="kinematic",
        perception="oracle",
        video=False,
        frames=False,
        plots=False,
        max_time=0.1,
    )
    summary = run_mission(plan, options)
    assert summary["outcome"] == "failure"
    assert summary["reason"] == "no rule ended the mission within 0.1 s"


def test_the_time_limit_ends_a_run_and_the_summary_says_so(tmp_path):
    """No rule ended it by max_time: a failure, marked as the time limit's (not a rule's), with
    the limit and whether it is the default (the final paragraph names it)."""
    from runtime.run_options import DEFAULT_MAX_TIME, time_limit

    options = RunOptions(
        out=tmp_path, mode="kinematic", perception="oracle", video=False, frames=False,
        plots=False, max_time=0.1,
    )  # fmt: skip
    summary = run_mission(look_plan(), options)
    assert summary["outcome"] == "failure" and summary["ended_by_time_limit"] is True
    assert summary["time_limit_s"] == 0.1 and summary["time_limit_default"] is False
    assert summary["time_limit_source"] == "run"
    default = RunOptions(out=tmp_path)
    assert default.max_time is None and time_limit(None, default) == (DEFAULT_MAX_TIME, "default")
    assert DEFAULT_MAX_TIME == 120.0 and time_limit(60.0, default) == (60.0, "mission")


def test_a_rule_s_end_is_not_the_time_limit_s_and_the_times_add_up(finished):
    summary, _ = finished
    assert summary["ended_by_time_limit"] is False and summary["time_limit_default"] is True
    parts = summary["setup_s"] + summary["loop_s"] + summary["record_s"]
    assert summary["wall_time_s"] == pytest.approx(parts)
    assert summary["real_time_factor"] == pytest.approx(summary["sim_time_s"] / summary["loop_s"])


def test_the_log_keeps_the_truth_and_the_estimates_and_the_summary_their_gap(finished):
    """``base``, ``com``, ``zmp`` (truth) beside ``base/estimate``, ``com/estimate``,
    ``zmp/estimate`` (the controller's), the grasps by the grippers' sensors and by the
    contacts; ``estimation`` compares each estimate with the truth at its tick's start."""
    summary, out = finished
    log = np.load(out / "log.npz")
    n = summary["ticks"]
    assert log["base/estimate"].shape == (n, 7)
    assert log["com/estimate"].shape == log["zmp/estimate"].shape == (n, 3)
    for gripper in ("left_gripper", "right_gripper"):
        assert log[f"grasp/{gripper}/ball"].dtype == bool
        assert log[f"grasp_truth/{gripper}/ball"].shape == (n,)
    estimation = summary["estimation"]
    for key in ("base_position_error_m", "tilt_error_deg", "heading_error_deg", "com_error_m"):
        assert set(estimation[key]) == {"median", "p99", "max"}
    # a kinematic world: the legs' kinematics and the IMU are exact
    assert estimation["base_position_error_m"]["max"] < 1e-3
    assert estimation["tilt_error_deg"]["max"] < 1e-6
    shifted = np.linalg.norm(log["base/estimate"][1:, :3] - log["base"][:-1, :3], axis=1)
    assert shifted.max() == pytest.approx(estimation["base_position_error_m"]["max"])
    assert estimation["grasp_detection"] == []


@pytest.mark.parametrize("threaded", [True, False])
def test_the_inset_and_the_key_frames_follow_the_missions_first_camera(tmp_path, threaded):
    """A mission whose perception names ``right`` first: the key frames and the video's inset
    are the right camera's, not a camera called ``left`` (a robot may have none)."""
    import dataclasses

    import cv2

    from runtime.reports.video import compose_inset

    insets = {}
    for first in ("right", "left"):
        other = "left" if first == "right" else "right"
        plan = dataclasses.replace(look_plan(), cameras=(first, other))
        out = tmp_path / first
        options = RunOptions(
            out=out,
            mode="kinematic",
            perception="camera",
            plots=False,
            video_fps=10.0,
            max_time=0.3,
            vision_thread=threaded,
        )
        run_mission(plan, options)
        frames = sorted(p.name for p in (out / "frames").glob("*.png"))
        assert f"t000.00s_start_{first}.png" in frames
        assert not any(f.endswith(f"_{other}.png") for f in frames)
        key = cv2.imread(str(out / "frames" / f"t000.00s_start_{first}.png"))
        insets[first] = (key, _video_frames(out / "video.mp4")[0])
    for first, (key, video) in insets.items():
        other_key = insets["left" if first == "right" else "right"][0]
        mine = compose_inset(video, key).astype(float)
        theirs = compose_inset(video, other_key).astype(float)
        # the video frame's inset is nearer its own camera's image than the other camera's
        assert np.abs(mine - video).mean() < np.abs(theirs - video).mean()
