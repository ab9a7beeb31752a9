"""The person's hand and forearm that hold an object, drawn for the video.

The person who moves an object (:mod:`runtime.sim.hand`) is a mocap body holding it through a
soft equality (:mod:`runtime.sim.props`); without a shape, the ball floats in the video. This
module gives that body a drawn hand: a palm under the ball, four fingers curled up its side
(below its equator, so the robot's gripper closes on a free upper half), a thumb, and a forearm
going down and away to where the person stands.

Drawn only, never simulated: every geom has no contacts (contype = conaffinity = 0) and no mass
(the body is a mocap body, moved by the simulation, not by forces), so a run's physics is the
same to the bit with or without the drawing (a test checks it). They are in their own geom group,
:data:`PERSON_GROUP`, which the external view draws and the robot's cameras do not (a deliberate
choice: the pixels the controller segments, and so every outcome, stay what they were before the
hand was drawn). When the person lets go, :func:`withdraw` moves the body out of sight.

Geometry, in the hand body's frame (its origin is the ball's centre, world-aligned axes): ``u``
is the horizontal direction from the ball towards the person, away from the robot's start at
the world origin (:func:`toward_person`), ``v = z × u`` across the hand, ``z`` up. Sizes are a
person's (m), whatever the ball's radius: the palm sits just under the ball.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

__all__ = [
    "PERSON_GROUP",
    "SKIN",
    "SLEEVE",
    "WITHDRAWN",
    "add_person_hand",
    "toward_person",
    "withdraw",
]

PERSON_GROUP = 4  # MuJoCo geom group of the drawn person: the external view's only
SKIN = (0.91, 0.72, 0.58, 1.0)  # hue ≈ 25°: far from the red the perception segments
SLEEVE = (0.25, 0.33, 0.45, 1.0)  # a shirt's sleeve where the forearm leaves the picture
WITHDRAWN = (0.0, 0.0, -10.0)  # m, world: below the floor, which hides it from every camera

_PALM = (0.045, 0.040, 0.012)  # m, half sizes of the palm's ellipsoid (along u, v, z)
_FINGER_RADIUS = 0.0085  # m
_FINGERS = (-0.027, -0.009, 0.009, 0.027)  # m, where each finger leaves the palm, along v
_FOREARM = 0.30  # m, wrist to elbow
_FOREARM_RADIUS = 0.026  # m
_FOREARM_DROP = math.radians(35.0)  # the forearm's angle below the horizontal, to the elbow


def toward_person(position: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Horizontal unit vector (3,) from an object at ``position`` (m, world) towards the person
    holding it: away from the world origin, where the robot starts (+x for an object above it)."""
    away = np.array([position[0], position[1], 0.0], dtype=float)
    norm = float(np.linalg.norm(away))
    return away / norm if norm > 1e-6 else np.array([1.0, 0.0, 0.0])


def add_person_hand(body: mujoco.MjsBody, radius: float, toward: np.ndarray) -> None:
    """Draw a hand holding a ball of ``radius`` (m) at ``body``'s origin, its forearm going
    towards ``toward`` (horizontal unit vector (3,), world) and down."""
    u = np.asarray(toward, dtype=float)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, u)
    palm = -(radius + _PALM[2]) * z + 0.01 * u  # the palm's centre: just under the ball
    ellipsoid = _geom(body, "palm", SKIN)
    ellipsoid.type = mujoco.mjtGeom.mjGEOM_ELLIPSOID
    ellipsoid.size = list(_PALM)
    ellipsoid.pos = list(palm)
    ellipsoid.quat = list(_quat(np.column_stack([u, v, z])))
    front = palm - 0.035 * u  # where the fingers leave the palm, on the robot's side
    for i, across in enumerate(_FINGERS):
        base = front + across * v
        knuckle = base - 0.028 * u + 0.018 * z
        tip = knuckle - 0.006 * u + 0.030 * z
        _capsule(body, f"finger{i}", base, knuckle, _FINGER_RADIUS)
        _capsule(body, f"finger{i}:tip", knuckle, tip, _FINGER_RADIUS * 0.9)
    thumb = palm + 0.015 * u + 0.036 * v
    _capsule(body, "thumb", thumb, thumb - 0.02 * u + 0.025 * v + 0.03 * z, _FINGER_RADIUS * 1.1)
    wrist = palm + 0.04 * u
    down = math.cos(_FOREARM_DROP) * u - math.sin(_FOREARM_DROP) * z
    elbow = wrist + _FOREARM * down
    _capsule(body, "forearm", wrist, elbow, _FOREARM_RADIUS)
    cuff = wrist + 0.6 * _FOREARM * down
    _capsule(body, "sleeve", cuff, elbow + 0.03 * down, _FOREARM_RADIUS * 1.25, SLEEVE)


def withdraw(data: mujoco.MjData, mocap: int) -> None:
    """The person's hand (mocap body ``mocap``) goes out of sight, once it has let go: its
    equality is off by then, so where it goes moves nothing."""
    data.mocap_pos[mocap] = WITHDRAWN


def _geom(
    body: mujoco.MjsBody, part: str, rgba: tuple[float, float, float, float]
) -> mujoco.MjsGeom:
    """A drawn-only geom of ``body``: no contacts, no mass, in :data:`PERSON_GROUP`."""
    geom = body.add_geom()
    geom.name = f"{body.name}:{part}"
    geom.contype = geom.conaffinity = 0
    geom.mass = geom.density = 0.0
    geom.group = PERSON_GROUP
    geom.rgba = list(rgba)
    return geom


def _capsule(
    body: mujoco.MjsBody,
    part: str,
    start: np.ndarray,
    end: np.ndarray,
    radius: float,
    rgba: tuple[float, float, float, float] = SKIN,
) -> None:
    geom = _geom(body, part, rgba)
    geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    geom.size = [radius, 0.0, 0.0]
    geom.fromto = [*start, *end]


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return q
