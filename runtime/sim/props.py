"""The mission's objects and the "hand" that holds each one.

Each object is a free rigid sphere (mass, friction, torsional friction so a ball held between
fingers does not spin out). Each has a hand: a mocap body that a person moves along
:class:`runtime.sim.hand.HandPath`, holding the ball through a soft ``connect`` equality (the ball
centre to the hand) and carrying its weight; the simulation deactivates the equality
(``eq_active``) once the robot holds the object. The body's only geometry is the drawing of the
person's hand and forearm (:mod:`runtime.sim.person`: no contacts, no mass, the external view's
geom group only).

The objects have a namespace of their own in the MJCF (:class:`PropNames`: body and geom
``object:<name>``, free joint ``object:<name>:free``, hand and equality ``hand:<name>``), so
that any name a mission gives an object works, even one the robot or the scene uses already
(``floor``, ``world``, ``base_link``); everywhere else (the log, the summary, the events) an
object is called by the mission's name.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from runtime.sim.contact import DEFAULT_GRIP_CONTACT, GripContact
from runtime.sim.objects import ObjectSpec
from runtime.sim.person import add_person_hand, toward_person

__all__ = ["CONTACT_FLOOR", "CONTACT_GRIP", "HAND_SOLREF", "PropNames", "add_object"]

CONTACT_FLOOR = 1  # contype/conaffinity bit: floor <-> soles, objects
CONTACT_GRIP = 2  # bit: gripper fingers and palm <-> objects
HAND_SOLREF = (0.02, 1.0)  # s, damping ratio: a person's grip, softer than the robot's fingers


@dataclass(frozen=True)
class PropNames:
    """The MJCF names of the object the mission calls ``name`` (and of its hand)."""

    name: str

    @property
    def body(self) -> str:
        return f"object:{self.name}"

    @property
    def geom(self) -> str:
        return f"object:{self.name}"

    @property
    def free(self) -> str:
        return f"object:{self.name}:free"

    @property
    def hand(self) -> str:
        """The hand's mocap body, and the name of its equality."""
        return f"hand:{self.name}"


def add_object(
    spec: mujoco.MjSpec,
    obj: ObjectSpec,
    grip: GripContact = DEFAULT_GRIP_CONTACT,
    person: bool = True,
) -> None:
    """Add the ball ``obj`` at its start position, with its hand and the hand's equality;
    its contacts follow ``grip`` (:mod:`runtime.sim.contact`) with the object's own friction.
    ``person``: draw the person's hand and forearm on the hand's body."""
    names = PropNames(obj.name)
    body = spec.worldbody.add_body()
    body.name = names.body
    body.pos = list(obj.position)
    free = body.add_freejoint()
    free.name = names.free
    geom = body.add_geom()
    geom.name = names.geom
    geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
    geom.size = [obj.radius, 0.0, 0.0]
    geom.mass = obj.mass
    geom.rgba = [*obj.rgb, 1.0]
    grip.apply(geom, obj.friction)
    geom.contype = CONTACT_FLOOR | CONTACT_GRIP
    geom.conaffinity = CONTACT_FLOOR | CONTACT_GRIP
    hand = spec.worldbody.add_body()
    hand.name = names.hand
    hand.mocap = True
    hand.pos = list(obj.position)
    if person:
        add_person_hand(hand, obj.radius, toward_person(obj.position))
    eq = spec.add_equality()
    eq.name = names.hand
    eq.type = mujoco.mjtEq.mjEQ_CONNECT
    eq.objtype = mujoco.mjtObj.mjOBJ_BODY
    eq.name1 = hand.name
    eq.name2 = names.body
    eq.data[:3] = [0.0, 0.0, 0.0]  # anchor: the hand's origin, which is the ball's centre
    eq.solref = list(HAND_SOLREF)
