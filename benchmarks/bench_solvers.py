"""Cost of one control tick of the paper's stack on Talos, all solvers measured in one run.

    python benchmarks/bench_solvers.py [--configs 6] [--rounds 30] [--batch 20]

The stack is the paper's (Mansard et al. 2007, §III): e_walk (12 rows) > e_chest (2) > e_G (2)
> e_θ (2) > e_vert (3) > e_3D (3), built from the real task Jacobians (support foot fixed) at
half-sitting and at perturbed configurations, the ball 0.9 m ahead of the left camera.

Timed, interleaved round by round so that machine load hits every method alike:

* ``ours: Jacobians``: one ``KinematicState`` (reused ``pin.Data``) + the six tasks' e, J, ė*;
* ``ours: nullspace_solve`` (eq. (1), damped 1e-3) and ``ours: hqp_solve`` (velocity and
  position bounds of the URDF at 200 Hz; the header says at how many configurations they bind)
  on those levels, and
  ``hqp_solve (bounds bind)`` with ±0.2 rad/s bounds so that the QPs actually run (OSQP, and
  DAQP if installed), and with ±10 rad/s (slack: no QP is solved, eq. (1) is returned);
* ``baseline: numpy eq. (1)``: eq. (1) written plainly, n×n projectors and one
  ``np.linalg.pinv`` (SVD) per level (rtol 1e-10: the default tolerance inverts the rounding
  noise of e_3D's two absorbed directions and returns a wrong q̇);
* ``pink`` and ``mink`` (if installed): their ``solve_ik`` on a comparable weighted problem
  (support sole 6 rows, posture, gripper frame 6 rows, camera orientation 3 rows; 38 DoF with the
  free flyer; DAQP), including their own kinematics update.

Prints medians per call and ratios against the baseline (solve only, and whole tick).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from runtime.limits import controlled_limits, velocity_bounds
from runtime.robots.model import RobotModel, load_robot
from runtime.robots.sampling import random_configuration
from runtime.robots.state import KinematicState
from runtime.solvers import available_qp_solvers, hqp_solve, nullspace_solve
from runtime.tasks.paper import PAPER_GAINS, PAPER_STACK, paper_tasks, paper_world

Levels = list[tuple[np.ndarray, np.ndarray]]


def eq1_numpy(levels: Levels) -> np.ndarray:
    """The baseline: eq. (1) with n×n projectors and an SVD pseudo-inverse per level."""
    n = levels[0][0].shape[1]
    qdot, P = np.zeros(n), np.eye(n)
    for J, v in levels:
        Jt = J @ P
        pinv = np.linalg.pinv(Jt, rtol=1e-10)
        qdot = qdot + pinv @ (v - J @ qdot)
        P = P - pinv @ Jt
    return qdot


class PaperStack:
    """Builds the paper's levels at a configuration (what the engine does every tick)."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.tasks = paper_tasks(robot)
        self.data = robot.create_data()

    def levels(self, q: np.ndarray) -> Levels:
        state = KinematicState(self.robot, q, "right", self.data)
        world = paper_world(state)
        out = []
        for name in PAPER_STACK:
            task = self.tasks[name]
            e, J = task.evaluate(state, world)
            out.append((J, task.reference(state, world, PAPER_GAINS[name], e)))
        return out


def pink_solver(robot: RobotModel) -> Callable[[np.ndarray], np.ndarray] | None:
    try:
        import pink
        from pink.tasks import FrameTask, PostureTask
    except ImportError:
        return None
    import pinocchio as pin

    model = robot.model
    data = robot.create_data()
    sole = FrameTask("right_sole", position_cost=100.0, orientation_cost=100.0)
    grip = FrameTask("right_gripper", position_cost=1.0, orientation_cost=0.5)
    cam = FrameTask("left", position_cost=0.0, orientation_cost=1.0)
    posture = PostureTask(cost=1e-2)
    conf0 = pink.Configuration(model, data, robot.q_reference)
    sole.set_target_from_configuration(conf0)
    posture.set_target(robot.q_reference)
    target = conf0.get_transform_frame_to_world("right_gripper").copy()
    target.translation = target.translation + np.array([0.3, 0.0, 0.05])
    grip.set_target(target)
    cam.set_target(
        conf0.get_transform_frame_to_world("left")
        * pin.SE3(pin.utils.rpyToMatrix(0.0, 0.1, 0.1), np.zeros(3))
    )
    tasks = [sole, grip, cam, posture]

    def solve(q: np.ndarray) -> np.ndarray:
        conf = pink.Configuration(model, data, q, copy_data=False)
        return pink.solve_ik(conf, tasks, dt=0.005, solver="daqp", safety_break=False)

    return solve


def mink_solver(robot: RobotModel) -> Callable[[np.ndarray], np.ndarray] | None:
    try:
        import mink
    except ImportError:
        return None
    import mujoco

    from runtime.robots.mujoco_model import JointMap, load_mujoco_spec

    mj = load_mujoco_spec(robot.profile).compile()
    jmap = JointMap.build(mj, list(robot.joints))
    qpos = np.zeros(mj.nq)
    jmap.to_mujoco_qpos(robot.q_reference, qpos)
    conf = mink.Configuration(mj, qpos)
    sole = mink.FrameTask("right_sole_link", "body", position_cost=100.0, orientation_cost=100.0)
    grip = mink.FrameTask(
        "gripper_right_base_link", "body", position_cost=1.0, orientation_cost=0.5
    )
    head = mink.FrameTask("head_2_link", "body", position_cost=0.0, orientation_cost=1.0)
    posture = mink.PostureTask(mj, cost=1e-2)
    sole.set_target_from_configuration(conf)
    posture.set_target_from_configuration(conf)
    grip_target = conf.get_transform_frame_to_world("gripper_right_base_link", "body")
    grip.set_target(mink.SE3.from_translation(np.array([0.3, 0.0, 0.05])) @ grip_target)
    head.set_target(
        conf.get_transform_frame_to_world("head_2_link", "body")
        @ mink.SE3.from_rotation(mink.SO3.from_rpy_radians(0.0, 0.1, 0.1))
    )
    tasks = [sole, grip, head, posture]
    buf = np.zeros(mj.nq)
    del mujoco

    def solve(q: np.ndarray) -> np.ndarray:
        jmap.to_mujoco_qpos(q, buf)
        conf.update(buf)
        return mink.solve_ik(conf, tasks, dt=0.005, solver="daqp")

    return solve


def measure(
    methods: dict[str, Callable[[int], object]], n_cases: int, rounds: int, batch: int
) -> dict[str, float]:
    """Median seconds per call of each method, interleaved round by round."""
    samples: dict[str, list[float]] = {name: [] for name in methods}
    for r in range(rounds):
        for name, fn in methods.items():
            i = r % n_cases
            t0 = time.perf_counter()
            for _ in range(batch):
                fn(i)
            samples[name].append((time.perf_counter() - t0) / batch)
    return {name: statistics.median(s) for name, s in samples.items()}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--configs", type=int, default=6, help="half-sitting + perturbed ones")
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--batch", type=int, default=20)
    args = parser.parse_args()

    robot = load_robot("talos")
    stack = PaperStack(robot)
    qs = [robot.q_reference.copy()] + [
        random_configuration(robot, seed, spread=0.1, tilt=0.05) for seed in range(args.configs - 1)
    ]
    levels = [stack.levels(q) for q in qs]
    limits = controlled_limits(robot)
    idx = robot.group_q("controlled")
    bounds = [velocity_bounds(q[idx], limits, 0.005) for q in qs]
    tight = (np.full(30, -0.2), np.full(30, 0.2))
    slack = (np.full(30, -10.0), np.full(30, 10.0))

    # The same answer from every implementation of eq. (1) (and the QP with slack bounds).
    binding = 0
    for lv, b in zip(levels, bounds, strict=True):
        ref = nullspace_solve(lv)
        assert np.abs(eq1_numpy(lv) - ref).max() < 1e-9
        binding += bool(np.any(ref < b[0]) or np.any(ref > b[1]))
    n = len(qs)
    methods: dict[str, Callable[[int], object]] = {
        "ours: Jacobians (6 tasks)": lambda i: stack.levels(qs[i]),
        "ours: nullspace_solve": lambda i: nullspace_solve(levels[i], 1e-3),
        "ours: hqp_solve (URDF bounds)": lambda i: hqp_solve(levels[i], *bounds[i]),
        "ours: hqp_solve (bounds bind)": lambda i: hqp_solve(levels[i], *tight),
        "ours: hqp_solve (slack ±10 rad/s)": lambda i: hqp_solve(levels[i], *slack),
        "baseline: numpy eq. (1)": lambda i: eq1_numpy(levels[i]),
        "ours: tick = Jacobians + nullspace": lambda i: nullspace_solve(stack.levels(qs[i]), 1e-3),
        "baseline tick = Jacobians + numpy": lambda i: eq1_numpy(stack.levels(qs[i])),
    }
    if "daqp" in available_qp_solvers():
        methods["ours: hqp_solve (bounds bind, daqp)"] = lambda i: hqp_solve(
            levels[i], *tight, solver="daqp"
        )
    peers = {"pink (daqp)": pink_solver(robot), "mink (daqp)": mink_solver(robot)}
    for name, solver in peers.items():
        if solver is None:
            print(f"{name}: not installed (pip install -e '.[bench]')")
            continue
        solver(qs[0])
        methods[name] = lambda i, s=solver: s(qs[i])
    medians = measure(methods, n, args.rounds, args.batch)

    base_solve = medians["baseline: numpy eq. (1)"]
    base_tick = medians["baseline tick = Jacobians + numpy"]
    print(
        f"paper stack on Talos: {len(qs)} configurations ({binding} with URDF bounds binding), "
        f"{args.rounds}×{args.batch} calls per method"
    )
    print(f"{'method':40s} {'median':>10s} {'vs numpy eq.(1)':>16s} {'vs numpy tick':>14s}")
    for name, sec in medians.items():
        print(f"{name:40s} {sec * 1e6:8.1f} µs {base_solve / sec:15.2f}× {base_tick / sec:13.2f}×")


if __name__ == "__main__":
    main()
