"""Cost of one control tick of the paper's stack on Talos, all solvers measured in one run.

    python benchmarks/bench_solvers.py [--configs 6] [--rounds 30] [--batch 20]

**The paper's stack** (Mansard et al. 2007, §III): e_walk (12 rows) > e_chest (2) > e_G (2)
> e_θ (2) > e_vert (3) > e_3D (3), built from the real task Jacobians (support foot fixed) at
half-sitting and at perturbed configurations, the ball 0.9 m ahead of the left camera.

**The showcase's stack, as ``--solver hqp`` solves it** (``missions/grasp_while_walking.sot``
once e_3D is pushed): e_walk > e_chest > e_G > e_θ > e_3D > e_vert > e_ready (7 rows of the right
arm's posture) > the joint-limit gradient of eq. (26) as a last level (I, −κg), κ = 3 /s, margin
0.1 rad: 8 levels, 61 rows, 30 columns (38 DoF with the free flyer, the support foot fixed), with
the bounds the controller gives the QP (velocity limits and the room to the position limits in
one 5 ms period), at the configurations of the paper's stack with the right arm waiting and
the ball 11 or 23 cm from the gripper (e_3D just pushed): the arm's velocity limits bind.
The header gives on how many joints eq. (1) leaves the bounds and how many bounds are active at
the hierarchy's answer (the showcase with ``--solver hqp``: bounds bind at 19% of its ticks,
1 active at most of them, up to 7).

Timed, interleaved round by round so that machine load hits every method alike:

* ``ours: Jacobians``: one ``KinematicState`` (reused ``pin.Data``) + the six tasks' e, J, ė*;
* ``ours: nullspace_solve`` (eq. (1), damped 1e-3) on the paper's and the showcase's levels;
* ``ours: hqp_solve`` on the showcase's levels with bounds binding, by DAQP (the default) and by
  OSQP, and with slack bounds (±10 rad/s: no QP is solved, eq. (1) is returned);
* ``baseline: numpy eq. (1)``: eq. (1) written plainly, n×n projectors and one
  ``np.linalg.pinv`` (SVD) per level (rtol 1e-10: the default tolerance inverts the rounding
  noise of e_3D's two absorbed directions and returns a wrong q̇), on each stack;
* ``pink`` and ``mink`` (if installed): their ``solve_ik`` on a comparable weighted problem
  (support sole 6 rows, posture, gripper frame 6 rows, camera orientation 3 rows; 38 DoF with the
  free flyer; DAQP), including their own kinematics update.

Prints medians per call and, per round, the speed-up against the numpy eq. (1) baseline on the
same stack (its time over the method's): the median and the range over the rounds.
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
from runtime.solvers import hqp_solve, nullspace_solve
from runtime.tasks.base import make_task
from runtime.tasks.paper import PAPER_GAINS, PAPER_STACK, paper_tasks, paper_world

Levels = list[tuple[np.ndarray, np.ndarray]]
Bounds = tuple[np.ndarray, np.ndarray]

# missions/grasp_while_walking.sot once e_3D is pushed after e_theta
SHOWCASE_STACK = ("e_walk", "e_chest", "e_G", "e_theta", "e_3D", "e_vert", "e_ready")
SHOWCASE_GAINS = {**PAPER_GAINS, "e_theta": 5.0, "e_3D": 8.0, "e_ready": 2.0}
READY = np.radians([0.0, -52.0, 29.0, -92.0, 0.0, 0.0, 0.0])  # the right arm waiting
KAPPA, MARGIN, DT = 3.0, 0.1, 0.005  # avoid joint_limits(margin: 0.1) gain 3 /s; 200 Hz
# the ball from the gripper as e_3D is pushed: the arm's velocity limits bind, as in the showcase
BALLS = (np.array([0.1, 0.0, 0.05]), np.array([0.2, 0.05, 0.1]))  # m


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


class ShowcaseStack(PaperStack):
    """The showcase's levels as the controller gives them to ``hqp_solve``: its seven tasks,
    then the joint-limit gradient (I, −κg) of eq. (26) as a last level; and the bounds."""

    def __init__(self, robot: RobotModel) -> None:
        super().__init__(robot)
        self.tasks["e_ready"] = make_task("posture", robot, group="right_arm", target=READY)
        self.limits = controlled_limits(robot).with_margin(MARGIN)
        self.index = robot.group_q("controlled")

    def case(self, q: np.ndarray, ball: np.ndarray) -> tuple[Levels, Bounds]:
        """Levels and bounds at q, the ball at ``ball`` (m) from the right gripper."""
        state = KinematicState(self.robot, q, "right", self.data)
        world = paper_world(state, state.placement("right_gripper").translation + ball)
        out = []
        for name in SHOWCASE_STACK:
            task = self.tasks[name]
            e, J = task.evaluate(state, world)
            out.append((J, task.reference(state, world, SHOWCASE_GAINS[name], e)))
        g = KAPPA * self.limits.gradient(q[self.index])
        levels = [*out, (np.eye(g.size), -g)]
        return levels, velocity_bounds(q[self.index], self.limits, DT)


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
) -> dict[str, list[float]]:
    """Seconds per call of each method, one sample per round, interleaved round by round."""
    samples: dict[str, list[float]] = {name: [] for name in methods}
    for r in range(rounds):
        for name, fn in methods.items():
            i = r % n_cases
            t0 = time.perf_counter()
            for _ in range(batch):
                fn(i)
            samples[name].append((time.perf_counter() - t0) / batch)
    return samples


def active_bounds(x: np.ndarray, bounds: Bounds) -> int:
    """Bounds x is at (within 1e-9 rad/s)."""
    lo, hi = bounds
    return int(np.sum((np.abs(x - lo) < 1e-9) | (np.abs(x - hi) < 1e-9)))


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
    showcase = ShowcaseStack(robot)
    arm = robot.group_q("right_arm")
    cases = []
    for c, q in enumerate(qs):
        q = q.copy()
        q[arm] = READY
        cases.append(showcase.case(q, BALLS[c % len(BALLS)]))
    slack = (np.full(30, -10.0), np.full(30, 10.0))

    # The same answer from every implementation of eq. (1) (and the QP with slack bounds).
    active, leaving = [], []
    for lv in levels:
        assert np.abs(eq1_numpy(lv) - nullspace_solve(lv)).max() < 1e-9
    for lv, b in cases:
        ref = nullspace_solve(lv)
        assert np.abs(eq1_numpy(lv) - ref).max() < 1e-9
        assert np.abs(hqp_solve(lv, *slack) - ref).max() < 1e-9
        x = hqp_solve(lv, *b)
        assert np.all(x >= b[0]) and np.all(x <= b[1])
        assert np.abs(hqp_solve(lv, *b, solver="osqp") - x).max() < 1e-4
        active.append(active_bounds(x, b))
        leaving.append(int(np.sum((ref < b[0]) | (ref > b[1]))))
    n = len(qs)
    methods: dict[str, Callable[[int], object]] = {
        "ours: Jacobians (6 tasks)": lambda i: stack.levels(qs[i]),
        "ours: nullspace_solve": lambda i: nullspace_solve(levels[i], 1e-3),
        "baseline: numpy eq. (1)": lambda i: eq1_numpy(levels[i]),
        "ours: tick = Jacobians + nullspace": lambda i: nullspace_solve(stack.levels(qs[i]), 1e-3),
        "baseline tick = Jacobians + numpy": lambda i: eq1_numpy(stack.levels(qs[i])),
        "showcase: baseline numpy eq. (1)": lambda i: eq1_numpy(cases[i][0]),
        "showcase: nullspace_solve": lambda i: nullspace_solve(cases[i][0], 1e-3),
        "showcase: hqp_solve (bounds bind, daqp)": lambda i: hqp_solve(
            cases[i][0], *cases[i][1], solver="daqp"
        ),
        "showcase: hqp_solve (bounds bind, osqp)": lambda i: hqp_solve(
            cases[i][0], *cases[i][1], solver="osqp"
        ),
        "showcase: hqp_solve (slack ±10 rad/s)": lambda i: hqp_solve(cases[i][0], *slack),
    }
    peers = {"pink (daqp)": pink_solver(robot), "mink (daqp)": mink_solver(robot)}
    for name, solver in peers.items():
        if solver is None:
            print(f"{name}: not installed (pip install -e '.[bench]')")
            continue
        solver(qs[0])
        methods[name] = lambda i, s=solver: s(qs[i])
    for fn in methods.values():  # load the compiled kernels before timing
        fn(0)
    samples = measure(methods, n, args.rounds, args.batch)

    print(f"paper stack on Talos: {n} configurations, {args.rounds}×{args.batch} calls per method")
    print(
        f"showcase stack (8 levels, 61 rows, 30 columns): eq. (1) leaves the bounds on "
        f"{min(leaving)}–{max(leaving)} joints; active bounds at the QP's answer: "
        f"{', '.join(map(str, active))}"
    )
    print(f"{'method':42s} {'median':>10s}   {'× numpy eq.(1): median (range)':>30s}")
    for name, times in samples.items():
        base = "showcase: baseline numpy eq. (1)" if name.startswith("showcase") else None
        if base is None:
            base = (
                "baseline tick = Jacobians + numpy" if "tick" in name else "baseline: numpy eq. (1)"
            )
        ratios = [b / t for b, t in zip(samples[base], times, strict=True)]
        print(
            f"{name:42s} {statistics.median(times) * 1e6:8.1f} µs   "
            f"{statistics.median(ratios):8.2f}× ({min(ratios):.2f}–{max(ratios):.2f})"
        )


if __name__ == "__main__":
    main()
