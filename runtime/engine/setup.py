"""Build the runtime objects of a mission: robot, simulation, walking, tasks, solver, perception.

Build separate from run: :func:`build_components` turns a :class:`MissionPlan` and its
:class:`RunOptions` into the objects the engine ticks, checking every name once. What it refuses
that depends on the mission alone is also a function here that the language's compiler calls
before a run: :func:`physics_steps` (the control rate against the physics step) and
:func:`initial_posture` with :func:`walking_provider` (each plan's walking pattern, built from
the posture the run starts in, and for a plan a rule pushes, from :func:`chain_posture` too;
the run then reuses them).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from runtime.balance import Stabilizer, stabilizer_gains
from runtime.engine.backend import Backend
from runtime.engine.gait import AtPush, Gait
from runtime.engine.plan import MissionPlan, MotionPlan, WalkPlanSpec
from runtime.engine.recording import RecordingBackend, RecordingPort, RecordingWriter
from runtime.engine.replay import RecordedTruth, ReplayBackend, ReplayPort
from runtime.engine.truth import SimTruth, Truth
from runtime.engine.view import external_view
from runtime.errors import RuntimeFault
from runtime.estimation import BaseEstimator, GraspDetector
from runtime.estimation.base import GRAVITY
from runtime.perception import ObjectSpec as PerceivedObject
from runtime.perception import Perception, PerceptionNoise, make_perception
from runtime.port.protocol import RobotPort
from runtime.robots.model import RobotModel, load_robot
from runtime.robots.profile import load_profile
from runtime.rules.engine import RuleEngine
from runtime.run_options import RunOptions
from runtime.sim import DriftSpec, SceneConfig, Simulation, StillSpec, sphere
from runtime.sim.camera_worker import CameraWorker
from runtime.sim.gl import prefetch_backend
from runtime.sim.port import SimulationPort
from runtime.sim.sensor_noise import SensorNoise
from runtime.stack.controller import ControllerConfig, StackController
from runtime.stack.stack import Stack
from runtime.tasks.base import Task, make_task
from runtime.walking.generator import level_stance
from runtime.walking.ik import LegIK
from runtime.walking.reference import LegReferenceProvider
from runtime.walking.registry import StandPlan, leg_reference_provider, plan_from_args

__all__ = [
    "RATE_TOLERANCE",
    "Components",
    "RateError",
    "build_components",
    "chain_posture",
    "chained_plans",
    "deferred_plans",
    "initial_posture",
    "physics_steps",
    "walking_provider",
]

# Largest mismatch between a control period and its whole number of physics steps, relative to
# the period: the simulation's clock then drifts from the controller's by at most that much
# (0.1 ms in a 120 s run), and `control 333.3333 Hz` (3.0000003 ms) is 3 steps of 1 ms.
RATE_TOLERANCE = 1e-6


class RateError(RuntimeFault):
    """A control rate the simulation cannot keep with its physics step (:func:`physics_steps`)."""


def physics_steps(control_hz: float, physics_dt: float) -> int:
    """The number n ≥ 1 of physics steps of ``physics_dt`` (s) in one control period
    1/``control_hz`` (s), or :class:`RateError`.

    The dynamic simulation advances a whole number of physics steps per control tick; a period
    that is not one would make its clock run apart from the controller's (at 300 Hz with 1 ms
    steps it advances 3 ms per 3.33 ms tick: 10 % slow), and a period shorter than one step
    cannot be simulated at all. So the control rate is 1/(n·physics_dt): 1000, 500, 333.3, 250,
    200 Hz... with 1 ms steps."""
    top = 1.0 / physics_dt
    if not (math.isfinite(control_hz) and control_hz > 0.0):
        raise RateError(f"the control rate must be a positive number of Hz, got {control_hz!r}")
    dt = 1.0 / control_hz
    n = round(dt / physics_dt)
    if n >= 1 and abs(n * physics_dt - dt) <= RATE_TOLERANCE * dt:
        return n
    if n < 1 or control_hz > top:
        raise RateError(
            f"the control rate {control_hz:g} Hz is above the physics rate {top:g} Hz: a control "
            f"period ({dt * 1e3:.4g} ms) is at least one physics step ({physics_dt * 1e3:g} ms); "
            f"use at most {top:g} Hz"
        )
    below, above = math.floor(dt / physics_dt), math.ceil(dt / physics_dt)
    drift = abs(n * physics_dt - dt) / dt
    raise RateError(
        f"the control rate {control_hz:g} Hz has a period of {dt * 1e3:.6g} ms, not a whole "
        f"number of physics steps ({physics_dt * 1e3:g} ms): the simulation would advance "
        f"{n * physics_dt * 1e3:g} ms per tick and its clock would drift {100 * drift:.3g} % "
        f"from the controller's; the nearest rates that work are {top / above:.6g} Hz and "
        f"{top / below:.6g} Hz ({top:g} Hz divided by a whole number)"
    )


def initial_posture(robot: RobotModel) -> np.ndarray:
    """The configuration (nq,) a run starts in: the profile's reference posture, standing on the
    floor (the base lowered until the lowest sole is at z = 0), as
    :meth:`runtime.sim.Simulation.reset` places it (a test keeps the two equal to the bit: the
    compiler's walking patterns are then the run's)."""
    q0 = np.array(robot.q_reference, dtype=float)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q0)
    lowest = min(
        data.oMf[robot.frame_id(f.frame)].translation[2] for f in robot.profile.feet.values()
    )
    q0[2] -= lowest
    return q0


def chain_posture(robot: RobotModel, q0: np.ndarray) -> np.ndarray:
    """The configuration (nq,) a plan pushed after another starts from, on the feet of ``q0``
    (nq,): every plan ends with the soles flat and the CoM at rest over them
    (:func:`~runtime.walking.generator.level_stance`), which the initial posture is not quite
    (its soles roll by 1.7 mrad). A run places the pattern built from it where the robot stands
    (:mod:`runtime.engine.gait`)."""
    return level_stance(LegIK(robot, q0), q0)


def chained_plans(plan: MissionPlan) -> frozenset[str]:
    """The plans whose pattern is also built from :func:`chain_posture`: those a rule pushes,
    but for ``stand`` and a plan given in the world (``to``), which a push builds where it is."""
    out = set()
    width = _step_width(plan)
    for name in plan.pushed_walks():
        spec = plan.plans[name]
        walk = plan_from_args(spec.kind, dict(spec.args), width)
        if not isinstance(walk, StandPlan) and not walk.anchored:
            out.add(name)
    return frozenset(out)


def deferred_plans(plan: MissionPlan) -> frozenset[str]:
    """The plans given in the world (``to``) that the run does not walk from its start: their
    route depends on where a push finds the robot, so they are built then, not before the run
    (from the initial posture their goal may even be where the robot stands: nothing to walk)."""
    out = set()
    width = _step_width(plan)
    for name, spec in plan.plans.items():
        if name in plan.initial_walks():
            continue
        walk = plan_from_args(spec.kind, dict(spec.args), width)
        if not isinstance(walk, StandPlan) and walk.anchored:
            out.add(name)
    return frozenset(out)


def walking_provider(
    robot: RobotModel, spec: WalkPlanSpec, q0: np.ndarray, control_dt: float, *, cache: bool = True
) -> LegReferenceProvider:
    """What ``walk`` of the plan ``spec`` follows in a run starting at ``q0`` (nq,): the walking
    pattern sampled at the control period ``control_dt`` (s), built once (kept by
    :func:`~runtime.walking.leg_reference_provider`'s cache for the run that follows a check,
    unless ``cache`` is false: a pattern built in a run, from where a push finds the robot).
    Raises the walking errors: a bad or too long plan, a step the legs cannot make."""
    walk = plan_from_args(spec.kind, dict(spec.args), robot.profile.walking.step_width)
    return leg_reference_provider(robot, walk, q0, cache=cache, dt=control_dt)


def _step_width(plan: MissionPlan) -> float:
    """The stance width (m) of the mission's robot (its profile's ``walking.step_width``)."""
    return load_profile(plan.robot).walking.step_width


_MOTIONS: dict[str, Callable[[MotionPlan], DriftSpec | StillSpec]] = {
    "drift": lambda m: DriftSpec(m.speed, m.within),
    "still": lambda m: StillSpec(),
}


@dataclass
class Components:
    """What the engine ticks; built once per run. The controller's side reaches the robot only
    through ``port`` (its sensors and commands). ``backend`` is the world behind it, which the
    oracle, the occlusion fault and the judge (a fall) read (:mod:`runtime.engine.backend`),
    ``truth`` what the log keeps beside the estimates (:mod:`runtime.engine.truth`), both
    never read for control. ``sim`` is the simulation when the run has one (it renders the
    video and the key frames and takes the pushes); a replay has none. ``recording`` collects
    the run's stream when it is recorded (:mod:`runtime.engine.recording`)."""

    robot: RobotModel
    sim: Simulation | None
    port: RobotPort
    backend: Backend
    truth: Truth
    recording: RecordingWriter | None
    cameras: CameraWorker | None  # renders the port's images and runs the vision beside the loop
    estimator: BaseEstimator
    grasps: GraspDetector
    stabilizer: Stabilizer | None  # balance on the estimate (dynamic mode: physics to balance)
    providers: dict[str, LegReferenceProvider]
    chained: dict[str, LegReferenceProvider]  # the pushed plans' patterns from chain_posture
    gait: Gait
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
        return self.gait.zmp_reference(t)


def build_components(
    plan: MissionPlan, options: RunOptions, record_dir: Path | None = None
) -> Components:
    """The run's parts; ``record_dir``: the folder to record its stream in (``recording/``,
    with ``options.record``)."""
    renders = options.frames or options.video or options.perception == "camera"
    if renders and options.replay is None:  # a replay renders nothing: its images are recorded
        prefetch_backend()  # the GL probe runs while the scene and the walking pattern are built
    physics_steps(plan.control_hz, options.physics_dt)
    robot = load_robot(plan.robot)
    seed = plan.seed if options.seed is None else options.seed
    q0 = initial_posture(robot)  # where the run starts: the world frame (sim.reset's pose)
    providers: dict[str, LegReferenceProvider] = {
        name: AtPush(name)
        if name in deferred_plans(plan)
        else walking_provider(robot, spec, q0, plan.control_dt)
        for name, spec in plan.plans.items()
    }
    q_chain = chain_posture(robot, q0)
    chained = {
        name: walking_provider(robot, plan.plans[name], q_chain, plan.control_dt)
        for name in chained_plans(plan)
    }
    walks = {name: str(t.args["plan"]) for name, t in plan.tasks.items() if t.kind == "walk"}

    def build(name: str, q: np.ndarray) -> LegReferenceProvider:
        return walking_provider(robot, plan.plans[name], q, plan.control_dt, cache=False)

    soles = {side: foot.frame for side, foot in robot.profile.feet.items()}
    legs0 = q0[robot.group_q("legs")]
    gait = Gait(providers, walks, plan.stack, legs0, build, soles, chained)
    tasks = {name: make_task(t.kind, robot, **dict(t.args)) for name, t in plan.tasks.items()}
    jl = plan.joint_limits
    config = ControllerConfig(
        solver=options.solver,  # type: ignore[arg-type]
        smooth_rate=plan.smooth_rate,
        joint_limit_gain=jl.gain if jl else 0.0,
        joint_limit_margin=jl.margin if jl else 0.1,
        dt=plan.control_dt,
        qp_solver=options.qp_solver,
        joint_bounds=True,
    )
    controller = StackController(robot, tasks, {n: t.gain for n, t in plan.tasks.items()}, config)
    controlled = robot.profile.joint_groups["controlled"]
    controlled_q = robot.group_q("controlled")
    lo, hi = robot.position_limits
    stabilizer = None
    if options.mode == "dynamic":  # a kinematic world balances by construction
        stabilizer = Stabilizer(robot, stabilizer_gains(robot.profile), plan.control_dt)
        stabilizer.reset(q0)
    perception = _perception(plan, options, seed)
    parts = _backend(robot, plan, options, seed, q0, record_dir, perception.needs_images)
    return Components(
        robot=robot,
        sim=parts.sim,
        port=parts.port,
        backend=parts.backend,
        truth=parts.truth,
        recording=parts.recording,
        cameras=parts.cameras,
        estimator=BaseEstimator(robot, q0),
        grasps=GraspDetector(
            robot.profile.grippers, [o.name for o in plan.objects], _hand_weights(robot)
        ),
        stabilizer=stabilizer,
        providers=providers,
        chained=chained,
        gait=gait,
        tasks=tasks,
        controller=controller,
        stack=Stack.of(plan.initial_stack),
        perception=perception,
        rules=RuleEngine(plan.rules),
        controlled=controlled,
        controlled_q=controlled_q,
        joint_range=(lo[controlled_q], hi[controlled_q]),
        effort_limits=np.asarray(robot.model.effortLimit)[robot.group_v("controlled")],
        logged_grippers=_grippers_of(plan, robot),
    )


class _Backend(NamedTuple):
    sim: Simulation | None
    port: RobotPort
    backend: Backend
    truth: Truth
    recording: RecordingWriter | None
    cameras: CameraWorker | None


def _backend(
    robot: RobotModel,
    plan: MissionPlan,
    options: RunOptions,
    seed: int,
    q0: np.ndarray,
    record_dir: Path | None,
    images: bool,
) -> _Backend:
    """The simulation (None for a replay), the robot port, the backend behind it, the log's
    truth, the writer of the run's stream if it is recorded, and the worker that renders the
    cameras' ``images`` if they are needed (with ``options.vision_thread``)."""
    objects = [o.name for o in plan.objects]
    if options.replay is not None:
        replay = ReplayPort(options.replay)
        backend = ReplayBackend(options.replay, replay)
        return _Backend(None, replay, backend, RecordedTruth(options.replay, objects), None, None)
    sim = _simulation(robot, plan, options, seed, q0)
    cameras = CameraWorker(sim) if options.vision_thread and images else None
    port: RobotPort = SimulationPort(sim, _sensor_noise(robot, options, plan, seed), cameras)
    truth = SimTruth(sim, objects, plan.cameras)
    if not options.record:
        return _Backend(sim, port, sim, truth, None, cameras)
    if record_dir is None:
        raise RuntimeFault("a recorded run needs the folder to record in")
    feet, grippers = tuple(robot.profile.feet), tuple(robot.profile.grippers)
    writer = RecordingWriter(record_dir, feet, grippers)
    recording = RecordingPort(port, writer)
    return _Backend(sim, recording, RecordingBackend(sim, writer), truth, writer, cameras)


def _simulation(
    robot: RobotModel, plan: MissionPlan, options: RunOptions, seed: int, q0: np.ndarray
) -> Simulation:
    """The simulated world of a run starting at ``q0`` (nq,), its video watching the acting
    hand's side (:mod:`runtime.engine.view`)."""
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
        scene=SceneConfig(external=external_view(plan, robot, q0)),
        stabilizer=None,  # the engine balances on its estimate (Components.stabilizer)
    )
    sim.reset()
    return sim


def _sensor_noise(
    robot: RobotModel, options: RunOptions, plan: MissionPlan, seed: int
) -> SensorNoise | None:
    """The sensors' noise of the run's faults (``imu_noise``, ``encoder_noise``), if any."""
    f = options.faults
    sensors = robot.profile.sensors
    if sensors is None or not (f.imu_noise > 0.0 or f.encoder_noise > 0.0):
        return None
    return SensorNoise(
        sensors.imu_noise, f.imu_noise, f.encoder_noise, options.physics_dt, plan.control_dt, seed
    )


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


def _hand_weights(robot: RobotModel) -> dict[str, float]:
    """Gripper -> the weight (N) its wrist force sensor carries holding nothing (the grasp
    detector's reference: runtime/estimation/grasp.py)."""
    sensors = robot.profile.sensors
    wrists = sensors.wrists if sensors is not None else {}
    return {g: robot.subtree_mass(f.parent) * GRAVITY for g, f in wrists.items()}
