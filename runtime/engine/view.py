"""Which side of the robot the video's camera looks at: the side of the hand that acts.

A camera on the robot's left does not see its right hand grasp: the body is in between. So the
external view (:class:`runtime.sim.ExternalView`) looks from the side of the frame the mission
*watches*:

1. the frame a ``view FRAME`` statement names (``MissionPlan.view``);
2. else the frame of the gripper the mission closes (the first ``close`` of its rules, then of
   its phases' entries): the hand that grasps;
3. else the frame of the first gripper a task names (a hand that reaches without grasping);
4. else none: the default view.

The side is where that frame is at the start, in the base's axes: left for y > 0, right for
y < 0. A frame within :data:`MIDLINE` of the sagittal plane (``head``, ``waist``) has no side,
and the view looks at the robot's left. The plan and the robot model are all this needs; the
frame is read at the posture the run starts in.

The camera stands ahead of the robot and to that side, a little above its centre of mass, at
:data:`FRAMING` times the CoM's height above the floor at the start: the robot fills about
two thirds of the image's height whatever its size, and a hand reaching ahead of the body is
seen from the front quarter, its gripper's opening towards the camera (Talos: 1.3 m ahead,
2.2 m aside, 0.6 m above a CoM at 0.88 m).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from runtime.engine.plan import MissionPlan
from runtime.errors import RuntimeFault
from runtime.robots.model import RobotModel
from runtime.rules.actions import Close
from runtime.sim import ExternalView
from runtime.sim.cameras import Side

__all__ = ["FRAMING", "MIDLINE", "external_view", "side_of", "watched_frame"]

MIDLINE = 0.01  # m: a frame this close to the robot's sagittal plane is on neither side
FRAMING = (
    1.5,
    2.5,
    0.7,
)  # the camera's offset from the CoM (ahead, to the left, up) in CoM heights


def watched_frame(plan: MissionPlan, robot: RobotModel) -> str | None:
    """The frame the external view watches (see the module docstring), or None."""
    profile = robot.profile
    if plan.view is not None:
        if plan.view not in profile.frames:
            raise RuntimeFault(
                f"view: unknown frame {plan.view!r}; frames of robot {profile.name!r}: "
                f"{', '.join(profile.frames)}"
            )
        return plan.view
    actions = [a for rule in plan.rules for a in rule.actions]
    actions += [a for phase in plan.phases.values() for a in phase.entry]
    for action in actions:
        if isinstance(action, Close) and action.gripper in profile.grippers:
            return profile.grippers[action.gripper].frame
    for task in plan.tasks.values():
        for value in task.args.values():
            if isinstance(value, str) and value in profile.grippers:
                return profile.grippers[value].frame
    return None


def side_of(robot: RobotModel, frame: str, q0: np.ndarray) -> Side | None:
    """The robot's side ``frame`` is on at the configuration ``q0`` (nq,), or None on its
    midline: the sign of the frame's y in the base's axes."""
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, q0)
    base = pin.XYZQUATToSE3(q0[:7])
    y = float(base.actInv(data.oMf[robot.frame_id(frame)].translation)[1])
    if abs(y) < MIDLINE:
        return None
    return "left" if y > 0.0 else "right"


def external_view(plan: MissionPlan, robot: RobotModel, q0: np.ndarray) -> ExternalView:
    """The video's view of a run of ``plan`` starting at ``q0`` (nq,), the robot standing on
    the floor (z = 0): :data:`FRAMING` from its CoM, on the side of the watched frame."""
    height = float(pin.centerOfMass(robot.model, robot.create_data(), q0)[2])
    view = ExternalView(offset=(FRAMING[0] * height, FRAMING[1] * height, FRAMING[2] * height))
    frame = watched_frame(plan, robot)
    side = side_of(robot, frame, q0) if frame is not None else None
    return view if side is None else view.beside(side)
