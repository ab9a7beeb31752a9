"""The kinematic model of a robot: Pinocchio, built from the profile's URDF with a free flyer.

Configuration ``q`` (nq,) is Pinocchio's: base position (m), base quaternion (x, y, z, w), then
one angle (rad) per actuated joint in the model's joint order. Velocities ``v`` (nv,) have the base
twist (linear, angular, in the base frame) first. Operational frames of the profile (grippers,
cameras, shoulder, ...) are added to the model as ``OP_FRAME`` frames under their names, and so
are its sensors' frames (``sensor:imu``, ``sensor:<side>_force``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from runtime.errors import ProfileError
from runtime.robots.profile import FrameSpec, RobotProfile, load_profile

__all__ = ["JointSlot", "RobotModel", "build_robot", "load_robot", "read_urdf"]


@dataclass(frozen=True)
class JointSlot:
    """Where a one-DoF joint lives in q and v."""

    name: str
    idx_q: int
    idx_v: int


class RobotModel:
    """A robot profile joined to its Pinocchio model. Build it with :func:`load_robot`."""

    def __init__(self, profile: RobotProfile, model: pin.Model, q_reference: np.ndarray) -> None:
        self.profile = profile
        self.model = model
        self.q_reference = q_reference  # (nq,) the profile's posture (half-sitting on Talos)
        self.q_reference.setflags(write=False)

    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    def create_data(self) -> pin.Data:
        return self.model.createData()

    @cached_property
    def joints(self) -> dict[str, JointSlot]:
        """Actuated one-DoF joints by name, in model order (the free flyer excluded)."""
        out: dict[str, JointSlot] = {}
        for jid in range(2, self.model.njoints):
            j = self.model.joints[jid]
            out[self.model.names[jid]] = JointSlot(self.model.names[jid], j.idx_q, j.idx_v)
        return out

    def joint(self, name: str) -> JointSlot:
        try:
            return self.joints[name]
        except KeyError:
            raise ProfileError(
                f"robot {self.profile.name!r} has no joint {name!r}; "
                f"joints: {', '.join(self.joints)}"
            ) from None

    def group_v(self, group: str) -> np.ndarray:
        """Velocity indices (int array) of the joints of a named joint group, in group order."""
        return np.array([self.joint(j).idx_v for j in self._group(group)], dtype=int)

    def group_q(self, group: str) -> np.ndarray:
        """Configuration indices (int array) of the joints of a named joint group."""
        return np.array([self.joint(j).idx_q for j in self._group(group)], dtype=int)

    def _group(self, group: str) -> tuple[str, ...]:
        try:
            return self.profile.joint_groups[group]
        except KeyError:
            known = ", ".join(self.profile.joint_groups)
            raise ProfileError(f"unknown joint group {group!r}; groups: {known}") from None

    def frame_id(self, name: str) -> int:
        """Index of a frame (URDF link, joint or operational frame) in the Pinocchio model."""
        if not self.model.existFrame(name):
            raise ProfileError(f"robot {self.profile.name!r} has no frame {name!r}")
        return int(self.model.getFrameId(name))

    def subtree_mass(self, link: str) -> float:
        """The mass (kg) of URDF link ``link`` and of every link below it, from the URDF's
        inertials (Pinocchio merges fixed links into their joint's body, so a link's own mass
        is no longer apart there): what a force sensor on that link carries, a hand's."""
        root = read_urdf(self.profile)
        masses = {
            e.get("name"): float(m.get("value", 0.0))
            if (m := e.find("inertial/mass")) is not None
            else 0.0
            for e in root.iter("link")
        }
        if link not in masses:
            raise ProfileError(f"robot {self.profile.name!r}: its URDF has no link {link!r}")
        children: dict[str, list[str]] = {}
        for j in root.iter("joint"):
            parent, child = j.find("parent"), j.find("child")
            if parent is not None and child is not None:
                children.setdefault(parent.get("link", ""), []).append(child.get("link", ""))
        total, stack = 0.0, [link]
        while stack:
            name = stack.pop()
            total += masses.get(name, 0.0)
            stack.extend(children.get(name, ()))
        return total

    @cached_property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint position limits (nq,), rad; the base is unbounded."""
        return self.model.lowerPositionLimit.copy(), self.model.upperPositionLimit.copy()

    @cached_property
    def velocity_limits(self) -> np.ndarray:
        """Joint velocity limits (nv,), rad/s; the base's entries are +inf."""
        v = self.model.velocityLimit.copy()
        v[:6] = np.inf
        return v


def read_urdf(profile: RobotProfile) -> ET.Element:
    """The parsed URDF of the profile's robot."""
    return ET.parse(profile.model.urdf_path()).getroot()


def load_robot(name: str = "talos") -> RobotModel:
    """Build the Pinocchio model of robot ``name`` from its profile (free-flyer base)."""
    return build_robot(load_profile(name))


def build_robot(profile: RobotProfile) -> RobotModel:
    """Build the Pinocchio model a profile describes (free-flyer base, its frames and sensor
    frames added)."""
    model = pin.buildModelFromXML(profile.model.urdf_text(), pin.JointModelFreeFlyer())
    q_ref = _posture(model, profile)
    sensors = profile.sensors
    sensor_frames = (
        (sensors.imu, *sensors.force_torque.values(), *sensors.wrists.values())
        if sensors is not None
        else ()
    )
    for spec in (
        *profile.frames.values(),
        *(c.as_frame() for c in profile.cameras.values()),
        *sensor_frames,
    ):
        _add_frame(model, spec)
    return RobotModel(profile, model, q_ref)


def _posture(model: pin.Model, profile: RobotProfile) -> np.ndarray:
    """The configuration (nq,) runs start in: the SRDF's named posture, or the profile's joint
    positions (the others at 0, or at the nearer limit when 0 is outside it), the base at the
    origin."""
    posture, srdf = profile.model.posture, profile.model.srdf_path()
    if isinstance(posture, str):
        assert srdf is not None  # the profile's loader refuses a named posture without an SRDF
        pin.loadReferenceConfigurations(model, str(srdf), False)
        if posture not in model.referenceConfigurations:
            raise ProfileError(
                f"{srdf} has no posture {posture!r}; "
                f"it has: {', '.join(k for k in model.referenceConfigurations)}"
            )
        return np.array(model.referenceConfigurations[posture], dtype=float)
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    q[7:] = np.clip(q[7:], lo[7:], hi[7:])
    for joint, value in posture.items():
        if not model.existJointName(joint) or model.joints[model.getJointId(joint)].nq != 1:
            raise ProfileError(
                f"{profile.path}: model.posture names {joint!r}, not a 1-DoF joint of the URDF"
            )
        i = model.joints[model.getJointId(joint)].idx_q
        if not lo[i] - 1e-9 <= value <= hi[i] + 1e-9:
            raise ProfileError(
                f"{profile.path}: model.posture puts {joint} at {value:g} rad, outside its "
                f"limits [{lo[i]:g}, {hi[i]:g}]"
            )
        q[i] = value
    return q


def _add_frame(model: pin.Model, spec: FrameSpec) -> None:
    if not model.existFrame(spec.parent):
        raise ProfileError(f"frame {spec.name!r}: parent {spec.parent!r} is not in the URDF")
    parent_id = model.getFrameId(spec.parent)
    parent = model.frames[parent_id]
    local = pin.SE3(pin.rpy.rpyToMatrix(*spec.rpy), np.array(spec.xyz))
    model.addFrame(
        pin.Frame(
            spec.name,
            parent.parentJoint,
            parent_id,
            parent.placement * local,
            pin.FrameType.OP_FRAME,
        )
    )
