"""Cost of the simulated world per simulated second: physics and rendering, measured in one run.

    python benchmarks/bench_sim.py [--seconds 2] [--rounds 3] [--frames 30]

Timed in interleaved rounds (so that machine load hits every item alike), medians reported:

* **physics, dynamic**: ``Simulation.step`` at 200 Hz (5 physics steps of 1 ms each, servo
  references every step, the stabiliser every tick) while the right arm waves; the same without
  the stabiliser; and ``mujoco.mj_step`` alone on the same model (the floor under the Python
  around it);
* **kinematic mode**: ``Simulation.step`` (forward kinematics, base placement, collisions);
* **rendering**: one frame of each robot camera (320×240, collision meshes, no skybox, no
  reflections, no shadows: the robot's style) and of the external camera (640×480, with the
  skybox); as ratios, the robot camera with the visual meshes (159k triangles instead of 26k)
  or with the skybox, and the external camera with the visual meshes. (Lights cast no shadows
  and the floor reflects nothing, so those switches would cost nothing here.)

The summary converts them to seconds of wall time per simulated second with both robot cameras
at 30 Hz and the external camera at 30 Hz (video rate), and the resulting real-time factor.

    python benchmarks/bench_sim.py --balance

measures instead what the servos and the stabiliser achieve, with and without the stabiliser:
standing 10 s in half-sitting (base drift), the right arm waving through 80 % of its range
(period 4 s and 3 s, 8 s each: falls, smallest ZMP margin inside the support rectangle), and a
``straight`` walk of 10 steps of 0.2 m with the leg references alone (landing errors 0.1 s after
each touch-down, largest CoM error against the pattern).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import mujoco
import numpy as np

from runtime.robots.model import load_robot
from runtime.sim import DEFAULT_STABILIZER, Simulation, sphere
from runtime.sim.gl import select_backend
from runtime.sim.render import RenderStyle

CAMERA_RATE = 30.0  # Hz, both robot cameras
VIDEO_RATE = 30.0  # Hz, external camera


def waving_targets(sim: Simulation, ticks: int, period: float = 4.0) -> list[np.ndarray]:
    """References (30,) of the right arm waving through 80 % of its range (``period`` s)."""
    r = sim.robot
    q0 = r.q_reference[sim.controlled_q]
    lo, hi = r.position_limits
    arm = [sim.controlled.index(j) for j in r.profile.joint_groups["right_arm"]]
    idx = sim.controlled_q[arm]
    mid, amp = (lo[idx] + hi[idx]) / 2, 0.4 * (hi[idx] - lo[idx])
    out = []
    for k in range(ticks):
        t = (k + 1) * sim.control_dt
        q = q0.copy()
        q[arm] = q0[arm] + min(1.0, t) * (
            mid + amp * np.sin(2 * np.pi * t / period + np.arange(7)) - q0[arm]
        )
        out.append(q)
    return out


def time_steps(sim: Simulation, targets: list[np.ndarray]) -> float:
    """Wall seconds per simulated second of ``sim.step`` over ``targets``."""
    sim.reset()
    t0 = time.perf_counter()
    for q in targets:
        sim.step(q)
    return (time.perf_counter() - t0) / (len(targets) * sim.control_dt)


def time_mj_step(sim: Simulation, seconds: float) -> float:
    """Wall seconds per simulated second of bare ``mj_step`` (servos holding their last command)."""
    sim.reset()
    m, d = sim.world.model, sim.world.data
    n = round(seconds / m.opt.timestep)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return (time.perf_counter() - t0) / seconds


def time_frames(render: Callable[[], np.ndarray], frames: int) -> float:
    render()  # warm-up: buffers, textures
    t0 = time.perf_counter()
    for _ in range(frames):
        render()
    return (time.perf_counter() - t0) / frames


def support_margin(sim: Simulation, point: np.ndarray) -> float:
    """Distance (m) of ``point`` inside the rectangle bounding both soles (< 0: outside)."""
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for foot in sim.robot.profile.feet.values():
        c = sim.world.frame_pose(foot.frame).translation[:2]
        lo, hi = (
            np.minimum(lo, c - np.array(foot.size) / 2),
            np.maximum(hi, c + np.array(foot.size) / 2),
        )
    return float(min((point - lo).min(), (hi - point).min()))


def balance_report() -> None:
    robot = load_robot("talos")
    variants = {"stabiliser": DEFAULT_STABILIZER, "no stabiliser": None}
    print("standing 10 s in half-sitting (base displacement, mm):")
    for label, gains in variants.items():
        sim = Simulation(robot, stabilizer=gains)
        sim.reset()
        q = robot.q_reference[sim.controlled_q]
        start = sim.base_pose.translation.copy()
        for k in range(2000):
            sim.step(q)
            if k == 199:
                settled = sim.base_pose.translation.copy()
        end = sim.base_pose.translation
        print(
            f"  {label:14s} 0-10 s {1000 * np.linalg.norm(end - start):6.2f}   "
            f"1-10 s {1000 * np.linalg.norm(end - settled):6.3f}   "
            f"loads L/R {sim.foot_contacts()['left'].normal:.0f}/"
            f"{sim.foot_contacts()['right'].normal:.0f} N"
        )
    print("right arm waving through 80 % of its range for 8 s:")
    for period in (4.0, 3.0):
        for label, gains in variants.items():
            sim = Simulation(robot, stabilizer=gains)
            sim.reset()
            margin, fell = np.inf, None
            for q in waving_targets(sim, 1600, period):
                sim.step(q)
                margin = min(margin, support_margin(sim, sim.zmp()[:2]))
                if sim.fell():
                    fell = sim.t
                    break
            status = f"fell at {fell:.2f} s" if fell else "stands"
            print(
                f"  period {period:g} s, {label:14s} {status:16s} "
                f"ZMP margin {1000 * margin:6.1f} mm"
            )
    from runtime.walking import WalkingPattern, straight  # Pinocchio-backed: loaded lazily

    pattern = WalkingPattern(robot, straight(length=2.0, step=0.2, period=0.8))
    print(
        f"straight walk, {len(pattern.steps)} footprints (10 steps of 0.2 m and the closing one):"
    )
    for label, gains in variants.items():
        sim = Simulation(robot, stabilizer=gains)
        sim.reset()
        q = robot.q_reference[sim.controlled_q].copy()
        qdot = np.zeros_like(q)
        legs = [sim.controlled.index(j) for j in robot.profile.joint_groups["legs"]]
        checks = sorted((st.t_land + 0.1, i) for i, st in enumerate(pattern.steps))
        landing, com_error, fell = [], 0.0, None
        while sim.t < pattern.duration - 1e-9 and fell is None:
            ref = pattern.leg_reference(sim.t + sim.control_dt)
            q[legs], qdot[legs] = ref.q, ref.qdot
            sim.step(q, velocities=qdot, support=ref.support, support_foot=ref.support_foot)
            com_error = max(
                com_error, float(np.linalg.norm((sim.com() - pattern.at(sim.t).com)[:2]))
            )
            while checks and sim.t >= checks[0][0] - 1e-9:
                st = pattern.steps[checks.pop(0)[1]]
                p = sim.world.frame_pose(robot.profile.feet[st.side].frame).translation
                landing.append(float(np.hypot(p[0] - st.pose.x, p[1] - st.pose.y)))
            fell = sim.t if sim.fell() else None
        errors = np.array(landing) * 1000
        status = f"fell at {fell:.2f} s" if fell else "walks"
        print(
            f"  {label:14s} {status:16s} landing error max {errors.max():5.1f} mm, "
            f"mean {errors.mean():5.1f} mm; CoM error max {1000 * com_error:5.1f} mm"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=30, help="frames per camera per round")
    parser.add_argument("--balance", action="store_true", help="balance quality, not cost")
    args = parser.parse_args()
    if args.balance:
        balance_report()
        return

    robot = load_robot("talos")
    ball = [sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))]
    dynamic = Simulation(robot, objects=ball, mode="dynamic")
    bare = Simulation(robot, objects=ball, mode="dynamic", stabilizer=None)
    kinematic = Simulation(robot, objects=ball, mode="kinematic")
    ticks = round(args.seconds / dynamic.control_dt)
    targets = waving_targets(dynamic, ticks)
    scene = dynamic  # renders from a standing robot with an arm half-way up
    scene.reset()
    for q in targets[: ticks // 2]:
        scene.step(q)

    def frames(style: RenderStyle | None) -> float:
        return time_frames(lambda: scene.render("left", style), args.frames)

    items: dict[str, Callable[[], float]] = {
        "physics: Simulation.step, stabiliser": lambda: time_steps(dynamic, targets),
        "physics: Simulation.step, no stabiliser": lambda: time_steps(bare, targets),
        "physics: mj_step alone": lambda: time_mj_step(bare, args.seconds),
        "kinematic: Simulation.step": lambda: time_steps(kinematic, targets),
        "render: robot camera 320x240": lambda: frames(None),
        "render: external 640x480": lambda: time_frames(scene.render_external, args.frames),
        "render: robot camera, visual meshes": lambda: frames(RenderStyle(detailed=True)),
        "render: robot camera, with skybox": lambda: frames(RenderStyle(skybox=True)),
        "render: external, visual meshes": lambda: time_frames(
            lambda: scene.render_external(RenderStyle(skybox=True, detailed=True)), args.frames
        ),
    }
    results: dict[str, list[float]] = {k: [] for k in items}
    for _ in range(args.rounds):
        for name, run in items.items():
            results[name].append(run())
    med = {k: statistics.median(v) for k, v in results.items()}

    print(
        f"MuJoCo {mujoco.__version__}, backend {select_backend()}, "
        f"{args.rounds} rounds of {args.seconds:g} simulated s / {args.frames} frames (medians)"
    )
    print(f"\n{'physics (wall s per simulated s)':46s} {'s/s':>8s} {'ratio':>8s}")
    base = med["physics: mj_step alone"]
    for name in (k for k in med if k.startswith(("physics", "kinematic"))):
        print(f"  {name:44s} {med[name]:8.3f} {med[name] / base:8.2f}x")
    print(f"\n{'rendering (ms per frame)':46s} {'ms':>8s} {'ratio':>8s}")
    frame = med["render: robot camera 320x240"]
    for name in (k for k in med if k.startswith("render")):
        print(f"  {name:44s} {1000 * med[name]:8.2f} {med[name] / frame:8.2f}x")
    cameras = 2 * CAMERA_RATE * frame
    video = VIDEO_RATE * med["render: external 640x480"]
    physics = med["physics: Simulation.step, stabiliser"]
    total = physics + cameras + video
    print("\nper simulated second (wall s):")
    print(f"  physics (dynamic, stabiliser)                {physics:8.3f}")
    print(f"  both robot cameras at {CAMERA_RATE:g} Hz                  {cameras:8.3f}")
    print(f"  external camera at {VIDEO_RATE:g} Hz                     {video:8.3f}")
    print(
        f"  total                                        {total:8.3f}"
        f"   real-time factor {1.0 / total:.2f}"
    )
    print(
        f"  without the video                            {physics + cameras:8.3f}"
        f"   real-time factor {1.0 / (physics + cameras):.2f}"
    )
    for s in (dynamic, bare, kinematic):
        s.close_renderer()


if __name__ == "__main__":
    main()
