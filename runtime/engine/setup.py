"""Build the runtime objects of a mission: robot, simulation, walking, tasks, solver, perception.

Build separate from run: :func:`build_components` turns a :class:`MissionPlan` and its
:class:`RunOptions` into the objects the engine ticks, checking every name once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from runtime.engine.options import RunOptions
from runtime.engine.plan import MissionPlan, MotionPlan
from runtime.errors import RuntimeFault
from runtime.perception import ObjectSpec as PerceivedObject
from runtime.perception import Perception, PerceptionNoise, make_perception
from runtime.robots.model import RobotModel, load_robot
from runtime.rules.engine import RuleEngine
from runtime.sim import DriftSpec, Simulation, StillSpec, sphere
from runtime.sim.gl import prefetch_backend
from runtime.stack.controller import ControllerConfig, StackController
from runtime.stack.stack import Stack
from runtime.tasks.base import Task, make_task
from runtime.walking.pattern import WalkingPattern
from runtime.walking.reference import LegReferenceProvider
from runtime.walking.registry import leg_reference_provider, plan_from_args
from runtime.walking.standing import Standing

__all__ = ["STAND_PLAN", "Components", "build_components"]

STAND_PLAN = "<stand>"  # the plan the legs follow when no walk task names one

_MOTIONS: dict[str, Callable[[MotionPlan], DriftSpec | StillSpec]] = {
    "drift": lambda m: DriftSpec(m.speed, m.within),
    "still": lambda m: StillSpec(),
}


@dataclass
class Components:
    """What the engine ticks; built once per run."""

    robot: RobotModel
    sim: Simulation
    providers: dict[str, LegReferenceProvider]
    gait_plan: str
    tasks: dict[str, Task]
    controller: StackController
    stack: Stack
    perception: Perception
    rules: RuleEngine
    controlled: tuple[str, ...]
    controlled_q: np.ndarray  # (nc,) indices into q
    joint_range: tuple[np.ndarray, np.ndarray]  # (nc,) position limits of the controlled joints
    effort_limits: np.ndarray  # (nc,) N·m, of the controlled joints (URDF)
    logged_grippers: tuple[str, ...]

    def zmp_reference(self, t: float) -> np.ndarray:
        """The planned ZMP (3,) on the floor at time t, or NaN when the legs only stand."""
        provider = self.providers[self.gait_plan]
        if isinstance(provider, WalkingPattern):
            # at(t).zmp_ref without building the rest of the sample (feet, base): 40 µs a tick
            k, _ = provider._index(t)
            x, y = provider.zmp_ref[k].tolist()
            return np.array([x, y, 0.0])
        return np.full(3, np.nan)


def build_components(plan: MissionPlan, options: RunOptions) -> Components:
    if options.frames or options.video or options.perception == "camera":
        prefetch_backend()  # the GL probe runs while the scene and the walking pattern are built
    robot = load_robot(plan.robot)
    seed = plan.seed if options.seed is None else options.seed
    sim = _simulation(robot, plan, options, seed)
    q0 = sim.q
    providers = {
        name: leg_reference_provider(
            robot, plan_from_args(spec.kind, dict(spec.args)), q0, dt=plan.control_dt
        )
        for name, spec in plan.plans.items()
    }
    gait_plan = plan.walking_plan()
    if gait_plan is None:
        gait_plan = STAND_PLAN
        providers[STAND_PLAN] = Standing(q0[robot.group_q("legs")])
    tasks = {name: make_task(t.kind, robot, **dict(t.args)) for name, t in plan.tasks.items()}
    jl = plan.joint_limits
    config = ControllerConfig(
        solver=options.solver,  # type: ignore[arg-type]
        smooth_rate=plan.smooth_rate,
        joint_limit_gain=jl.gain if jl else 0.0,
        joint_limit_margin=jl.margin if jl else 0.1,
        dt=plan.control_dt,
        qp_solver=options.qp_solver,
        velocity_limits=True,
    )
    controller = StackController(robot, tasks, {n: t.gain for n, t in plan.tasks.items()}, config)
    controlled = robot.profile.joint_groups["controlled"]
    controlled_q = robot.group_q("controlled")
    lo, hi = robot.position_limits
    return Components(
        robot=robot,
        sim=sim,
        providers=providers,
        gait_plan=gait_plan,
        tasks=tasks,
        controller=controller,
        stack=Stack.of(plan.stack),
        perception=_perception(plan, options, seed),
        rules=RuleEngine(plan.rules),
        controlled=controlled,
        controlled_q=controlled_q,
        joint_range=(lo[controlled_q], hi[controlled_q]),
        effort_limits=np.asarray(robot.model.effortLimit)[robot.group_v("controlled")],
        logged_grippers=_grippers_of(plan, robot),
    )


def _simulation(robot: RobotModel, plan: MissionPlan, options: RunOptions, seed: int) -> Simulation:
    objects = [sphere(o.name, o.radius, o.color, o.position) for o in plan.objects]
    motions: dict[str, DriftSpec | StillSpec] = {}
    for name, motion in plan.motions.items():
        try:
            motions[name] = _MOTIONS[motion.kind](motion)
        except KeyError:
            raise RuntimeFault(
                f"object {name!r}: unknown motion {motion.kind!r}; motions: {', '.join(_MOTIONS)}"
            ) from None
    sim = Simulation(
        robot,
        objects,
        motions,
        mode=options.mode,
        seed=seed,
        physics_dt=options.physics_dt,
        control_dt=plan.control_dt,
    )
    sim.reset()
    return sim


def _perception(plan: MissionPlan, options: RunOptions, seed: int) -> Perception:
    objects = [PerceivedObject(o.name, o.color, o.radius, prior=o.position) for o in plan.objects]
    f = options.faults
    latency = options.vision_latency + f.latency  # s, the vision loop's delay and the fault's
    noise = PerceptionNoise(f.pixel_noise, f.drop_rate, latency, seed)
    return make_perception(options.perception, objects, noise=noise, cameras=plan.cameras)


def _grippers_of(plan: MissionPlan, robot: RobotModel) -> tuple[str, ...]:
    """Grippers the mission's tasks use: their frame is where the log shows the objects."""
    grippers = robot.profile.grippers
    used: dict[str, None] = {}
    for task in plan.tasks.values():
        for value in task.args.values():
            if isinstance(value, str) and value in grippers:
                used[value] = None
    return tuple(used)
