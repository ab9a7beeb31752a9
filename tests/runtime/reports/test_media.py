"""The video and the key frames as the page embeds them: JPEG within a budget, or a link."""

from __future__ import annotations

from pathlib import Path

from runs import write_video

from runtime.reports.media import key_frames, video_frames


def test_every_frame_is_embedded_when_the_budget_allows(tmp_path: Path) -> None:
    write_video(tmp_path / "video.mp4", 30)
    video = video_frames(tmp_path / "video.mp4")
    assert video.why is None and video.stride == 1 and video.total == len(video.frames) == 30
    assert (video.fps, video.width, video.height) == (15.0, 160, 120)
    assert all(f.startswith(b"\xff\xd8") for f in video.frames)  # JPEG


def test_a_larger_video_is_embedded_at_a_lower_rate_then_linked(tmp_path: Path) -> None:
    write_video(tmp_path / "video.mp4", 30)
    size = video_frames(tmp_path / "video.mp4").size
    lower = video_frames(tmp_path / "video.mp4", budget=int(size * 0.6))
    assert lower.why is None and lower.stride in (2, 3)  # estimated from the first frames
    assert len(lower.frames) == 30 // lower.stride and lower.size <= size * 0.6
    refused = video_frames(tmp_path / "video.mp4", budget=size // 5)
    assert refused.frames == [] and "MB a page may hold" in str(refused.why)


def test_no_video_says_so(tmp_path: Path) -> None:
    assert "no video" in str(video_frames(tmp_path / "video.mp4").why)
    (tmp_path / "broken.mp4").write_bytes(b"not a video")
    assert video_frames(tmp_path / "broken.mp4").frames == []


def test_key_frames_in_time_order_with_their_view(tmp_path: Path) -> None:
    import cv2
    import numpy as np

    (tmp_path / "frames").mkdir()
    for name in ("t010.50s_end_left.png", "t000.00s_start_external.png", "odd.png"):
        cv2.imwrite(str(tmp_path / "frames" / name), np.full((20, 30, 3), 90, np.uint8))
    found = key_frames(tmp_path)
    assert [(f.t, f.label, f.view) for f in found] == [
        (0.0, "start", "external"), (10.5, "end", "left"), (None, "odd", ""),
    ]  # fmt: skip
    assert all(f.jpeg.startswith(b"\xff\xd8") for f in found)
    assert [bool(f.jpeg) for f in key_frames(tmp_path, budget=1)] == [False] * 3
