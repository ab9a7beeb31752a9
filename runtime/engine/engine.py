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
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

from runtime.engine.events import Event
from runtime.engine.frames import (
    REPORTS_BACKLOG,
    key_views,
    occlude,
    write_key_frames,
    write_video_frame,
)
from runtime.engine.grasps import GraspBook
from runtime.engine.logrow import NAN2, LogRow
from runtime.engine.plan import MissionPlan
from runtime.engine.rules_apply import Outcome, RuleContext, RuleEffects, apply_firings
from runtime.engine.setup import Components, build_components
from runtime.engine.tick import TickRecord
from runtime.engine.viewer import LiveViewer
from runtime.engine.world import EngineWorld
from runtime.errors import RuntimeFault
from runtime.estimation import RobotEstimate
from runtime.io.ticklog import TickLog
from runtime.perception.pinhole import CameraView
from runtime.port.records import GripperCommand, RobotCommand
from runtime.reports import channels as ch
from runtime.robots.state import KinematicState, group_columns
from runtime.rules.actions import PopBestOf
from runtime.run_options import RunOptions, time_limit
from runtime.sim.camera_worker import CameraWorker
from runtime.sim.simulation import Simulation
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
        seed = plan.seed if options.seed is None else options.seed
        self._rng = np.random.default_rng([seed, 0xAC7])  # torque noise, apart from the rest
        f = options.faults
        # _disturb has work to do (a replay's stream has the disturbances' effects already)
        self._disturbed = bool(f.pushes or f.actuator_noise > 0.0) and self.sim is not None
        self.max_time, self.time_limit_source = time_limit(plan.time_limit, options)  # s
        self._end_time = self.max_time - 1e-9  # _judge's time limit (s)
        if (f.pushes or f.actuator_noise) and options.mode != "dynamic":
            raise EngineFault(
                "push and actuator_noise faults need the dynamic mode: "
                "a kinematic world has no forces"
            )
        self._next_camera = 0.0
        self._next_video = 0.0
        self._inset = plan.cameras[0]  # the video's inset and the key frames' robot camera
        self._key_views = key_views(self._inset)
        self._last_inset: np.ndarray | None = None  # its image of the last frame delivered
        self._inset_images: dict[float, np.ndarray] = {}  # capture time -> image, until delivered
        self._delivered = -np.inf  # capture time of the last frame delivered
        self.pixels: dict[str, np.ndarray] = {}  # channel -> image point, of frames delivered now
        # the stereo frames: rendered and processed in the backend's camera worker if it has one
        self._cameras = self.c.cameras
        # the video's frames and the key frames: rendered from snapshots, written, in order
        reports = options.vision_thread and (options.video or options.frames)
        self._reports = (
            CameraWorker(self.sim, "reports") if reports and self.sim is not None else None
        )
        if self._cameras is not None:
            self._cameras.start(plan.cameras)  # their OpenGL contexts now, not in the loop
        if self._reports is not None:
            self._reports.start(self._key_views)
        self._log_row = LogRow(  # the log's channels, named once
            self.robot,
            {name: task.dim for name, task in self.c.tasks.items()},
            plan.cameras,
            [o.name for o in plan.objects],
            self.c.logged_grippers,
            self.c.truth,
        )
        self.last_tick: TickRecord | None = None  # what the last tick did
        self._camera_frames = {cam: self.robot.frame_id(cam) for cam in plan.cameras}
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
        self.on_frames: Callable[[str, dict[str, np.ndarray]], None] = lambda label, imgs: None
        self.on_video: Callable[[np.ndarray, np.ndarray | None], None] = lambda ext, inset: None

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

        self._sense(t, state)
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
        if self.options.video:
            self._video(t)
        if self._disturbed:
            self._disturb(t)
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
    def _sense(self, t: float, state: KinematicState) -> None:
        """Capture a stereo frame on a camera tick (rendered and processed in the camera
        worker when there is one), then let the perception deliver what is due and predict."""
        perception = self.c.perception
        if t + 1e-9 >= self._next_camera:
            self._next_camera += 1.0 / self.plan.camera_hz
            self._capture(t)
        perception.predict(t)
        self.pixels = {}
        delivered = perception.last_delivered()
        if delivered is not None and delivered > self._delivered:
            self._delivered = delivered
            self._last_inset = self._inset_images.pop(delivered, self._last_inset)
            for old in [k for k in list(self._inset_images) if k < delivered]:
                del self._inset_images[old]
            self.pixels = {
                ch.pixel(cam, name): pixels.get(cam, NAN2)
                for name, pixels in perception.pixels().items()
                for cam in self.plan.cameras
            }

    def _capture(self, t: float) -> None:
        """The camera tick at ``t``: the cameras' poses now as the estimate has them (the
        estimated base and the encoders through the robot model), the images from a snapshot
        of now (rendered later, in the worker, if there is one); for the oracle, the objects'
        true positions as the cameras see them (:meth:`_apparent`)."""
        perception = self.c.perception
        poses = {cam: self.estimator.frame_pose(f) for cam, f in self._camera_frames.items()}
        truth = {o.name: self.backend.object_position(o.name) for o in self.plan.objects}
        hidden = tuple(truth) if self.options.faults.occluded(t) else ()
        specs = self.robot.profile.cameras
        if not perception.needs_images:
            views = [CameraView(c, specs[c], *poses[c], None) for c in self.plan.cameras]
            perception.observe(t, views, self._apparent(truth, poses), hidden)
            return
        images = self.port.capture(self.plan.cameras).images

        def make_views() -> list[CameraView]:
            rendered = images()
            views = [CameraView(c, specs[c], *poses[c], rendered[c]) for c in self.plan.cameras]
            if hidden:
                views = [occlude(view, self.plan.objects, truth) for view in views]
            for view in views:
                if view.name == self._inset and view.image is not None:
                    self._inset_images[t] = view.image  # the video's inset, once delivered
            return views

        perception.observe(t, make_views, truth, hidden, executor=self._cameras)

    def _apparent(
        self,
        truth: dict[str, np.ndarray],
        poses: dict[str, tuple[np.ndarray, np.ndarray]],
    ) -> dict[str, np.ndarray]:
        """Where the oracle must put each object for its projection through the estimated
        camera pose (R̂, ĉ) to land where the real camera (R, c) sees it: p' = R̂·Rᵀ(p − c) + ĉ
        (the first camera's: the stereo pair rides on one link, so the estimate's error is one
        rigid motion for both)."""
        cam = self.plan.cameras[0]
        R, c = self.backend.camera_frame(cam)
        R_est, c_est = poses[cam]
        A = R_est.dot(R.T)
        return {name: A.dot(p - c) + c_est for name, p in truth.items()}

    def _disturb(self, t: float) -> None:
        """Apply this tick's physical faults: pushes on the base, torque noise on the joints."""
        faults, sim = self.options.faults, self._simulation()
        if faults.pushes:
            force = np.zeros(3)
            for push in faults.pushes:
                if push.t - 1e-9 <= t < push.t + push.duration - 1e-9:
                    force += sim.total_mass * np.asarray(push.velocity) / push.duration
            sim.set_base_force(force)
        if faults.actuator_noise > 0.0:
            sigma = faults.actuator_noise * self.c.effort_limits
            sim.set_joint_torques(self._rng.normal(0.0, 1.0, sigma.size) * sigma)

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

    def _video(self, t: float) -> None:
        """A video frame, due at ``video_fps``: the external view with the inset camera's image
        the filter last received as the inset (rendered now when perception renders none).
        With a video worker, both are rendered from a snapshot and written there, in order."""
        if not self.options.video or t + 1e-9 < self._next_video:
            return
        self._next_video += 1.0 / self.options.video_fps
        inset = self._last_inset
        if self._reports is None:
            sim = self._simulation()
            image = inset if inset is not None else sim.render(self._inset)
            self.on_video(sim.render_external(), image)
            return
        self._reports.throttle(REPORTS_BACKLOG)
        images = self._reports.grab(("external",) if inset is not None else self._key_views)
        self._reports.submit(write_video_frame, self.on_video, images, inset, self._inset)

    def close(self) -> None:
        """Close the viewer window and the camera worker, if any (the run directory is the
        recorder's)."""
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None
        if self._cameras is not None:
            self._cameras.shutdown(cancel_futures=True)
            self._cameras = None
        if self._reports is not None:
            self._reports.shutdown()  # the frames it holds are written first
            self._reports = None

    def save_key_frames(self, label: str) -> None:
        """The key frames of now (paper Figs. 6–7) to ``on_frames`` under ``label``: rendered
        from a snapshot and written by the reports worker when there is one, else at once."""
        if not self.options.frames:
            return
        if self._reports is None:
            self.on_frames(label, self.key_images())
            return
        self._reports.throttle(REPORTS_BACKLOG)
        grabbed = self._reports.grab(self._key_views)
        self._reports.submit(write_key_frames, self.on_frames, label, grabbed)

    def key_images(self) -> dict[str, np.ndarray]:
        """The external view and the inset camera's image now (paper Figs. 6–7)."""
        sim = self._simulation()
        return {"external": sim.render_external(), self._inset: sim.render(self._inset)}

    def _simulation(self) -> Simulation:
        """The run's simulation, for what only it can do (render, push); a replay has none
        (its options ask for neither: :class:`RunOptions`)."""
        if self.sim is None:
            raise EngineFault("a replay has no simulation to render or push")
        return self.sim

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
