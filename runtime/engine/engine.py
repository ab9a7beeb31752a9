"""One control tick of a mission (DESIGN.md §4.1): sense → rules → tasks → solve → act → log.

The controller reaches the robot through its port alone (DESIGN.md §4.2,
:mod:`runtime.port`): each tick it reads the sensors, estimates the base, the CoM and the ZMP
from them (:class:`runtime.estimation.BaseEstimator`), and whether each gripper holds an object
(:class:`runtime.estimation.GraspDetector`); the cameras' poses for triangulation are the
estimate's. The stack runs on the *commanded* joint configuration (the integral of the q̇ it
sent) with the *estimated* base pose and the grippers' encoders, as the stack of tasks did on
HRP-2's position-controlled joints: the balance stabiliser below it
(:mod:`runtime.balance.stabilizer`, on the estimated CoM and support sole) corrects the leg
references it sends, and the walk task must not see, and undo, that correction. The
simulation's ground truth goes to the log (the measured configuration as ``q``, the commanded
one as ``q_ref``, the estimate's base as ``base/estimate``) and to the judge (a fall), never
to the controller.

The engine is built from its parts (:class:`~runtime.engine.setup.Components`: the robot, its
port and the backend behind it, the estimator, the stack's controller, the perception, the
rules...), made by :meth:`Engine.build` or by hand, and the tick's work is its collaborators':
:class:`~runtime.engine.camera_ticks.CameraTicks` (the cameras at their rate),
:class:`~runtime.engine.grasps.GraspBook` (the grasps the grippers' sensors see),
:func:`~runtime.engine.rules_apply.apply_firings` on a
:class:`~runtime.engine.rules_apply.RuleContext` (the rules' actions),
:class:`~runtime.engine.disturbances.Disturbances` (the physical faults),
:class:`~runtime.engine.report_frames.ReportFrames` (the video and key frames) and
:class:`~runtime.engine.logrow.LogRow`, which writes the log's row from the tick's
:class:`~runtime.engine.tick.TickRecord`. Each happening is one
:class:`~runtime.engine.events.Event`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

from runtime.engine.camera_ticks import CameraTicks
from runtime.engine.disturbances import Disturbances
from runtime.engine.events import Event
from runtime.engine.grasps import GraspBook
from runtime.engine.logrow import LogRow
from runtime.engine.plan import MissionPlan
from runtime.engine.report_frames import ReportFrames
from runtime.engine.rules_apply import Outcome, RuleContext, RuleEffects, apply_firings
from runtime.engine.setup import Components, build_components
from runtime.engine.tick import TickRecord
from runtime.engine.viewer import LiveViewer
from runtime.engine.world import EngineWorld
from runtime.errors import RuntimeFault
from runtime.estimation import RobotEstimate
from runtime.io.ticklog import TickLog
from runtime.port.records import GripperCommand, RobotCommand
from runtime.robots.state import KinematicState, group_columns
from runtime.rules.actions import PopBestOf
from runtime.run_options import RunOptions, time_limit
from runtime.stack.best_of import BestOf, pop_best_of
from runtime.stack.controller import TickResult
from runtime.stack.stack import Stack

__all__ = ["Engine", "EngineFault"]


class EngineFault(RuntimeFault):
    """The run cannot go on: a NaN, a solver failure, a task that cannot be evaluated."""


class Engine:
    """A mission being run. Build it (:meth:`build`, or from parts made by hand), then call
    :meth:`tick` until :attr:`outcome` is set."""

    @classmethod
    def build(
        cls, plan: MissionPlan, options: RunOptions, record_dir: Path | None = None
    ) -> Engine:
        """The engine of ``plan`` with the parts :func:`build_components` makes for it
        (``record_dir``: where the run's stream is recorded, with ``options.record``)."""
        return cls(plan, build_components(plan, options, record_dir), options)

    def __init__(self, plan: MissionPlan, components: Components, options: RunOptions) -> None:
        """The engine of ``plan`` on ``components`` (the robot, its port and backend, the
        stack's controller, the perception...: :class:`Components`), run with ``options``."""
        self.plan = plan
        self.options = options
        self.c: Components = components
        self.robot = self.c.robot
        self.sim = self.c.sim  # renders the video and key frames, takes the pushes (a replay: None)
        self.backend = self.c.backend  # the world's truth for the oracle, occlusions, the judge
        self.dt = plan.control_dt
        self.k = 0
        self.stack = self.c.stack
        first = plan.first_phase
        self.phase: str | None = first.name if first is not None else None  # the current phase
        self.port = self.c.port
        self.estimator = self.c.estimator
        self.q_ref = self.estimator.update(self.port.read()).q[self.c.controlled_q].copy()  # (nc,)
        self.qdot = np.zeros_like(self.q_ref)  # (nc,) last joint velocity sent, rad/s
        self.last_result: TickResult | None = None
        self.outcome: Outcome | None = None
        objects = [o.name for o in plan.objects]
        self._grasps = GraspBook(self.c.grasps, self.robot.profile, objects, self.c.perception)
        # (gripper, object) -> whether the gripper holds it now by its own sensors, every pair
        # of the profile's grippers and the plan's objects (refreshed by the grasp book each
        # tick, read by the rules)
        self.grippers_held = self._grasps.held
        self.gait = self.c.gait
        self.world = EngineWorld(
            self.robot,
            self.c.grasps,
            self.c.controller.tasks,  # the tasks as they entered the stack (posture entry)
            self.gait,
            self.c.controller.limits,
            self.grippers_held,
        )
        self.world.timers.stack_changed(0.0, (), self.stack.tasks)  # the tasks there at t = 0
        if first is not None:
            self.world.timers.enter(first.name, 0.0)
        self._data = self.robot.create_data()
        self.viewer = LiveViewer(self.sim) if options.view and self.sim is not None else None
        f = options.faults
        if Disturbances.of(f) and options.mode != "dynamic":
            raise EngineFault(
                "push and actuator_noise faults need the dynamic mode: "
                "a kinematic world has no forces"
            )
        seed = plan.seed if options.seed is None else options.seed
        # the pushes and the torque noise on the world (a replay's stream has their effects)
        self._disturbances = (
            Disturbances(self.sim, f, self.c.effort_limits, seed)
            if Disturbances.of(f) and self.sim is not None
            else None
        )
        self.max_time, self.time_limit_source = time_limit(plan.time_limit, options)  # s
        self._end_time = self.max_time - 1e-9  # _judge's time limit (s)
        # the stereo frames: rendered and processed in the backend's camera worker if it has one
        self._cameras = self.c.cameras
        # the video's frames and the key frames: rendered from snapshots, written, in order (a
        # replay has no scene to render: its options ask for neither)
        self.reports = (
            ReportFrames(
                self.sim,
                plan.cameras[0],  # the video's inset and the key frames' robot camera
                options.video_fps if options.video else None,
                options.frames,
                options.vision_thread and (options.video or options.frames),
            )
            if self.sim is not None
            else None
        )
        if self._cameras is not None:
            self._cameras.start(plan.cameras)  # their OpenGL contexts now, not in the loop
        camera_frames = {cam: self.robot.frame_id(cam) for cam in plan.cameras}
        estimator = self.estimator
        self._camera_ticks = CameraTicks(
            plan.cameras,
            plan.camera_hz,
            self.robot.profile.cameras,
            plan.objects,
            self.c.perception,
            self.port,
            self.backend,
            lambda camera: estimator.frame_pose(camera_frames[camera]),
            options.faults,
            self._cameras,
        )
        self.pixels = self._camera_ticks.pixels  # channel -> image point, frames delivered now
        if self.reports is not None:
            self.reports.start()
        self._log_row = LogRow(  # the log's channels, named once
            self.robot,
            {name: task.dim for name, task in self.c.tasks.items()},
            plan.cameras,
            [o.name for o in plan.objects],
            self.c.logged_grippers,
            self.c.truth,
        )
        self.last_tick: TickRecord | None = None  # what the last tick did
        self._soles = {side: foot.frame for side, foot in self.robot.profile.feet.items()}
        initial = self.estimator.estimate
        assert initial is not None  # the update that gave q_ref
        self.estimate: RobotEstimate = initial  # this tick's
        # the last command of each gripper (they start open): a rule repeating it changes nothing
        self.gripper_commands: dict[str, GripperCommand] = dict.fromkeys(
            self.robot.profile.grippers, "open"
        )
        self.on_event: Callable[[Event], None] = lambda event: None  # each, as it happens
        self.log: TickLog | None = None  # where each tick's row is written, in place
        self.on_tick: Callable[[dict], None] | None = None  # a listener of each row, as a dict

    @property
    def t(self) -> float:
        return self.k * self.dt

    # -- the tick ----------------------------------------------------------------------------------
    def tick(self) -> None:
        """Run one control tick at time t = k·dt, then advance the simulation by dt."""
        start = time.perf_counter()
        t = self.k * self.dt  # self.t
        gait = self.gait.reference(t)  # before this tick's stack edits: the support foot
        readings = self.port.read()
        self.estimate = estimate = self.estimator.update(readings)
        q_kin = estimate.q.copy()  # the estimated base, the encoders (grippers), commanded joints
        q_kin[self.c.controlled_q] = self.q_ref
        state = KinematicState(self.robot, q_kin, gait.support_foot, self._data, copy=False)

        self._camera_ticks.sense(t)
        self.pixels = self._camera_ticks.pixels
        events = self._grasps.observe(
            t, self.k, state, readings.grippers, self.gripper_commands, self.stack.tasks
        )
        for event in events:
            self.on_event(event)
        self.world.refresh(
            t, state, self.c.perception.estimates(), self.stack.tasks, self.q_ref, self.qdot
        )
        effects = self._rules(t)
        if self._follow(t, state):  # a plan started or stopped with the stack edits
            gait = self.gait.reference(t)
        solve_start = time.perf_counter()
        result = self._solve(state)
        solve_ms = 1e3 * (time.perf_counter() - solve_start)
        self.world.remember_errors(result.errors)

        # q_ref + dt·q̇ clipped to the joint range: np.clip's numbers (max with lo, then min with
        # hi) in place on one new array, without ndarray.clip's Python wrapper (2 µs). Both
        # solvers keep q̇ within the room to the limits in dt (the null-space one by its
        # clamping loop, not by this clip, which would take a joint from every task that uses
        # it): the clip only removes the last rounding, and brings back a q_ref set past a limit
        q_ref = result.qdot * self.dt
        q_ref += self.q_ref
        lo, hi = self.c.joint_range
        self.q_ref = np.minimum(np.maximum(q_ref, lo, out=q_ref), hi, out=q_ref)
        self.qdot = result.qdot
        self.last_result = result
        if self.reports is not None:
            self.reports.video(t, self._camera_ticks.inset_image)
        if self._disturbances is not None:
            self._disturbances.apply(t)
        joints = self.q_ref
        stabilizer = self.c.stabilizer
        if stabilizer is not None:  # on the estimated CoM and support sole
            side = gait.support_foot if gait.support == "double" else gait.support
            R, p = self.estimator.frame_pose(self._soles[side])
            joints = stabilizer.correct(joints, estimate.com, side, pin.SE3(R, p))
        self.port.send(
            RobotCommand(t, joints, result.qdot, effects.grippers, gait.support, gait.support_foot)
        )
        if self.viewer is not None:
            self.viewer.update(self.t + self.dt)
        tick_ms = 1e3 * (time.perf_counter() - start)
        self.last_tick = record = TickRecord(
            t,
            self.k,
            state,
            self.q_ref,
            result,
            gait,
            self.c.zmp_reference(t),
            self.stack.tasks,
            estimate,
            self.grippers_held,
            self.world.estimates,
            self.pixels,
            solve_ms,
            tick_ms,
        )
        self._log_row.build(record, self.log, self.on_tick)
        self.k += 1
        self._judge(effects)

    # -- stages --------------------------------------------------------------------------------
    def _rule_context(self, t: float) -> RuleContext:
        """What this tick's rule actions may read and change (:class:`RuleContext`)."""
        controller, rules, timers = self.c.controller, self.c.rules, self.world.timers
        return RuleContext(
            t=t,
            tick=self.k,
            stack=self.stack,
            phase=self.phase,
            phases=self.plan.phases,
            gripper_commands=self.gripper_commands,
            commanded=timers.commanded,
            set_gain=controller.set_gain,
            enter_rules=rules.enter,
            best_of=self._best_of,
        )

    def _best_of(self, a: PopBestOf, stack: Stack) -> BestOf:
        """A ``pop best of`` chosen on this tick's solve of ``stack`` (the tick's edits so far
        included): each candidate's Δq̇ᵢ of eq. (1) at this tick's state, not the last tick's
        result, which the first tick has not and which solved another stack after an edit."""
        state = self.world.state  # this tick's, refreshed before the rules ran
        assert state is not None
        controller = self.c.controller
        present = any(t in stack for t in a.tasks)
        contributions = controller.contributions(stack, state, self.world) if present else {}
        columns = group_columns(self.robot, a.group) if a.group else None
        return pop_best_of(
            a.tasks, contributions, controller.limits, self.q_ref, self.qdot, a.horizon, columns
        )

    def _rules(self, t: float) -> RuleEffects:
        firings = self.c.rules.step(self.world, self.phase)
        starting = self.plan.first_phase if self.k == 0 else None
        before = self.stack.tasks
        if not firings and starting is None:  # most ticks: nothing to apply, nothing changed
            return RuleEffects(self.stack)
        effects = apply_firings(self._rule_context(t), firings, starting)
        self._admit_walks(effects)
        self.stack = effects.stack
        if self.stack.tasks != before:
            self.world.timers.stack_changed(t, before, self.stack.tasks)
        if effects.phase is not None:
            self.phase = effects.phase
            self.world.timers.enter(effects.phase, t)
        for record in effects.events:
            self.on_event(record)
        if effects.key_frame:
            self.save_key_frames(f"t{t:06.2f}s_tick{self.k:05d}")
        return effects

    def _admit_walks(self, effects: RuleEffects) -> None:
        """One walk task in the stack (:meth:`Gait.admit`): a walk task pushed while another
        stays is popped again, and the events log says so, at the rule that pushed it."""
        stack, refusals = self.gait.admit(self.stack, effects.stack)
        if not refusals:
            return
        effects.stack = stack
        for refusal in refusals:
            push = next(
                (
                    e
                    for e in reversed(effects.events)
                    if e.action == "push" and e.task == refusal.task
                ),
                None,
            )
            effects.events.append(
                Event(
                    self.t,
                    self.k,
                    "refuse",
                    stack.tasks,
                    (f"{refusal.walking} is a walk task in the stack",),
                    rule=push.rule if push is not None else None,
                    rule_text=push.rule_text if push is not None else None,
                    task=refusal.task,
                    changed=True,
                    message=refusal.message,
                )
            )

    def _follow(self, t: float, state: KinematicState) -> bool:
        """Start or stop walking plans with this tick's stack; each change is an event."""
        changes = self.gait.follow(t, self.stack, state)
        for change in changes:
            self.on_event(
                Event(
                    t,
                    self.k,
                    "walk" if change.action == "start" else "stand",
                    self.stack.tasks,
                    task=change.task,
                    changed=True,
                    message=change.message,
                    details={"plan": change.plan},
                )
            )
        return bool(changes)

    def _solve(self, state: KinematicState) -> TickResult:
        try:
            result = self.c.controller.step(self.stack, state, self.world)
        except RuntimeFault as exc:
            raise EngineFault(f"t = {self.t:.3f} s: {exc}") from exc
        # a NaN or an infinity anywhere makes the sum non-finite: one reduction in the usual case
        if not math.isfinite(result.qdot.sum()) and not np.all(np.isfinite(result.qdot)):
            bad = [self.c.controlled[i] for i in np.flatnonzero(~np.isfinite(result.qdot))]
            raise EngineFault(
                f"t = {self.t:.3f} s: the solver returned a non-finite joint velocity for "
                f"{', '.join(bad)} (stack: {' > '.join(self.stack)})"
            )
        return result

    def close(self) -> None:
        """Close the viewer window and the camera worker, if any (the run directory is the
        recorder's)."""
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None
        if self._cameras is not None:
            self._cameras.shutdown(cancel_futures=True)
            self._cameras = None
        if self.reports is not None:
            self.reports.close()  # the frames it holds are written first

    def save_key_frames(self, label: str) -> None:
        """The key frames of now (paper Figs. 6–7) under ``label`` (:class:`ReportFrames`)."""
        if self.reports is not None:
            self.reports.key_frames(label)

    def _judge(self, effects: RuleEffects) -> None:
        if effects.outcome is not None:
            self.outcome = effects.outcome
        elif self.backend.fell():
            self.outcome = Outcome("failure", f"the robot fell at t = {self.t:.2f} s")
        elif self.k * self.dt >= self._end_time:  # self.t
            self.outcome = Outcome(
                "failure",
                f"no rule ended the mission within {self.max_time:g} s"
                + (", the recording's length" if self.time_limit_source == "recording" else ""),
            )
