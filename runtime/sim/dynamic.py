"""Dynamic mode: full physics. The joint references go to the servos; the hands move the objects.

Each control tick of length T runs n = T/dt physics steps. Before each step the hands' mocap
bodies move along their paths and the servos get their command (:class:`ServoBank`); the
stabiliser, if any, has corrected the leg references once at the start of the tick. After the
tick, each closing gripper's grip on each object (jaw forces, slip, distance) feeds its
:class:`GraspMonitor`; once a gripper holds an object, the hand lets go of it (its equality is
deactivated and it no longer carries its weight) and goes out of sight.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from runtime.sim.grasp import GraspCriteria, GraspMonitor, jaw_forces, relative_speed
from runtime.sim.hand import HandPath
from runtime.sim.person import withdraw
from runtime.sim.servos import ServoBank
from runtime.sim.truth import FootContact, foot_contacts, zmp
from runtime.sim.world import World

__all__ = ["DynamicMode"]


class DynamicMode:
    """MuJoCo physics at ``world.model.opt.timestep``."""

    name = "dynamic"
    feeds_forward = True  # the servos take the references' rates (Simulation.step's velocities)

    def __init__(
        self,
        world: World,
        servos: ServoBank,
        hands: Mapping[str, HandPath],
        criteria: GraspCriteria,
    ) -> None:
        self.world = world
        self.servos = servos
        self.hands = dict(hands)
        self.criteria = criteria
        self.dt = float(world.model.opt.timestep)
        self.held_by_hand: dict[str, bool] = {}
        self.closing: dict[str, bool] = {}
        self._monitors: dict[tuple[str, str], GraspMonitor] = {}
        self._contacts: dict[str, FootContact] | None = None
        self.sensor_time = 0.0  # s: the instant data.sensordata describes (a step's start)

    def reset(self, q0: np.ndarray, actuated: np.ndarray) -> None:
        """Robot at ``q0`` (nq,) at rest, servos holding ``actuated`` (nu,), objects in hand."""
        w = self.world
        mujoco.mj_resetData(w.model, w.data)
        w.set_q(q0)
        self._couple_fingers()
        self.servos.reset(actuated)
        w.data.ctrl[self.servos.actuators] = actuated
        gravity = -float(w.model.opt.gravity[2])
        for name, s in w.objects.items():
            w.place_object(name, self.hands[name].position(0.0))
            w.data.mocap_pos[s.mocap] = self.hands[name].position(0.0)
            w.data.eq_active[s.equality] = 1
            w.data.xfrc_applied[s.body, 2] = s.mass * gravity  # the hand carries the weight
            self.held_by_hand[name] = True
        for monitor in self._monitors.values():
            monitor.reset()
        mujoco.mj_forward(w.model, w.data)
        self._contacts = None
        self.sensor_time = 0.0

    def _couple_fingers(self) -> None:
        """Set the finger joints from their gripper joint (the joint equalities at rest)."""
        m, d = self.world.model, self.world.data
        for e in range(m.neq):
            if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
                j1, j2 = m.eq_obj1id[e], m.eq_obj2id[e]
                c0, c1 = m.eq_data[e, 0], m.eq_data[e, 1]
                d.qpos[m.jnt_qposadr[j1]] = c0 + c1 * d.qpos[m.jnt_qposadr[j2]]

    def advance(
        self,
        controlled: np.ndarray,
        grippers: list[float],
        rates: np.ndarray | None,
        duration: float,
        t0: float,
    ) -> float:
        """Run physics for ``duration`` s from time ``t0`` with servo targets ``controlled``
        (30,) then ``grippers`` (their joints' references, rad): the actuated joints (nu,), and
        their ``rates`` (nu,) as feed-forward.

        Returns the time actually simulated (a whole number of physics steps).
        """
        actuated = np.concatenate([controlled, grippers])
        w, d = self.world, self.world.data
        n = max(1, round(duration / self.dt))
        self.servos.set_target(actuated, n * self.dt, rates)
        moving = [(w.objects[o].mocap, p) for o, p in self.hands.items() if self.held_by_hand[o]]
        for k in range(1, n + 1):
            t = t0 + k * self.dt
            for mocap, path in moving:
                d.mocap_pos[mocap] = path.position(t)
            self.servos.apply(d, k / n, self.dt)
            mujoco.mj_step(w.model, d)
        w.sync()
        self._contacts = None
        self.sensor_time = t0 + (n - 1) * self.dt  # mj_step's sensors: its start's state
        self._update_grasps(t0 + n * self.dt)
        return n * self.dt

    # -- grasps ---------------------------------------------------------------------------------
    def _update_grasps(self, t: float) -> None:
        w = self.world
        for gripper, sides in w.jaws.items():
            closing = self.closing.get(gripper, False)
            site = w.frame_sites[w.robot.profile.grippers[gripper].frame]
            for obj, s in w.objects.items():
                monitor = self._monitors.get((gripper, obj))
                if monitor is None:
                    monitor = self._monitors[(gripper, obj)] = GraspMonitor(self.criteria)
                firm = False
                if closing:
                    plus, minus = jaw_forces(w.model, w.data, sides, s.geom)
                    if min(plus, minus) > 0.0:
                        slip, distance = relative_speed(w.model, w.data, site, s.body)
                        firm = monitor.firm(plus, minus, slip, distance)
                if monitor.update(t, firm, closing) and self.held_by_hand[obj]:
                    self.release(obj)

    def set_closing(self, gripper: str, closing: bool) -> None:
        """Whether ``gripper`` is commanded closed (only a closing gripper can hold)."""
        self.closing[gripper] = closing

    def release(self, obj: str) -> None:
        """The hand lets go of ``obj``: no more equality, no more weight support; it goes
        out of sight (no longer moved along its path, it touches nothing)."""
        s = self.world.slots(obj)
        self.world.data.eq_active[s.equality] = 0
        self.world.data.xfrc_applied[s.body, :] = 0.0
        withdraw(self.world.data, s.mocap)
        self.held_by_hand[obj] = False

    def holding(self, gripper: str, obj: str) -> bool:
        monitor = self._monitors.get((gripper, obj))
        return monitor is not None and monitor.holding

    # -- ground truth ---------------------------------------------------------------------------
    def foot_contacts(self) -> dict[str, FootContact]:
        if self._contacts is None:
            self._contacts = foot_contacts(self.world.model, self.world.data, self.world.sole_geoms)
        return self._contacts

    def zmp(self) -> np.ndarray:
        return zmp(self.foot_contacts())
