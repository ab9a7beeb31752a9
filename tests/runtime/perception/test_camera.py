"""``camera`` perception on rendered stereo pairs: a walking head, a drifting ball.

Every test runs the pipeline the engine will run: 200 Hz control ticks, 30 Hz camera ticks with
MuJoCo renders, the camera poses at capture time; the ball 1.3–1.9 m ahead.
"""

import numpy as np
import pytest
from perception_scene import CONTROL_DT, simulate

from runtime.perception import (
    CameraPerception,
    ObjectSpec,
    PerceptionError,
    PerceptionNoise,
    make_perception,
)

BALL = [ObjectSpec("ball", "red", 0.04)]
START = np.array([1.9, -0.35, 0.95])


def _statuses(trace, mask):
    return {s for s, m in zip(trace.status, mask, strict=True) if m}


def _camera(**options):
    return make_perception("camera", BALL, **options)


@pytest.mark.slow
def test_tracks_a_drifting_ball_from_a_walking_head(red_scene):
    trace = simulate(red_scene, _camera(), 3.0, START)
    errors = trace.error()
    assert np.median(errors) < 0.02
    assert np.median(errors) < 0.005  # what it really does (≈ 2 mm)
    assert np.percentile(errors, 95) < 0.02
    assert set(trace.status) == {"tracking"}
    # Between frames the estimate is predicted at 200 Hz: in the moving camera's frame it stays
    # as close to the truth as at the frames themselves (the head moves ~1 cm per frame).
    cam_err = np.linalg.norm(trace.estimate_cam - trace.truth_cam, axis=1)
    at_frames = np.zeros(len(cam_err), bool)
    at_frames[trace.camera_ticks] = True
    assert np.median(cam_err[~at_frames]) < 1.5 * np.median(cam_err[at_frames]) + 1e-3
    # ... and the corrections at the frames are small: no jumps in what the tasks see.
    steps = np.linalg.norm(np.diff(trace.estimate, axis=0), axis=1)
    assert np.percentile(steps[trace.camera_ticks[10:] - 1], 95) < 0.005
    head_motion = np.linalg.norm(np.diff(trace.truth_cam, axis=0), axis=1)
    assert head_motion.max() > 5 * np.median(steps)  # the camera-frame motion is the robot's


@pytest.mark.slow
def test_survives_drops_pixel_noise_and_latency(red_scene):
    """20 % dropped frames, 2 px of pixel noise and 0.1 s of latency together. At 1.6 m, 2 px is
    ±20 cm of depth per frame (Z²/(f·b)·√2·σ), so 'survives' means: keeps tracking, no outlier
    storms, the bearing stays within ~1 cm, the filter's covariance tells the truth."""
    noise = PerceptionNoise(pixel_sigma=2.0, drop_rate=0.2, latency=0.1, seed=11)
    perception = _camera(noise=noise)
    trace = simulate(red_scene, perception, 4.0, START)
    late = trace.t > 0.5
    assert trace.status[: round(0.1 / CONTROL_DT)] == ["unseen"] * round(0.1 / CONTROL_DT)
    assert _statuses(trace, late) <= {"tracking", "coasting"}
    summary = perception.summary()
    assert 0.1 < summary["dropped"] / summary["frames"] < 0.3
    assert summary["objects"]["ball"]["track"]["reinit"] == 0
    lateral = np.linalg.norm((trace.estimate_cam - trace.truth_cam)[late, :2], axis=1)
    assert np.median(lateral) < 0.015
    assert np.median(trace.error()[late]) < 0.08
    e = trace.estimate - trace.truth
    nees = [
        x @ np.linalg.solve(P[:3, :3], x)
        for x, P in zip(e[late], trace.covariance[late], strict=True)
    ]
    assert 0.5 < np.mean(nees) < 6.0  # χ²₃ has mean 3


@pytest.mark.slow
def test_recovers_after_half_a_second_of_occlusion(red_scene):
    trace = simulate(red_scene, _camera(), 3.0, START, occlude=(1.0, 1.5))
    during = (trace.t > 1.05) & (trace.t < 1.5)
    assert not trace.seen[during].any()
    assert _statuses(trace, during) <= {"coasting", "lost"}
    assert np.max(trace.error()[during]) < 0.03  # coasting on a 2 cm/s ball
    after = trace.t > 1.7
    assert _statuses(trace, after) == {"tracking"}
    assert np.median(trace.error()[after]) < 0.01


@pytest.mark.slow
def test_recovers_after_the_ball_leaves_the_view_and_returns(red_scene):
    trace = simulate(red_scene, _camera(), 3.5, START, look_away=(0.8, 2.2))
    away = (trace.t > 1.2) & (trace.t < 1.8)
    assert "lost" in _statuses(trace, away)
    after = trace.t > 2.5
    assert _statuses(trace, after) == {"tracking"}
    assert np.median(trace.error()[after]) < 0.01
    assert trace.perception.summary()["objects"]["ball"]["track"]["init"] == 2


@pytest.mark.slow
def test_drops_and_latency_alone_keep_the_centimetre(red_scene):
    """Without pixel noise, 20 % dropped frames and 0.1 s of latency cost little accuracy."""
    noise = PerceptionNoise(drop_rate=0.2, latency=0.1, seed=4)
    trace = simulate(red_scene, _camera(noise=noise), 3.0, START)
    late = trace.t > 0.5
    assert np.median(trace.error()[late]) < 0.01
    assert _statuses(trace, late) <= {"tracking", "coasting"}


def test_needs_images_and_segmentable_distinct_colours():
    with pytest.raises(PerceptionError, match=r"cannot segment 'cup' \(white\).*oracle"):
        CameraPerception([ObjectSpec("cup", "white", 0.05)])
    with pytest.raises(PerceptionError, match=r"share one: red: a, b"):
        CameraPerception([ObjectSpec("a", "red", 0.04), ObjectSpec("b", "red", 0.05)])
    assert CameraPerception.needs_images
