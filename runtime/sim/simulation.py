"""The simulated world the engine runs a mission in: one interface, two modes. ::

    sim = Simulation("talos", objects=[sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))],
                     motions={"ball": DriftSpec(0.02, 0.05)}, mode="dynamic", seed=7)
    sim.reset()                                   # half-sitting, soles on the floor
    sim.step(q_ref, velocities=qdot_ref,          # one control tick (5 ms): 5 physics steps
             support=ref.support, support_foot=ref.support_foot)
    sim.close("right_gripper")                    # closes at 1 rad/s
    sim.holding("right_gripper", "ball")          # jaws on both sides, above a force
    image = sim.render("left")                    # (240, 320, 3) uint8, only when asked
    pose = sim.camera_pose("left")                # its optical frame in the world, now

``step`` takes the references of the profile's ``controlled`` joints (30, rad, eq. (13) order) or
a full Pinocchio configuration (nq,) whose joint part is used. Measurements (``q``, ``v``) follow
Pinocchio's conventions (:mod:`runtime.robots.model`). Modes: ``dynamic`` (:mod:`.dynamic`, with
the :mod:`.stabilizer` on the leg references, fed this simulation's truth: for driving it
without a controller, as tests do; a run's engine turns it off and balances on its estimate)
and ``kinematic`` (:mod:`.kinematic`). The controller reaches it only through its robot port
(:class:`runtime.sim.port.SimulationPort`: sensors in, commands out); the rest of this class
is the ground truth, for the log and the judge.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel, load_robot
from runtime.robots.profile import GripperSpec
from runtime.sim.dynamic import DynamicMode
from runtime.sim.errors import SimulationError, unknown_name
from runtime.sim.grasp import GraspCriteria, GripperDrive
from runtime.sim.hand import hand_path
from runtime.sim.kinematic import KinematicMode
from runtime.sim.objects import Motion, ObjectSpec, StillSpec
from runtime.sim.render import OffscreenRenderer
from runtime.sim.scene import SceneConfig, build_scene
from runtime.sim.servos import ServoBank
from runtime.sim.stabilizer import Stabilizer, StabilizerGains, stabilizer_gains
from runtime.sim.truth import FallLimits, FootContact, has_fallen, surely_standing
from runtime.sim.views import CameraViews, Snapshot
from runtime.sim.world import World

__all__ = ["MODES", "GroundTruth", "Simulation", "Snapshot"]

Foot = Literal["left", "right"]
SupportPhase = Literal["left", "right", "double"]


@dataclass(frozen=True)
class GroundTruth:
    """What really happened at time ``t`` (s), for the log and for judging a run."""

    t: float
    base: pin.SE3
    com: np.ndarray  # (3,) m
    zmp: np.ndarray  # (3,) m on the floor (kinematic mode: the one the motion needs)
    foot_forces: Mapping[str, np.ndarray]  # side -> (3,) N, world frame
    objects: Mapping[str, np.ndarray]  # name -> (3,) m
    fell: bool


def _dynamic(sim: Simulation) -> DynamicMode | KinematicMode:
    servos = ServoBank(
        sim.world.model, sim.scene.actuated, sim.robot.profile, sim.scene.config.gains
    )
    return DynamicMode(sim.world, servos, sim.hands, sim.grasp_criteria)


def _kinematic(sim: Simulation) -> DynamicMode | KinematicMode:
    return KinematicMode(sim.world, sim.hands, sim.actuated_q)


MODES: dict[str, Callable[[Simulation], DynamicMode | KinematicMode]] = {
    "dynamic": _dynamic,
    "kinematic": _kinematic,
}


class Simulation(CameraViews):
    """A robot, its objects and the hands moving them, in MuJoCo. Call :meth:`reset` first.

    Its cameras' poses and images: :class:`~runtime.sim.views.CameraViews`."""

    def __init__(
        self,
        robot: RobotModel | str = "talos",
        objects: Sequence[ObjectSpec] = (),
        motions: Mapping[str, Motion] | None = None,
        mode: str = "dynamic",
        seed: int = 0,
        physics_dt: float = 0.001,
        control_dt: float = 0.005,
        scene: SceneConfig | None = None,
        grasp: GraspCriteria | None = None,
        fall: FallLimits | None = None,
        stabilizer: StabilizerGains | Literal["profile"] | None = "profile",
    ) -> None:
        if mode not in MODES:
            raise unknown_name("simulation mode", mode, MODES)
        if not (physics_dt > 0.0 and control_dt >= physics_dt):
            raise SimulationError(
                f"need 0 < physics_dt <= control_dt, got physics_dt={physics_dt!r}, "
                f"control_dt={control_dt!r}"
            )
        motions = dict(motions or {})
        names = {o.name for o in objects}
        if extra := set(motions) - names:
            raise unknown_name("object in motions", sorted(extra)[0], names)
        self.robot = load_robot(robot) if isinstance(robot, str) else robot
        profile = self.robot.profile
        config = scene or SceneConfig()
        if config.physics_dt != physics_dt:
            config = replace(config, physics_dt=physics_dt)
        self.scene = build_scene(profile, objects, config, tuple(self.robot.joints))
        self.world = World(self.scene, self.robot)
        self.mode_name = mode
        self.seed = seed
        self.control_dt = control_dt
        self.grasp_criteria = grasp or GraspCriteria()
        balance = profile.balance
        self.fall_limits = fall or FallLimits(balance.fall_height, balance.fall_tilt)
        if stabilizer == "profile":
            stabilizer = stabilizer_gains(profile)
        self.hands = {
            o.name: hand_path(np.array(o.position), motions.get(o.name, StillSpec()), seed, o.name)
            for o in objects
        }
        self.controlled = profile.joint_groups["controlled"]
        self._controlled_shape = (len(self.controlled),)
        self._nq, self._nv = self.robot.nq, self.robot.nv  # ints: RobotModel's read Pinocchio
        self._controlled_dofs = np.array(
            [self.world.model.joint(j).dofadr[0] for j in self.controlled], dtype=int
        )
        self.controlled_q = np.array([self.robot.joint(j).idx_q for j in self.controlled])
        self.actuated_q = np.array([self.robot.joint(j).idx_q for j in self.scene.actuated])
        self.controlled_v = np.array([self.robot.joint(j).idx_v for j in self.controlled])
        self.grippers = {
            name: GripperDrive(g, self._closing_speeds(g)) for name, g in profile.grippers.items()
        }
        # the q index of each gripper's joints, in the profile's order
        self._gripper_q = {
            name: [self.robot.joint(j).idx_q for j in g.joint_names]
            for name, g in profile.grippers.items()
        }
        self.mode = MODES[mode](self)
        self.stabilizer = (
            Stabilizer(self.robot, stabilizer, control_dt)
            if stabilizer is not None and mode == "dynamic"
            else None
        )
        self._renderer: OffscreenRenderer | None = None
        self.t = 0.0
        self.support: SupportPhase = "double"
        self.support_foot: Foot = "left"

    # -- running -----------------------------------------------------------------------------------
    def reset(self, q0: np.ndarray | None = None) -> None:
        """Start again at ``q0`` (nq,; default the profile's posture), on the floor, at rest."""
        q0 = np.array(self.robot.q_reference if q0 is None else q0, dtype=float)
        if q0.shape != (self.robot.nq,):
            raise SimulationError(f"q0 must have shape ({self.robot.nq},), got {q0.shape}")
        data = self.robot.create_data()
        pin.framesForwardKinematics(self.robot.model, data, q0)
        lowest = min(
            data.oMf[self.robot.frame_id(f.frame)].translation[2]
            for f in self.robot.profile.feet.values()
        )
        q0[2] -= lowest
        for name, drive in self.grippers.items():
            drive.set("open", [float(q0[i]) for i in self._gripper_q[name]])
            self.mode.set_closing(name, False)
        self.t = 0.0
        self.support, self.support_foot = "double", "left"
        if isinstance(self.mode, KinematicMode):
            self.mode.support_foot = "left"
        self.mode.reset(q0, q0[self.actuated_q])
        if self.stabilizer is not None:
            self.stabilizer.reset(q0)

    def step(
        self,
        targets: np.ndarray,
        grippers: Mapping[str, Literal["open", "close"]] | None = None,
        duration: float | None = None,
        velocities: np.ndarray | None = None,
        support: SupportPhase | None = None,
        support_foot: Foot | None = None,
    ) -> None:
        """Advance one control tick (``duration``, default ``control_dt``) towards ``targets``.

        ``targets``: (30,) references of the ``controlled`` joints, or (nq,) a configuration.
        ``velocities``: their rates (30,) or (nv,) for the servos' feed-forward (default: the
        change of target over the tick). ``support``/``support_foot``: the walking phase (as in
        :class:`runtime.walking.LegReference`); the stabiliser stands on ``support`` (or on
        ``support_foot`` in double support) and the kinematic mode keeps ``support_foot`` fixed.
        Without them, the dynamic mode reads the phase from the measured foot loads (a foot
        bearing under 10 % of the weight is in the air) and the kinematic mode keeps the last.
        """
        duration = self.control_dt if duration is None else float(duration)
        if duration <= 0.0:
            raise SimulationError(f"duration must be > 0 s, got {duration!r}")
        controlled = self._controlled(targets, "targets", self.controlled_q)
        rates = None
        if velocities is not None:
            rates = self._controlled(velocities, "velocities", self.controlled_v, self._nv)
        if grippers:
            for name, command in grippers.items():
                self.open(name) if command == "open" else self.close(name)
        if not self.mode.feeds_forward:  # the kinematic mode applies references, not rates
            rates = None
        previous = None
        if rates is not None:
            previous = [r for d in self.grippers.values() for r in d.references]
        gripper_refs = [r for d in self.grippers.values() for r in d.advance(duration)]
        if support is None:
            support = self._measured_support()
        self.support = support
        self.support_foot = support_foot or (self.support_foot if support == "double" else support)
        if self.stabilizer is not None:  # on the truth: a simulation driven without a controller
            side = self.support_foot if support == "double" else support
            sole = self.world.frame_pose(self.robot.profile.feet[side].frame)
            controlled = self.stabilizer.correct(controlled, self.com(), side, sole)
        if rates is not None:
            change = np.array(gripper_refs) - np.array(previous)
            rates = np.concatenate([rates, change / duration])
        if isinstance(self.mode, KinematicMode):
            self.mode.anchor(self.support_foot)
        self.t += self.mode.advance(controlled, gripper_refs, rates, duration, self.t)

    def _measured_support(self) -> SupportPhase:
        if isinstance(self.mode, KinematicMode):
            return self.support
        loads = {side: c.normal for side, c in self.mode.foot_contacts().items()}
        total = sum(loads.values())
        down = [side for side, f in loads.items() if f > 0.1 * total]
        if down == ["left"]:
            return "left"
        if down == ["right"]:
            return "right"
        return "double"

    def _controlled(
        self, x: np.ndarray, label: str, full_idx: np.ndarray, full: int | None = None
    ) -> np.ndarray:
        """``x`` of the controlled joints, checked: as it is (not copied: :meth:`step` and the
        stabiliser only read it, and make new arrays), or gathered from a full vector."""
        x = np.asarray(x, dtype=float)
        if x.shape == self._controlled_shape:
            return x
        full = self._nq if full is None else full
        if x.shape == (full,):
            return x[full_idx]
        raise SimulationError(
            f"{label} must have shape ({len(self.controlled)},) (controlled joints) or ({full},), "
            f"got {x.shape}"
        )

    # -- grippers ----------------------------------------------------------------------------------
    def _drive(self, gripper: str) -> GripperDrive:
        try:
            return self.grippers[gripper]
        except KeyError:
            raise unknown_name("gripper", gripper, self.grippers) from None

    def close(self, gripper: str) -> None:
        """Start closing ``gripper`` (at its joints' speeds: :meth:`_closing_speeds`)."""
        self._command(gripper, "close")

    def open(self, gripper: str) -> None:
        """Start opening ``gripper``; it lets go of what it held."""
        self._command(gripper, "open")

    def _command(self, gripper: str, command: Literal["open", "close"]) -> None:
        """A new command ramps from where the fingers are (not from a reference wound up
        against an object they were squeezing)."""
        drive = self._drive(gripper)
        if command != drive.command:
            q = self.q
            references = []
            for joint, i in zip(drive.spec.joints, self._gripper_q[gripper], strict=True):
                lo, hi = sorted((joint.open, joint.closed))
                references.append(min(max(float(q[i]), lo), hi))
            drive.set(command, references)
        self.mode.set_closing(gripper, command == "close")

    def _closing_speeds(self, gripper: GripperSpec) -> list[float]:
        """Each joint's speed (rad/s): its velocity limit, or less with a ``closing_time``, so
        that every joint goes from open to closed in that time."""
        limits = self.robot.velocity_limits
        speeds = []
        for joint in gripper.joints:
            speed = float(limits[self.robot.joint(joint.name).idx_v])
            if gripper.closing_time is not None and joint.moves:
                speed = min(speed, abs(joint.closed - joint.open) / gripper.closing_time)
            speeds.append(speed)
        return speeds

    def holding(self, gripper: str, obj: str) -> bool:
        """Whether ``gripper`` is closed on ``obj`` (see :mod:`runtime.sim.grasp`)."""
        self._drive(gripper)
        self.world.slots(obj)
        return self.mode.holding(gripper, obj)

    # -- measurements and ground truth ---------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """Measured configuration (nq,), Pinocchio convention."""
        return self.world.q()

    @property
    def v(self) -> np.ndarray:
        """Measured velocity (nv,), Pinocchio convention (base twist in the base frame)."""
        return self.mode.v.copy() if isinstance(self.mode, KinematicMode) else self.world.v()

    @property
    def base_pose(self) -> pin.SE3:
        return self.world.base_pose()

    def object_position(self, name: str) -> np.ndarray:
        """True position (3,) of an object's centre, world frame (m)."""
        return self.world.object_position(name)

    def held_by_hand(self, name: str) -> bool:
        """Whether the person's hand still holds object ``name`` (it lets go once it is grasped)."""
        self.world.slots(name)
        return self.mode.held_by_hand[name]

    def hand_position(self, name: str) -> np.ndarray:
        """Where the person's hand is for object ``name`` at the current time (m)."""
        self.world.slots(name)
        return self.hands[name].position(self.t)

    def com(self) -> np.ndarray:
        """Robot centre of mass (3,), world frame (m)."""
        return self.world.com()

    def foot_contacts(self) -> dict[str, FootContact]:
        """Floor reaction on each sole (NaN in kinematic mode)."""
        return self.mode.foot_contacts()

    def zmp(self) -> np.ndarray:
        """ZMP (3,) on the floor: from the foot contact forces (dynamic; NaN in the air), or the
        one the commanded motion needs (kinematic: inverse dynamics, no contacts)."""
        return self.mode.zmp()

    def set_base_force(self, force: np.ndarray) -> None:
        """An external force (3,) N, world frame, on the base body's centre of mass, held until
        changed (a push; zero to end it). Dynamic mode only: a kinematic world has no forces."""
        if isinstance(self.mode, KinematicMode):
            raise SimulationError("set_base_force: the kinematic mode has no forces")
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise SimulationError(f"set_base_force: expected 3 finite numbers (N), got {force!r}")
        self.world.data.xfrc_applied[self.world.base_body, :3] = force

    def set_joint_torques(self, torques: np.ndarray) -> None:
        """External torques (30,) N·m on the controlled joints (eq. (13) order), held until
        changed: a disturbance added to what the servos apply. Dynamic mode only."""
        if isinstance(self.mode, KinematicMode):
            raise SimulationError("set_joint_torques: the kinematic mode has no forces")
        torques = np.asarray(torques, dtype=float)
        if torques.shape != (len(self.controlled),) or not np.all(np.isfinite(torques)):
            raise SimulationError(
                f"set_joint_torques: expected {len(self.controlled)} finite numbers (N·m), "
                f"got shape {torques.shape}"
            )
        self.world.data.qfrc_applied[self._controlled_dofs] = torques

    @property
    def total_mass(self) -> float:
        """Mass of the robot (kg), from its model."""
        return float(self.world.model.body_subtreemass[self.world.base_body])

    def fell(self) -> bool:
        """Whether the base is lower or more tilted than :class:`FallLimits` allow (the cheap
        ``surely_standing`` first; the exact test on base_pose()'s numbers when it cannot tell)."""
        if surely_standing(*self.world.base_height_quaternion(), self.fall_limits):
            return False
        R, p = self.world.base_frame()
        return has_fallen(p, R, self.fall_limits)

    def truth(self) -> GroundTruth:
        """A snapshot of the ground truth now."""
        return GroundTruth(
            self.t,
            self.base_pose,
            self.com(),
            self.zmp(),
            {s: c.force.copy() for s, c in self.foot_contacts().items()},
            {n: self.object_position(n) for n in self.world.objects},
            self.fell(),
        )
