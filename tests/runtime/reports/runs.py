"""A finished run's directory made without a simulation, for the page tests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

TASKS = ["e_walk", "e_G", "e_3D"]


def synthetic_log(n: int = 600, dt: float = 0.005) -> dict[str, np.ndarray]:
    """A log with every channel the page plots: e_3D in the stack from tick 200 to 400."""
    t = np.arange(n) * dt
    active = np.zeros((n, 3), bool)
    active[:, :2] = True
    active[200:400, 2] = True
    seen = np.full((n, 2), np.nan)
    seen[::7] = np.c_[160 + 20 * np.sin(t), 120 + 5 * np.cos(t)][::7]
    return {
        "t": t,
        "task_names": np.array(TASKS),
        "active": active,
        "pixel/left/ball": seen,
        "pixel_estimate/left/ball": np.c_[160 + 20 * np.sin(t), 120 + 5 * np.cos(t)],
        "object/ball/in/right_gripper": np.c_[0.01 * t, -0.01 * t, 0.5 - t / 4],
        "qdot": np.c_[np.sin(3 * t), np.cos(2 * t), 0.5 * np.sin(t), np.zeros(n)],
        "controlled_joints": np.array(
            ["leg_left_1_joint", "torso_1_joint", "head_1_joint", "arm_right_1_joint"]
        ),
        "com": np.c_[t * 0.1, 0.02 * np.sin(4 * t), 0 * t + 0.87],
        "zmp_ref": np.c_[t * 0.1, 0.05 * np.sign(np.sin(4 * t)), 0 * t],
        "zmp": np.c_[t * 0.1, 0.05 * np.sin(4 * t), 0 * t],
    }


def synthetic_events(log: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    t = log["t"]
    walk = ["e_walk", "e_G"]
    return [
        {"t": 0.0, "tick": 0, "rule": None, "action": "start", "task": None, "stack": walk},
        {"t": 0.0, "tick": 0, "action": "phase", "phase": "approach", "from": None, "stack": walk},
        {
            "t": float(t[200]),
            "tick": 200,
            "rule": 12,
            "action": "push",
            "task": "e_3D",
            "changed": True,
            "message": "push e_3D: e_walk > e_G > e_3D",
            "stack": [*walk, "e_3D"],
            "why": ["distance(right_shoulder, ball) = 0.5 < 0.64"],
        },
        {
            "t": float(t[300]),
            "tick": 300,
            "action": "phase",
            "phase": "grasp",
            "from": "approach",
            "stack": [*walk, "e_3D"],
        },
        {
            "t": float(t[400]),
            "tick": 400,
            "rule": 13,
            "action": "pop",
            "task": "e_3D",
            "changed": True,
            "message": "pop e_3D: e_walk > e_G",
            "stack": walk,
            "why": [],
        },
        {
            "t": float(t[-1]),
            "tick": len(t) - 1,
            "rule": None,
            "action": "success",
            "task": None,
            "stack": walk,
            "why": ["rule at line 14 succeeded"],
        },
    ]


def synthetic_summary(out: Path, **extra: Any) -> dict[str, Any]:
    return {
        "mission": "synthetic",
        "outcome": "success",
        "reason": "rule at line 14 succeeded",
        "mode": "kinematic",
        "mode_label": "kinematic (no physics)",
        "perception": "oracle",
        "perception_label": "oracle (no pixels)",
        "seed": 7,
        "sim_time_s": 3.0,
        "wall_time_s": 2.0,
        "setup_s": 1.0,
        "loop_s": 0.5,
        "record_s": 0.5,
        "real_time_factor": 6.0,
        "ticks": 600,
        "fell": False,
        "held": [],
        "tick_ms": {"median": 0.4, "p99": 1.0, "max": 2.0},
        "events": 6,
        "out": str(out),
        "warnings": [{"code": "R101", "message": "an object no camera saw"}],
        **extra,
    }


def write_video(path: Path, frames: int, size: tuple[int, int] = (160, 120)) -> None:
    from runtime.reports.video import VideoWriter

    rng = np.random.default_rng(0)
    with VideoWriter(path, 15.0) as video:
        for k in range(frames):
            image = rng.integers(0, 255, (size[1], size[0], 3), dtype=np.uint8)  # noise: large
            image[:, : 4 * k % size[0]] = 40
            video.add(image)


def make_run(
    out: Path,
    *,
    video_frames: int = 45,
    summary: dict[str, Any] | None = None,
    events: list[dict[str, Any]] | None = None,
) -> Path:
    """A finished run's directory as ``sotlang run`` leaves it (manifest included), from
    :func:`synthetic_log`: 3 s, a video of ``video_frames`` frames (0: none), two key frames."""
    import cv2

    from runtime.io.rundir import RunDirectory

    log = synthetic_log()
    files = ["summary.json", "events.jsonl", "log.npz"]
    frames = ["frames/t000.00s_start_external.png", "frames/t001.00s_tick00200_left.png"]
    out.mkdir(parents=True, exist_ok=True)
    with RunDirectory.claim(out) as directory:
        directory.start()
        directory.own(*files, *frames, *(["video.mp4"] if video_frames else []))
        np.savez_compressed(out / "log.npz", **log)
        records = synthetic_events(log) if events is None else events
        (out / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in records))
        (out / "summary.json").write_text(json.dumps(summary or synthetic_summary(out)))
        (out / "frames").mkdir()
        for k, name in enumerate(frames):
            image = np.zeros((60, 80, 3), np.uint8)
            image[:, :, k] = 200
            cv2.imwrite(str(out / name), image)
        if video_frames:
            write_video(out / "video.mp4", video_frames)
    return out
