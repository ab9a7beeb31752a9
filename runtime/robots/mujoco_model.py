"""The robot in MuJoCo, built from the same URDF as the Pinocchio model.

MuJoCo's URDF importer fuses a root link that has no joint into the world body, which would lose
Talos's 13.5 kg base link: the free joint is added to the base body in the :class:`mujoco.MjSpec`
before compiling. ``strippath`` is turned off because two meshes share a file name in different
folders (``gripper/base_link.STL`` and ``torso/base_link.STL``).

MuJoCo orders joints differently from Pinocchio; :class:`JointMap` converts between them. The free
joint's quaternion is (w, x, y, z) in MuJoCo and (x, y, z, w) in Pinocchio, and MuJoCo's free-joint
linear velocity is in the world frame where Pinocchio's is in the base frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from runtime.robots.profile import RobotProfile

__all__ = ["JointMap", "load_mujoco_spec"]

_COMPILER_TAG = (
    '<mujoco><compiler strippath="false" discardvisual="false" fusestatic="false"/></mujoco>'
)


def load_mujoco_spec(profile: RobotProfile) -> mujoco.MjSpec:
    """A MuJoCo spec of the robot alone (no floor, no actuators), with a free joint at its base."""
    text = profile.model.urdf_text()
    head_end = text.index(">", text.index("<robot")) + 1
    text = text[:head_end] + _COMPILER_TAG + text[head_end:]
    spec = mujoco.MjSpec.from_string(text)
    spec.strippath = False
    base = spec.body(profile.model.base)
    free = base.add_freejoint()
    free.name = "root_joint"
    return spec


@dataclass(frozen=True)
class JointMap:
    """Index maps between Pinocchio's (q, v) and MuJoCo's (qpos, qvel) for the robot's joints.

    ``qpos_of_q[i]`` is the MuJoCo qpos address of q[7 + i] in Pinocchio (likewise for velocities);
    the free joint is handled by :meth:`to_mujoco_qpos` and :meth:`from_mujoco_qpos`.
    """

    base_qpos: int
    base_qvel: int
    qpos_of_q: np.ndarray  # (nq - 7,) int
    qvel_of_v: np.ndarray  # (nv - 6,) int

    @staticmethod
    def build(mj_model: mujoco.MjModel, joint_names: list[str]) -> JointMap:
        """``joint_names``: Pinocchio's actuated joints in model order."""
        free = mj_model.joint("root_joint")
        qpos = [int(mj_model.joint(n).qposadr[0]) for n in joint_names]
        qvel = [int(mj_model.joint(n).dofadr[0]) for n in joint_names]
        return JointMap(
            int(free.qposadr[0]),
            int(free.dofadr[0]),
            np.array(qpos, dtype=int),
            np.array(qvel, dtype=int),
        )

    def to_mujoco_qpos(self, q: np.ndarray, qpos: np.ndarray) -> None:
        """Write Pinocchio configuration ``q`` (nq,) into MuJoCo ``qpos`` in place."""
        b = self.base_qpos
        qpos[b : b + 3] = q[:3]
        qpos[b + 3] = q[6]
        qpos[b + 4 : b + 7] = q[3:6]
        qpos[self.qpos_of_q] = q[7:]

    def from_mujoco_qpos(self, qpos: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (nq,) from MuJoCo ``qpos``."""
        b = self.base_qpos
        base = np.concatenate([qpos[b : b + 3], qpos[b + 4 : b + 7], qpos[b + 3 : b + 4]])
        return np.concatenate([base, qpos[self.qpos_of_q]])
