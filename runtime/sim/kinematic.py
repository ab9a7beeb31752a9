"""Kinematic mode: MuJoCo as a kinematic world and renderer, no dynamics.

The joint references are applied as they are, and the base is placed so that the support foot
keeps its world pose: with ᵇT_s the support sole in the base frame (forward kinematics at the new
joint angles) and ʷT_s the sole's stored world pose,

    ʷT_b = ʷT_s · (ᵇT_s)⁻¹.

When the support foot changes, the new one is anchored where it is. The finger joints follow
their gripper joint through the same mimic relations as in the dynamic scene. The objects follow
their hands (whose drawing, :mod:`runtime.sim.person`, goes with them); a gripper closing on an
object stops when its jaws touch it on both sides, and the object is then attached to the grip
frame (its centre kept where it is in that frame) until it opens; the hand has let go of it and
gone out of sight, so from then on the object stays where the gripper leaves it (no gravity
here).
Velocities are finite differences over the tick, v = (q ⊖ q⁻)/T, and so are accelerations.

There are no contact forces, but the ZMP the commanded motion needs is known: the floating-base
part of the inverse dynamics (RNEA) at (q, v, a) is the external wrench (f, n) the floor must
apply, and on the floor z = 0, with n taken about the world origin, p = (−n_y/f_z, n_x/f_z).
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np
import pinocchio as pin

from runtime.sim.hand import HandPath
from runtime.sim.person import withdraw
from runtime.sim.truth import FootContact
from runtime.sim.world import World

__all__ = ["KinematicMode", "needed_zmp"]

_BASE_AT_ORIGIN = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])  # position, quaternion (x, y, z, w)
_BASE_AT_ORIGIN.setflags(write=False)


class KinematicMode:
    """Joint references applied directly; the support foot stays fixed."""

    name = "kinematic"
    feeds_forward = False  # references applied as they are: Simulation.step builds no rates

    def __init__(self, world: World, hands: Mapping[str, HandPath], actuated_q: np.ndarray) -> None:
        self.world = world
        self.hands = dict(hands)
        self.pin_data = world.robot.create_data()
        self.sole_frames = {
            side: world.robot.frame_id(foot.frame)
            for side, foot in world.robot.profile.feet.items()
        }
        self.grip_frames = {
            name: world.robot.frame_id(g.frame) for name, g in world.robot.profile.grippers.items()
        }
        # the actuated joints (Scene.actuated) are the controlled ones, then the grippers' in
        # the profile's order: Simulation.step's two lists, written into q as they are
        actuated = list(world.scene.actuated)
        grippers = world.robot.profile.grippers
        names = [j for g in grippers.values() for j in g.joint_names]
        slots = [actuated.index(j) for j in names]
        n = len(actuated) - len(names)
        assert slots == list(range(n, len(actuated))), "grippers after the controlled joints"
        self.controlled_q = actuated_q[:n]  # (30,) index in q of each controlled joint
        self.gripper_q = {  # gripper -> the indices in q of its joints
            name: actuated_q[[actuated.index(j) for j in g.joint_names]]
            for name, g in grippers.items()
        }
        self._grippers_q = actuated_q[n:]  # (n_g,) their indices in q, in that order
        self.closing: dict[str, bool] = {}
        # gripper -> (object, its centre (3,) in the grip frame, the gripper's joint angles)
        self.attached: dict[str, tuple[str, np.ndarray, np.ndarray]] = {}
        self.held_by_hand = dict.fromkeys(world.objects, True)
        self.resting: dict[str, np.ndarray] = {}  # object let go by hand and gripper -> position
        self.support_foot = "left"
        self.support_pose = pin.SE3.Identity()
        self.q = world.robot.q_reference.copy()
        self.v = np.zeros(world.robot.nv)
        self.a = np.zeros(world.robot.nv)
        self._mimic = FingerCoupling(world.model)
        # the fingers' drivers as indices of q (None if one is not a joint of q): the coupling
        # is applied again only when their angles changed (the fingers keep theirs in qpos)
        self._mimic_inputs = _q_indices(world.q_of_qpos, self._mimic.driver)
        self._mimic_last: list[float] | None = None  # their angles the last time applied
        self._contacts = True  # whether data may hold contacts (ncon cleared when it may)
        # pin_data.oMi: the joints of self.q with the base at the origin (one forward
        # kinematics per tick, in advance); self._base: the base's world pose ʷT_b at self.q
        self._base = pin.SE3.Identity()
        self._sole = self.sole_frames[self.support_foot]  # the support sole's frame id
        self._rnea_data = world.robot.create_data()  # zmp()'s workspace (pin_data is kept)

    def reset(self, q0: np.ndarray, actuated: np.ndarray) -> None:
        self.q = q0.copy()
        self.v = np.zeros(self.world.robot.nv)
        self.a = np.zeros(self.world.robot.nv)
        self.attached.clear()
        self.held_by_hand = dict.fromkeys(self.world.objects, True)
        self.resting.clear()
        at_origin = q0.copy()
        at_origin[:7] = _BASE_AT_ORIGIN
        pin.forwardKinematics(self.world.robot.model, self.pin_data, at_origin)
        self._base = pin.XYZQUATToSE3(q0[:7])
        self._sole = self.sole_frames[self.support_foot]
        self.support_pose = self._frame(self._sole)
        self._mimic_last = None
        for name, hand in self.hands.items():
            self.world.place_object(name, hand.position(0.0))
        self._write(0.0)

    def _frame(self, frame_id: int) -> pin.SE3:
        """World pose of a frame at ``self.q``: ʷT_b · ᵇT_f, with ᵇT_f its placement in the
        joints of ``pin_data`` (the base at the origin: the product oMi·placement that
        framesForwardKinematics makes for every frame, for this frame alone)."""
        model = self.world.robot.model
        return self._base * pin.updateFramePlacement(model, self.pin_data, frame_id)

    def anchor(self, support_foot: str) -> None:
        """Make ``support_foot`` the fixed foot, where it is now."""
        if support_foot != self.support_foot:
            self.support_foot = support_foot
            self._sole = self.sole_frames[support_foot]
            self.support_pose = self._frame(self._sole)

    def advance(
        self,
        controlled: np.ndarray,
        grippers: list[float],
        rates: np.ndarray | None,
        duration: float,
        t0: float,
    ) -> float:
        """The references of the ``controlled`` joints (30,) and of the ``grippers`` (rad, in
        the profile's order; a grasp stops its gripper) applied. One forward kinematics at the
        new joint angles with the base at the origin gives ᵇT_s (and every frame the tick reads
        later: ʷT_f = ʷT_b · ᵇT_f, see :meth:`_frame`)."""
        q = self.q.copy()
        q[self.controlled_q] = controlled
        q[self._grippers_q] = grippers
        for gripper, (_, _, q_stop) in self.attached.items():
            q[self.gripper_q[gripper]] = q_stop
        q[:7] = _BASE_AT_ORIGIN
        model, data = self.world.robot.model, self.pin_data
        pin.forwardKinematics(model, data, q)
        sole_in_base = pin.updateFramePlacement(model, data, self._sole)
        self._base = base = self.support_pose * sole_in_base.inverse()
        q[:7] = pin.SE3ToXYZQUAT(base)
        v = pin.difference(model, self.q, q)
        v /= duration
        a = v - self.v
        a /= duration
        self.q, self.v, self.a = q, v, a
        if self._write(t0 + duration):  # contacts computed: a gripper closes on nothing yet
            self._attach_on_contact()
        return duration

    def _write(self, t: float) -> bool:
        """Robot, fingers and objects into MuJoCo; positions, CoM, cameras and contacts updated.
        Whether contacts were computed (only while :meth:`_attach_on_contact` has a gripper to
        test: without one it does nothing)."""
        w = self.world
        w.set_q(self.q)
        m, d = w.model, w.data
        drivers = None if self._mimic_inputs is None else self.q[self._mimic_inputs].tolist()
        if drivers is None or drivers != self._mimic_last:
            self._mimic.apply(w.qpos)
            self._mimic_last = drivers
        # Only the objects' positions, in kept views of qpos: reset placed them unrotated and at
        # rest, and nothing here rotates them or sets a speed. An object is in its hand, let go
        # (resting), or in a gripper.
        views, resting, hands = w.position_views, self.resting, d.mocap_pos
        for name, by_hand in self.held_by_hand.items():
            if by_hand:  # the object and the hand's drawing (mocap) where the hand is
                views[name][:] = hands[w.objects[name].mocap] = self.hands[name].position(t)
            elif name in resting:
                views[name][:] = resting[name]
        for g, (obj, offset, _) in self.attached.items():
            views[obj][:] = self._frame(self.grip_frames[g]).act(offset)
        # What a kinematic world reads: positions, CoM and cameras (sync), and the contacts for
        # the grasp; not the rest of mj_fwdPosition (mass matrix, constraints: no dynamics here)
        w.sync()
        grasping = self._grasping()
        if grasping:
            mujoco.mj_collision(m, d)
            self._contacts = True
        elif self._contacts:  # the grasp test is the only reader of contacts: none meanwhile
            d.ncon = 0  # (only mj_collision sets ncon: cleared once, it stays 0)
            self._contacts = False
        return grasping

    def _grasping(self) -> bool:
        """Whether a gripper is closing on nothing yet (what :meth:`_attach_on_contact` tests)."""
        closing, attached = self.closing, self.attached  # a loop: any() of a generator costs 2 µs
        for gripper in self.world.jaws:
            if closing.get(gripper, False) and gripper not in attached:
                return True
        return False

    def _attach_on_contact(self) -> None:
        w = self.world
        for gripper, sides in w.jaws.items():
            if not self.closing.get(gripper, False) or gripper in self.attached:
                continue
            for obj, s in w.objects.items():
                touched = set()
                for i in range(w.data.ncon):
                    g1, g2 = (int(x) for x in w.data.contact.geom[i])
                    other = g2 if g1 == s.geom else g1 if g2 == s.geom else None
                    if other in sides and w.data.contact.dist[i] <= 0.0:
                        touched.add(sides[other])
                if touched == {1, -1}:
                    grip = self._frame(self.grip_frames[gripper])
                    offset = grip.actInv(w.object_position(obj))  # the centre in the grip frame
                    q_stop = self.q[self.gripper_q[gripper]]  # a new array
                    self.attached[gripper] = (obj, offset, q_stop)
                    self.held_by_hand[obj] = False
                    withdraw(w.data, w.objects[obj].mocap)
                    break

    def set_closing(self, gripper: str, closing: bool) -> None:
        self.closing[gripper] = closing
        if not closing and gripper in self.attached:
            obj = self.attached.pop(gripper)[0]
            self.resting[obj] = self.world.object_position(obj)

    def holding(self, gripper: str, obj: str) -> bool:
        return gripper in self.attached and self.attached[gripper][0] == obj

    def foot_contacts(self) -> dict[str, FootContact]:
        """No contact forces in a kinematic world: NaN loads."""
        nan = np.full(3, np.nan)
        return {side: FootContact(nan, nan, nan) for side in self.sole_frames}

    def zmp(self) -> np.ndarray:
        """The ZMP (3,) the commanded motion needs (see the module docstring)."""
        return needed_zmp(self.world.robot.model, self._rnea_data, self.q, self.v, self.a)


def needed_zmp(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """The ZMP (3,) m on the floor that the motion (q, v, a) needs (see the module docstring),
    NaN when the floor would have to pull (f_z ≤ 1e-6 N); ``data`` is RNEA's workspace."""
    wrench = pin.rnea(model, data, q, v, a)  # (nv,): [:6] base
    base = pin.XYZQUATToSE3(q[:7])
    R = base.rotation  # (3, 3), read once: every read is a new array
    # f = R f_b, n = R n_b + p × f: the rotations with ndarray.dot (@'s BLAS product, the
    # same bits), the cross product and the sum on floats as np.cross makes them
    f0, f1, fz = R.dot(wrench[:3]).tolist()
    if fz <= 1e-6:
        return np.full(3, np.nan)
    m0, m1, _ = R.dot(wrench[3:6]).tolist()
    p0, p1, p2 = base.translation.tolist()
    n0 = m0 + (p1 * fz - p2 * f1)
    n1 = m1 + (p2 * f0 - p0 * fz)
    return np.array([-n1 / fz, n0 / fz, 0.0])


class FingerCoupling:
    """The scene's joint equalities (finger mimics) applied to ``qpos`` directly:
    q₁ = c₀ + c₁·q₂ for each (the rest position of MuJoCo's polynomial joint coupling).

    One vectorised assignment when no coupled joint drives another (Talos's fingers all follow
    their gripper joint); otherwise one equality after the other, in model order.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        joint = [e for e in range(model.neq) if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT]
        self.driven = model.jnt_qposadr[model.eq_obj1id[joint]].astype(int)  # (k,) q₁ addresses
        self.driver = model.jnt_qposadr[model.eq_obj2id[joint]].astype(int)  # (k,) q₂ addresses
        self.offset = model.eq_data[joint, 0].copy()  # (k,) c₀
        self.scale = model.eq_data[joint, 1].copy()  # (k,) c₁
        self.chained = bool(set(self.driven.tolist()) & set(self.driver.tolist()))

    def apply(self, qpos: np.ndarray) -> None:
        """Set the coupled joints of ``qpos`` in place."""
        if not self.chained:
            qpos[self.driven] = self.offset + self.scale * qpos[self.driver]
            return
        for a, b, c0, c1 in zip(self.driven, self.driver, self.offset, self.scale, strict=True):
            qpos[a] = c0 + c1 * qpos[b]


def _q_indices(q_of_qpos: np.ndarray, addresses: np.ndarray) -> np.ndarray | None:
    """Indices i (k,) of q with ``q_of_qpos[i]`` each distinct qpos address (None if one is
    not in q): where q holds those coordinates."""
    where = {int(a): i for i, a in enumerate(q_of_qpos)}
    distinct = sorted(set(addresses.tolist()))
    if any(a not in where for a in distinct):
        return None
    return np.array([where[a] for a in distinct], dtype=int)
