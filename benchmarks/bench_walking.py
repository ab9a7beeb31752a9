"""Walking: what the pattern costs and how well it does, measured in one run.

    python benchmarks/bench_walking.py [--length 2.4] [--step 0.2] [--period 0.8] [--mujoco]

Timings are printed with their ratios (the per-tick table lookup against solving the leg IK
online every tick, and the pattern's construction against the plan's duration); the quality
figures are those the walking issue asks for: foot/waist/CoM tracking along the plan, the
multibody ZMP error with and without the second stage, peak joint velocities against the URDF
limits, and the preview's tracking of a smoothed 1 m step against the horizon. ``--mujoco``
also plays the leg references open-loop (walk task alone, upper body at half-sitting) on the
dynamic MuJoCo Talos of :mod:`runtime.sim`, with and without its stabiliser, for the patterns
with and without the second stage.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
import pinocchio as pin

from runtime.robots.model import load_robot
from runtime.walking import WalkingPattern, preview_com, preview_gains, straight
from runtime.walking.plans import SIDES


def _median_us(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return float(np.median(samples) * 1e6)


def _tracking(p: WalkingPattern) -> dict[str, float]:
    robot, data = p.robot, p.robot.create_data()
    out = {"foot_mm": 0.0, "foot_rad": 0.0, "waist_rad": 0.0, "com_mm": 0.0}
    for k in range(p.t.size):
        q = p.q_full(k)
        pin.framesForwardKinematics(robot.model, data, q)
        for s in SIDES:
            M = data.oMf[robot.frame_id(f"{s}_sole")]
            out["foot_mm"] = max(
                out["foot_mm"], float(1e3 * np.linalg.norm(M.translation - p.feet[s].position[k]))
            )
            out["foot_rad"] = max(
                out["foot_rad"],
                float(np.linalg.norm(pin.log3(p.feet[s].rotation[k].T @ M.rotation))),
            )
        R = pin.rpy.rpyToMatrix(0.0, 0.0, p.waist_yaw[k])
        out["waist_rad"] = max(
            out["waist_rad"], float(np.linalg.norm(pin.log3(R.T @ data.oMi[1].rotation)))
        )
        com = pin.centerOfMass(robot.model, data, q)
        out["com_mm"] = max(out["com_mm"], float(1e3 * np.linalg.norm(com - p.com[k])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--length", type=float, default=2.4)
    ap.add_argument("--step", type=float, default=0.2)
    ap.add_argument("--period", type=float, default=0.8)
    ap.add_argument("--mujoco", action="store_true", help="also walk the dynamic simulation")
    args = ap.parse_args()
    robot = load_robot("talos")
    plan = straight(args.length, args.step, args.period)

    print("== preview control (dt 5 ms, z_c 0.814 m, Qe 1, R 1e-6)")
    Gi, Gx, Gd = preview_gains(0.005, 0.814, 1.6)
    print(
        f"Gi {Gi:.2f}  Gx {np.round(Gx, 2).tolist()}  Gd(1..4) {np.round(Gd[:4], 2).tolist()}"
        f"  Gd(320) {Gd[-1]:.4f}"
    )
    t = np.arange(0.0, 9.0, 0.005)
    step = np.clip((t - 3.0) / 0.1, 0.0, 1.0)[:, None]
    for horizon in (0.4, 0.8, 1.2, 1.6):
        com, zmp = preview_com(step, 0.005, 0.814, horizon)
        rms = np.sqrt(np.mean((zmp - step) ** 2))
        print(
            f"1 m smoothed step, horizon {horizon:.1f} s: ZMP rms {1e3 * rms:6.2f} mm, "
            f"final |CoM - ZMP| {1e3 * abs(com[-1, 0] - step[-1, 0]):.4f} mm"
        )

    print(f"\n== pattern: straight({args.length} m, step {args.step} m, period {args.period} s)")
    t0, c0 = time.perf_counter(), time.process_time()
    first = WalkingPattern(robot, plan, second_stage=False)
    t_first, c_first = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    p = WalkingPattern(robot, plan)
    t_both, c_both = time.perf_counter() - t0, time.process_time() - c0
    print(
        f"plan duration {plan.duration:.2f} s, {p.t.size} samples, {plan.n_steps} steps, "
        f"CoM height {p.com_height:.4f} m"
    )
    print(
        f"build: first stage {t_first:.2f} s, with second stage {t_both:.2f} s "
        f"({t_both / plan.duration:.2f} s per s of walk)"
    )
    showcase = (args.length, args.step, args.period) == (2.4, 0.2, 0.8)
    print(
        f"build CPU time{' (the showcase pattern, grasp_while_walking)' if showcase else ''}: "
        f"first stage {c_first:.2f} s, with second stage {c_both:.2f} s "
        f"({1e6 * c_both / (2 * p.t.size):.0f} µs per sample and stage)"
    )
    ticks = np.arange(p.t.size) * p.dt
    i = iter(np.resize(ticks, 20000))
    lookup = _median_us(lambda: p.leg_reference(float(next(i))), 20000)
    k = p.t.size // 2
    target_q, guess = p.q[k], p.q[k - 1]
    from runtime.walking.generator import IKTarget

    tgt = IKTarget(
        {s: pin.SE3(p.feet[s].rotation[k], p.feet[s].position[k]) for s in SIDES},
        p.com[k],
        pin.rpy.rpyToMatrix(0, 0, p.waist_yaw[k]),
        {s: p.feet[s].twist[k] for s in SIDES},
        p.com_velocity[k],
        np.zeros(3),
    )
    online = _median_us(lambda: p.ik.solve(tgt, guess), 2000)
    assert np.allclose(p.ik.solve(tgt, guess)[0], target_q, atol=1e-8)
    print(
        f"leg_reference(t): {lookup:.1f} µs per call; an online warm-started IK solve: "
        f"{online:.1f} µs; ratio {online / lookup:.1f}x; lookup is "
        f"{lookup / 5000 * 100:.3f} % of a 5 ms tick"
    )

    tr = _tracking(p)
    print(
        f"IK along the plan (full model): feet {tr['foot_mm']:.2e} mm / {tr['foot_rad']:.2e} rad,"
        f" waist {tr['waist_rad']:.2e} rad, CoM {tr['com_mm']:.2e} mm from its reference"
    )
    dc = 1e3 * np.abs(p.com[:, :2] - p.com_preview).max()
    print(f"second-stage CoM correction: max {dc:.2f} mm")
    for name, err in (
        ("first stage only", first.zmp_error(False)),
        ("with second stage", p.zmp_error()),
    ):
        print(
            f"multibody ZMP - ZMP reference, {name}: rms {1e3 * err.rms:.2f} mm, "
            f"max {1e3 * err.max:.2f} mm"
        )
    e_model = np.linalg.norm(p.zmp_multibody - p.zmp_model, axis=1)
    print(
        f"multibody ZMP - cart-table ZMP, with second stage: rms "
        f"{1e3 * np.sqrt(np.mean(e_model**2)):.2f} mm"
    )
    peaks = p.peak_joint_velocity()
    limits = dict(zip(p.ik.leg_names, p.ik.velocity_limit, strict=True))
    print("peak joint velocities (rad/s, URDF limit):")
    for name in p.ik.leg_names:
        share = peaks[name] / limits[name]
        print(f"  {name:18s} {peaks[name]:5.2f} / {limits[name]:.2f} ({share:.0%})")
    qdd = np.gradient(p.qdot_legs, p.dt, axis=0)
    foot_speed = max(np.linalg.norm(p.feet[s].twist[:, :3], axis=1).max() for s in SIDES)
    print(
        f"peak joint acceleration {np.abs(qdd).max():.1f} rad/s²; "
        f"swing foot peak speed {foot_speed:.2f} m/s"
    )
    if args.mujoco:
        print("\n== open-loop leg references on the dynamic MuJoCo Talos (runtime.sim)")
        for pattern, stage in ((first, "first stage"), (p, "second stage")):
            for stabilised in (False, True):
                _mujoco(pattern, f"{stage}, stabiliser {'on' if stabilised else 'off'}", stabilised)


def _mujoco(p: WalkingPattern, label: str, stabilised: bool) -> None:
    from runtime.sim.simulation import Simulation

    robot = p.robot
    options: dict[str, Any] = {} if stabilised else {"stabilizer": None}
    sim = Simulation("talos", mode="dynamic", seed=0, **options)
    sim.reset()
    q, v = robot.q_reference.copy(), np.zeros(robot.nv)
    legs_q, legs_v = robot.group_q("legs"), robot.group_v("legs")
    com, fell = [], False
    for k in range(p.t.size + 100):
        ref = p.leg_reference(k * p.dt)
        q[legs_q], v[legs_v] = ref.q, ref.qdot
        sim.step(q, velocities=v, support=ref.support, support_foot=ref.support_foot)
        truth = sim.truth()
        com.append(truth.com[:2])
        if truth.fell:
            fell = True
            break
    kk = np.minimum(np.arange(len(com)), p.t.size - 1)
    e_com = np.linalg.norm(np.array(com) - p.com[kk, :2], axis=1)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, sim.q)
    feet = []
    for s in SIDES:
        planned = [f.pose for f in p.footprints if f.side == s][-1]
        feet.append(
            np.linalg.norm(data.oMf[robot.frame_id(f"{s}_sole")].translation[:2] - planned.xy)
        )
    print(
        f"{label}: fell {fell}; CoM - planned CoM rms {1e3 * np.sqrt(np.mean(e_com**2)):.1f} mm, "
        f"max {1e3 * e_com.max():.1f} mm; final feet {1e3 * max(feet):.1f} mm from the plan"
    )


if __name__ == "__main__":
    main()
