"""Cost of perception per camera frame and per control tick, measured in one run.

    MUJOCO_GL=egl python benchmarks/bench_perception.py [--frames 150] [--accuracy]

A red 4 cm ball 1.2–2 m in front of the Talos stereo pair (320×240) in a small MuJoCo scene (the
perception tests' scene: floor, light, ball; no robot). Reports the median wall time of each
stage and, as ratios measured in this run, perception against rendering the stereo pair and the
control tick's prediction against the 5 ms budget of a 200 Hz loop. ``--accuracy`` also runs the
tests' walking scenarios (head walking at 0.2 m/s with sway, ball drifting 1.3–1.9 m ahead) and
prints the tracking errors under each noise setting.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "runtime" / "perception"))

import numpy as np
from perception_scene import Ball, StereoScene, look_rotation, simulate

from runtime.perception import (
    ObjectSpec,
    PerceptionNoise,
    SegmentationConfig,
    make_perception,
    segment,
    to_hsv,
    triangulate,
)
from runtime.perception.track import Measurement, ObjectTrack


def median_us(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time of ``fn`` in microseconds over ``repeat`` calls (after one warm-up)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times)


def accuracy() -> None:
    """Tracking error of each perception under the tests' walking scenarios."""
    scene = StereoScene([Ball("ball", "red", 0.04, (1.9, -0.35, 0.95))], occluder=True)
    start = np.array([1.9, -0.35, 0.95])
    cases = [
        ("clean", PerceptionNoise(), {}),
        ("20% drops + 0.1 s latency", PerceptionNoise(drop_rate=0.2, latency=0.1, seed=4), {}),
        (
            "2 px + 20% drops + 0.1 s latency",
            PerceptionNoise(pixel_sigma=2.0, drop_rate=0.2, latency=0.1, seed=11),
            {},
        ),
        ("0.5 s occlusion at 1.0 s", PerceptionNoise(), {"occlude": (1.0, 1.5)}),
        ("looks away 0.8-2.2 s", PerceptionNoise(), {"look_away": (0.8, 2.2)}),
    ]
    print("tracking error, 4 s walk, after 0.5 s (cm): median / p95 / bearing median")
    for kind in ("camera", "oracle"):
        for label, noise, extra in cases:
            p = make_perception(kind, [ObjectSpec("ball", "red", 0.04)], noise=noise)
            tr = simulate(scene, p, 4.0, start, **extra)
            late = tr.t > 0.5
            e = tr.error()[late]
            bearing = np.linalg.norm((tr.estimate_cam - tr.truth_cam)[late, :2], axis=1)
            print(
                f"  {kind:<7}{label:<36}{100 * np.median(e):7.2f}{100 * np.percentile(e, 95):7.2f}"
                f"{100 * np.median(bearing):7.2f}"
            )
    scene.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=150, help="camera frames to time")
    parser.add_argument("--accuracy", action="store_true", help="also print tracking errors")
    args = parser.parse_args()
    n = args.frames

    scene = StereoScene([Ball("ball", "red", 0.04, (1.6, -0.2, 0.9))])
    scene.set_head(np.array([0.0, 0.0, 1.35]), look_rotation(np.array([1.0, -0.15, -0.3])))
    views = scene.render()
    left, right = views["left"], views["right"]
    objects = [ObjectSpec("ball", "red", 0.04)]
    cfg = SegmentationConfig()
    truth = {"ball": scene.ball_position("ball")}

    render_pair = median_us(scene.render, max(20, n // 5))
    hsv = median_us(lambda: to_hsv(left.image), n)
    image = to_hsv(left.image)
    seg = median_us(lambda: segment(image, 0.0, cfg), n)
    dets = [segment(to_hsv(v.image), 0.0, cfg) for v in (left, right)]
    pixels = [d.pixel for d in dets]
    tri = median_us(lambda: triangulate([left, right], pixels, 0.04, 0.12), n)
    point = triangulate([left, right], pixels, 0.04, 0.12)

    track = ObjectTrack()
    clock = iter(np.arange(1, 10**6) / 30.0)

    def update() -> None:
        t = next(clock)
        track.deliver(Measurement(t, point.position, point.covariance), t)

    upd = median_us(update, n)

    frame_times: dict[str, float] = {}
    tick_times: dict[str, float] = {}
    for kind in ("camera", "oracle"):
        p = make_perception(kind, objects)
        ticks = iter(np.arange(0, 10**6) * 0.005)
        frames = iter(np.arange(0, 10**6) * (1 / 30))

        def observe(p=p, frames=frames) -> None:
            p.observe(next(frames), views, truth)

        frame_times[kind] = median_us(observe, n)
        p2 = make_perception(kind, objects)
        p2.observe(0.0, views, truth)

        def tick(p=p2, ticks=ticks) -> None:
            p.predict(next(ticks))
            p.estimate("ball")

        tick_times[kind] = median_us(tick, 5 * n)
    scene.close()

    print(f"perception per stage (median of {n} calls, µs)")
    rows = [
        ("render the stereo pair (reference)", render_pair),
        ("RGB -> HSV, one 320x240 image", hsv),
        ("segment one object in one image", seg),
        ("triangulate one object (DLT + 3 Gauss-Newton)", tri),
        ("track update (gate + Kalman update)", upd),
        ("camera observe(): 2 images, 1 object, all stages", frame_times["camera"]),
        ("oracle observe(): 2 projections, 1 object", frame_times["oracle"]),
        ("control tick: predict() + estimate(), camera", tick_times["camera"]),
        ("control tick: predict() + estimate(), oracle", tick_times["oracle"]),
    ]
    for label, us in rows:
        print(f"  {label:<52} {us:9.1f}")
    per_second = 30 * frame_times["camera"] + 200 * tick_times["camera"]
    print("ratios (this run)")
    print(
        f"  camera observe / render of the pair        {frame_times['camera'] / render_pair:6.3f}"
    )
    print(
        f"  camera observe / oracle observe            "
        f"{frame_times['camera'] / frame_times['oracle']:6.2f}"
    )
    print(f"  control tick / 5 ms budget (200 Hz)        {tick_times['camera'] / 5000:6.4f}")
    print(
        f"  perception per simulated second (30 frames + 200 ticks): {per_second / 1e3:.1f} ms"
        f" = {per_second / 1e6:.4f} of real time (rendering excluded:"
        f" {30 * render_pair / 1e3:.0f} ms)"
    )
    if args.accuracy:
        accuracy()


if __name__ == "__main__":
    main()
