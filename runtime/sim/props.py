"""The mission's objects and the "hand" that holds each one.

Each object is a free rigid sphere (mass, friction, torsional friction so a ball held between
fingers does not spin out). Each has a hand: a mocap body (no geometry) that a person moves along
:class:`runtime.sim.hand.HandPath`, holding the ball through a soft ``connect`` equality (the ball
centre to the hand) and carrying its weight; the simulation deactivates the equality
(``eq_active``) once the robot holds the object. Names: body ``<name>``, hand ``hand:<name>``,
equality ``hand:<name>``.
"""

from __future__ import annotations

import mujoco

from runtime.sim.contact import DEFAULT_GRIP_CONTACT, GripContact
from runtime.sim.objects import ObjectSpec

__all__ = ["CONTACT_FLOOR", "CONTACT_GRIP", "HAND_SOLREF", "add_object"]

CONTACT_FLOOR = 1  # contype/conaffinity bit: floor <-> soles, objects
CONTACT_GRIP = 2  # bit: gripper fingers and palm <-> objects
HAND_SOLREF = (0.02, 1.0)  # s, damping ratio: a person's grip, softer than the robot's fingers


def add_object(
    spec: mujoco.MjSpec, obj: ObjectSpec, grip: GripContact = DEFAULT_GRIP_CONTACT
) -> None:
    """Add the ball ``obj`` at its start position, with its hand and the hand's equality;
    its contacts follow ``grip`` (:mod:`runtime.sim.contact`) with the object's own friction."""
    body = spec.worldbody.add_body()
    body.name = obj.name
    body.pos = list(obj.position)
    free = body.add_freejoint()
    free.name = f"{obj.name}:free"
    geom = body.add_geom()
    geom.name = obj.name
    geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
    geom.size = [obj.radius, 0.0, 0.0]
    geom.mass = obj.mass
    geom.rgba = [*obj.rgb, 1.0]
    grip.apply(geom, obj.friction)
    geom.contype = CONTACT_FLOOR | CONTACT_GRIP
    geom.conaffinity = CONTACT_FLOOR | CONTACT_GRIP
    hand = spec.worldbody.add_body()
    hand.name = f"hand:{obj.name}"
    hand.mocap = True
    hand.pos = list(obj.position)
    eq = spec.add_equality()
    eq.name = f"hand:{obj.name}"
    eq.type = mujoco.mjtEq.mjEQ_CONNECT
    eq.objtype = mujoco.mjtObj.mjOBJ_BODY
    eq.name1 = hand.name
    eq.name2 = obj.name
    eq.data[:3] = [0.0, 0.0, 0.0]  # anchor: the hand's origin, which is the ball's centre
    eq.solref = list(HAND_SOLREF)
