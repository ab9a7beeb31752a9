"""Working grippers in the MuJoCo scene: the finger linkage the reduced URDF freezes.

In ``talos_reduced.urdf`` the finger joints of each gripper are ``fixed``, but they keep the
``<mimic joint="gripper_*_joint" multiplier=m offset=c/>`` and ``<axis>`` of the full model
(``talos_full_v2.urdf``): a parallelogram linkage in which the inner bar of each side follows the
motor (q_i = c + m·q, m = ±1) and the fingertips counter-rotate so that they stay parallel. Here
each such fixed joint becomes a hinge about its URDF axis, coupled to the gripper joint by a
MuJoCo joint equality (polycoef (c, m)), in the MuJoCo scene only: the Pinocchio model keeps its
39/38 dimensions. Closing is towards negative ``gripper_*_joint`` (the fingertips move towards the
grip axis as q decreases from 0, fully open, to −1.047 rad).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco

from runtime.robots.model import read_urdf
from runtime.robots.profile import RobotProfile

__all__ = ["MimicJoint", "add_finger_joints", "mimic_joints", "read_urdf"]

_COUPLING_SOLREF = (0.004, 1.0)  # s, damping ratio: stiff joint coupling (≥ 2 physics steps)
_FINGER_ARMATURE = 2e-4  # kg·m², reflected inertia of the linkage


@dataclass(frozen=True)
class MimicJoint:
    """A URDF joint that mimics ``leader``: q = offset + multiplier·q_leader (rad)."""

    name: str
    child: str  # the link it moves
    axis: tuple[float, float, float]  # in the child link frame
    leader: str
    multiplier: float
    offset: float


def mimic_joints(urdf: ET.Element, leader: str) -> list[MimicJoint]:
    """The joints of ``urdf`` that mimic joint ``leader``, in file order."""
    out = []
    for joint in urdf.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None or mimic.get("joint") != leader:
            continue
        axis_el = joint.find("axis")
        axis = tuple(
            float(x)
            for x in (axis_el.get("xyz", "1 0 0") if axis_el is not None else "1 0 0").split()
        )
        child = joint.find("child")
        assert child is not None
        out.append(
            MimicJoint(
                joint.get("name", ""),
                child.get("link", ""),
                (axis[0], axis[1], axis[2]),
                leader,
                float(mimic.get("multiplier", "1")),
                float(mimic.get("offset", "0")),
            )
        )
    return out


def add_finger_joints(
    spec: mujoco.MjSpec, profile: RobotProfile, urdf: ET.Element
) -> dict[str, tuple[str, ...]]:
    """Free the mimic joints of every gripper; returns gripper -> bodies moved by its fingers.

    Each gripper joint's own child body comes first, then its mimic joints' child bodies. The
    gripper joints get the profile's damping and dry friction where it gives them (a URDF's
    figures may be a real hand's, which a simulated servo of the same effort could not move).
    """
    moved: dict[str, tuple[str, ...]] = {}
    for gripper in profile.grippers.values():
        bodies = []
        for name in gripper.joint_names:
            joint = spec.joint(name)
            if gripper.damping is not None:
                joint.damping = [gripper.damping, 0.0, 0.0]
            if gripper.friction is not None:
                joint.frictionloss = gripper.friction
            bodies.append(_child_body_of(spec, name))
        for mimic in (m for name in gripper.joint_names for m in mimic_joints(urdf, name)):
            body = spec.body(mimic.child)
            hinge = body.add_joint()
            hinge.name = mimic.name
            hinge.type = mujoco.mjtJoint.mjJNT_HINGE
            hinge.axis = list(mimic.axis)
            hinge.armature = _FINGER_ARMATURE
            hinge.damping = [0.01, 0.0, 0.0]
            eq = spec.add_equality()
            eq.name = f"mimic:{mimic.name}"
            eq.type = mujoco.mjtEq.mjEQ_JOINT
            eq.objtype = mujoco.mjtObj.mjOBJ_JOINT
            eq.name1 = mimic.name
            eq.name2 = mimic.leader
            eq.data[:5] = [mimic.offset, mimic.multiplier, 0.0, 0.0, 0.0]
            eq.solref = list(_COUPLING_SOLREF)
            bodies.append(mimic.child)
        moved[gripper.name] = tuple(bodies)
    return moved


def _child_body_of(spec: mujoco.MjSpec, joint_name: str) -> str:
    for body in spec.bodies:
        for joint in body.joints:
            if joint.name == joint_name:
                return str(body.name)
    raise KeyError(joint_name)
