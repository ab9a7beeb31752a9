"""The pipeline both perceptions share: timing, drops, noise, latency, summaries, errors.

The oracle is used for speed; the pipeline after detection is the same for ``camera``.
"""

import math

import numpy as np
import pytest
from stereo_pair import stereo_pair

from runtime.perception import (
    ObjectSpec,
    OraclePerception,
    PerceptionError,
    PerceptionNoise,
    TrackerConfig,
)

BALL = [ObjectSpec("ball", "red", 0.04)]
VIEWS = stereo_pair()
LEFT = VIEWS["left"]
V = np.array([0.05, 0.1, 0.0])  # m/s
# the truth moves at a constant velocity: these tests check the pipeline with the matching model
CV = TrackerConfig(velocity_time_constant=None)


def _truth(t):
    return LEFT.position + LEFT.rotation @ np.array([0.05, 0.05, 1.5]) + V * t


def _run(perception, duration=3.0, rate=30.0):
    """Camera ticks at ``rate``, control ticks at 200 Hz; returns (t, estimates)."""
    out = []
    frames = 0
    for k in range(round(duration * 200)):
        t = k * 0.005
        if math.floor(t * rate + 1e-9) >= frames:
            perception.observe(t, VIEWS, {"ball": _truth(t)})
            frames += 1
        perception.predict(t)
        out.append((t, perception.estimate("ball")))
    return out


def test_dropped_frames_show_as_nan_pixels_and_are_reproducible():
    noise = PerceptionNoise(drop_rate=0.3, seed=5)
    a = OraclePerception(BALL, noise=noise, tracker=CV)
    b = OraclePerception(BALL, noise=noise, tracker=CV)
    run_a, run_b = _run(a), _run(b)
    s = a.summary()
    assert s["frames"] == 90 and 15 <= s["dropped"] <= 40
    unseen_frames = {e.frame_t for _, e in run_a if not e.detected("left")}
    assert len(unseen_frames) == s["dropped"]
    assert all(
        np.array_equal(x.position, y.position) for (_, x), (_, y) in zip(run_a, run_b, strict=True)
    )
    other = _run(OraclePerception(BALL, noise=PerceptionNoise(drop_rate=0.3, seed=6), tracker=CV))
    lost_a = {e.frame_t for _, e in run_a if not e.seen}
    assert {e.frame_t for _, e in other if not e.seen} != lost_a
    assert max(np.linalg.norm(e.position - _truth(t)) for t, e in run_a if t > 0.3) < 1e-3


def test_latency_delays_the_frame_but_not_the_estimate():
    """With 0.1 s of latency nothing is known for 0.1 s; then each frame arrives 0.1 s late,
    is applied at its capture time and predicted forward: no v·latency lag."""
    latency = 0.1
    run = _run(OraclePerception(BALL, noise=PerceptionNoise(latency=latency), tracker=CV))
    for t, e in run:
        if t < latency - 1e-9:
            assert e.status == "unseen" and math.isnan(e.frame_t)
        elif t > 0.5:
            # frames fall on 5 ms control ticks: 30 or 35 ms apart
            assert t - latency - 0.035 - 1e-9 <= e.frame_t <= t - latency + 1e-9
            assert np.linalg.norm(e.position - _truth(t)) < 0.002  # vs 1.1 cm of lag


def test_pixel_noise_enters_the_measurement_covariance():
    sigma = 1.0
    p = OraclePerception(BALL, noise=PerceptionNoise(pixel_sigma=sigma, seed=1))
    assert p.sigma_px == pytest.approx(math.hypot(OraclePerception.detector_sigma_px, sigma))
    run = _run(p, duration=2.0)
    t, e = run[-1]
    residuals = [
        ex.pixels["left"] - LEFT.project(_truth(ex.frame_t), 0.04)
        for _, ex in run[::7]
        if ex.detected("left")
    ]
    assert np.std(residuals) == pytest.approx(sigma, rel=0.3)
    err = e.position - _truth(t)
    assert err @ np.linalg.solve(e.covariance[:3, :3], err) < 16.3  # χ²₃ 99.9 %


def test_prior_is_used_until_the_first_frame():
    spec = ObjectSpec("ball", "red", 0.04, prior=(1.4, -0.35, 1.0))
    p = OraclePerception([spec], tracker=TrackerConfig(prior_sigma=0.3))
    p.predict(0.0)
    e = p.estimate("ball")
    assert e.status == "prior" and e.valid and not e.seen
    assert e.position == pytest.approx([1.4, -0.35, 1.0])
    p.observe(0.01, VIEWS, {"ball": _truth(0.01)})
    assert p.estimate("ball").status == "tracking"


def test_summary_counts_what_happened():
    p = OraclePerception(BALL, noise=PerceptionNoise(drop_rate=0.2, seed=3))
    _run(p, duration=1.0)
    s = p.summary()
    assert s["kind"] == "oracle" and s["noise"]["drop_rate"] == 0.2
    ball = s["objects"]["ball"]
    assert ball["stereo"]["both"] == s["frames"] - s["dropped"]
    assert ball["track"]["init"] == 1 and ball["track"]["accepted"] == ball["stereo"]["both"] - 1


def test_a_frame_counts_in_the_summary_when_it_is_delivered():
    """Not when it is processed: with a camera worker, a frame still there at the end of a run
    would otherwise count or not depending on the thread's timing."""
    p = OraclePerception(BALL, noise=PerceptionNoise(latency=0.03))
    p.observe(0.0, VIEWS, {"ball": _truth(0.0)})
    p.predict(0.025)
    assert p.summary()["objects"]["ball"]["stereo"]["both"] == 0
    p.predict(0.03)
    assert p.summary()["objects"]["ball"]["stereo"]["both"] == 1


def test_misuse_is_reported_with_the_facts():
    p = OraclePerception(BALL)
    p.observe(1.0, VIEWS, {"ball": _truth(1.0)})
    with pytest.raises(PerceptionError, match=r"time must not go backwards"):
        p.observe(0.5, VIEWS, {"ball": _truth(0.5)})
    with pytest.raises(PerceptionError, match=r"predict\(t = 0.5 s\) is before"):
        p.predict(0.5)
    with pytest.raises(PerceptionError, match=r"unknown object 'cup'; objects: ball"):
        p.estimate("cup")
    with pytest.raises(PerceptionError, match=r"no view for camera\(s\) \['right'\]"):
        p.observe(2.0, [LEFT], {"ball": _truth(2.0)})
    with pytest.raises(PerceptionError, match="duplicate object names"):
        OraclePerception(BALL + BALL)
    with pytest.raises(PerceptionError, match=r"drop_rate=1\.0"):
        PerceptionNoise(drop_rate=1.0)


def _run_deferred(perception, executor, duration=1.5, rate=30.0):
    """As :func:`_run`, the views given as a function run by ``executor`` (None: inline);
    returns (estimates, capture times of the frames whose views were made)."""
    out, made, frames = [], [], 0
    for k in range(round(duration * 200)):
        t = k * 0.005
        if math.floor(t * rate + 1e-9) >= frames:

            def views(t=t):
                made.append(t)
                return VIEWS

            perception.observe(t, views, {"ball": _truth(t)}, executor=executor)
            frames += 1
        perception.predict(t)
        out.append(perception.estimate("ball"))
    return out, made


def test_frames_processed_in_an_executor_give_the_same_estimates_as_inline():
    from concurrent.futures import ThreadPoolExecutor

    noise = PerceptionNoise(pixel_sigma=0.5, drop_rate=0.2, latency=0.03, seed=3)
    inline, made_inline = _run_deferred(OraclePerception(BALL, noise=noise, tracker=CV), None)
    with ThreadPoolExecutor(1) as pool:
        p = OraclePerception(BALL, noise=noise, tracker=CV)
        threaded, made_threaded = _run_deferred(p, pool)
    assert made_inline == made_threaded
    assert p.summary()["dropped"] > 0 and len(made_inline) == 45 - p.summary()["dropped"]
    for a, b in zip(inline, threaded, strict=True):
        assert (a.status, a.frame_t) == (b.status, b.frame_t)
        assert np.array_equal(a.position, b.position, equal_nan=True)
        assert np.array_equal(a.pixels["left"], b.pixels["left"], equal_nan=True)
    assert p.last_delivered() is not None and p.pending() <= 1


def test_a_deferred_frame_is_collected_when_due_and_its_errors_surface_there():
    from concurrent.futures import ThreadPoolExecutor

    p = OraclePerception(BALL, noise=PerceptionNoise(latency=0.03), tracker=CV)

    def broken():
        raise PerceptionError("render failed")

    with ThreadPoolExecutor(1) as pool:
        p.observe(0.0, broken, {"ball": _truth(0.0)}, executor=pool)  # no error yet
        assert p.pending() == 1 and p.last_delivered() is None
        p.predict(0.025)
        with pytest.raises(PerceptionError, match="render failed"):
            p.predict(0.03)


def test_estimates_share_nothing_the_filter_keeps_and_pixels_are_read_only():
    """Writing into an estimate cannot change the next one; its pixels cannot be written."""
    perception = OraclePerception(BALL, tracker=CV)
    perception.observe(0.0, VIEWS, {"ball": _truth(0.0)})
    perception.predict(0.0)
    first = perception.estimate("ball")  # at the capture time: the filter's own state
    kept = (first.position.copy(), first.covariance.copy())
    first.position[:] = 0.0
    first.covariance[:] = 0.0
    again = perception.estimate("ball")
    assert np.array_equal(again.position, kept[0]) and np.array_equal(again.covariance, kept[1])
    px = again.pixels["left"]
    assert np.all(np.isfinite(px)) and not px.flags.writeable
    with pytest.raises(ValueError):
        px[0] = 1.0
    perception.predict(0.005)
    later = perception.estimate("ball")  # a prediction: new arrays, the same frame's pixels
    assert not np.shares_memory(later.position, again.position)
    assert later.pixels["left"] is px


def test_pixels_are_the_estimates_pixels_without_the_estimates():
    """``pixels()`` gives, for every object, the very arrays its estimate's ``pixels`` holds:
    NaN before a frame and after a drop, the detection once delivered."""
    perception = OraclePerception(BALL, noise=PerceptionNoise(drop_rate=0.5, seed=3), tracker=CV)
    assert np.all(np.isnan(perception.pixels()["ball"]["left"]))
    seen_nan = seen_finite = False
    for k in range(12):
        t = k / 30.0
        perception.observe(t, VIEWS, {"ball": _truth(t)})
        pixels = perception.pixels()
        est = perception.estimate("ball")
        assert list(pixels) == ["ball"] and list(pixels["ball"]) == ["left", "right"]
        for cam in ("left", "right"):
            assert pixels["ball"][cam] is est.pixels[cam]
        finite = bool(np.all(np.isfinite(pixels["ball"]["left"])))
        seen_nan, seen_finite = seen_nan or not finite, seen_finite or finite
    assert seen_nan and seen_finite  # both cases were met
