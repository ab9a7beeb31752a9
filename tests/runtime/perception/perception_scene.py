"""A small MuJoCo world for perception tests: coloured spheres on a grey floor, seen by the
profile's stereo pair (its baseline, mounted level) on a free-floating "head" (no robot).

MuJoCo cameras look along −Z with Y up; the optical frame (Z forward, X right, Y down) is that
frame turned by π about X: R_optical = R_mujoco · diag(1, −1, −1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from runtime.colors import NAMED_COLORS
from runtime.perception.pinhole import CameraView
from runtime.robots.profile import CameraSpec, load_profile
from runtime.sim.render import ROBOT_STYLE, OffscreenRenderer

FLIP = np.diag([1.0, -1.0, -1.0])  # MuJoCo camera frame <-> optical frame
# The profile pitches the cameras down on Talos's head (roll −90° − pitch about the head's x).
# This scene's head is the cameras' level carrier: the mount's pitch is taken out, so that a
# test aims the optical axes with the head's +X (``look_rotation``).
MOUNT_PITCH = -(load_profile("talos").cameras["left"].rpy[0] + math.pi / 2)
LEVEL = Rotation.from_euler("y", -MOUNT_PITCH).as_matrix()


@dataclass(frozen=True)
class Ball:
    name: str
    color: str
    radius: float
    position: tuple[float, float, float]


def look_rotation(forward: np.ndarray) -> np.ndarray:
    """Head orientation (3, 3) whose +X looks along ``forward`` with +Z as close to up."""
    x = forward / np.linalg.norm(forward)
    y = np.cross(np.array([0.0, 0.0, 1.0]), x)
    y /= np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


class StereoScene:
    """Spheres, an optional grey occluder plate, and the stereo pair on a mocap head."""

    def __init__(self, balls: Sequence[Ball], occluder: bool = False) -> None:
        profile = load_profile("talos")
        self.specs: dict[str, CameraSpec] = {n: profile.cameras[n] for n in ("left", "right")}
        spec = mujoco.MjSpec()
        spec.visual.quality.shadowsize = 0
        spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
        spec.visual.headlight.diffuse = [0.4, 0.4, 0.4]
        world = spec.worldbody
        floor = world.add_geom()
        floor.type = mujoco.mjtGeom.mjGEOM_PLANE
        floor.size = [10.0, 10.0, 0.1]
        floor.rgba = [0.5, 0.5, 0.5, 1.0]
        light = world.add_light()
        light.pos = [1.0, 0.0, 4.0]
        light.dir = [0.0, 0.0, -1.0]
        light.castshadow = False
        head = world.add_body()
        head.name = "head"
        head.mocap = True
        for name, cam in self.specs.items():
            c = head.add_camera()
            c.name = name
            c.pos = list(cam.xyz)
            r_head_optical = LEVEL @ Rotation.from_euler("xyz", cam.rpy).as_matrix()
            c.quat = _wxyz(r_head_optical @ FLIP)
            c.fovy = cam.fovy_deg
        self.balls = {b.name: b for b in balls}
        for b in balls:
            body = world.add_body()
            body.name = b.name
            body.mocap = True
            body.pos = list(b.position)
            g = body.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_SPHERE
            g.size = [b.radius, 0.0, 0.0]
            g.rgba = [*NAMED_COLORS[b.color].rgb, 1.0]
            g.contype = g.conaffinity = 0
        if occluder:
            body = world.add_body()
            body.name = "occluder"
            body.mocap = True
            body.pos = [0.0, 0.0, -5.0]
            g = body.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = [0.005, 0.15, 0.15]
            g.rgba = [0.45, 0.45, 0.47, 1.0]
            g.contype = g.conaffinity = 0
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        # the runtime's renderer and the robot cameras' style: its backend is chosen when it is
        # made (mujoco.Renderer's is bound by ``import mujoco``, too early under pytest -n 0)
        self.renderer = OffscreenRenderer(self.model, size=(320, 240))
        self.set_head(np.array([0.0, 0.0, 1.3]), np.eye(3))

    def _mocap(self, body: str) -> int:
        return int(self.model.body(body).mocapid[0])

    def set_head(self, position: np.ndarray, rotation: np.ndarray) -> None:
        i = self._mocap("head")
        self.data.mocap_pos[i] = position
        self.data.mocap_quat[i] = _wxyz(rotation)

    def set_ball(self, name: str, position: np.ndarray) -> None:
        self.data.mocap_pos[self._mocap(name)] = position

    def set_occluder(self, position: np.ndarray | None) -> None:
        i = self._mocap("occluder")
        self.data.mocap_pos[i] = np.array([0.0, 0.0, -5.0]) if position is None else position

    def ball_position(self, name: str) -> np.ndarray:
        return self.data.mocap_pos[self._mocap(name)].copy()

    def render(self) -> dict[str, CameraView]:
        """The stereo pair at the current poses, as the engine would pass it."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)
        views = {}
        for name, spec in self.specs.items():
            cam = self.model.camera(name).id
            rotation = self.data.cam_xmat[cam].reshape(3, 3) @ FLIP
            image = self.renderer.render(self.data, cam, spec.width, spec.height, ROBOT_STYLE)
            views[name] = CameraView(name, spec, rotation, self.data.cam_xpos[cam].copy(), image)
        return views

    def close(self) -> None:
        self.renderer.close()


def _wxyz(rotation: np.ndarray) -> list[float]:
    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return [w, x, y, z]


# --- a walking head and a drifting ball, at the control and camera rates ---------------------
CONTROL_DT = 0.005  # s, 200 Hz
CAMERA_HZ = 30.0


def ball_drift(t: float, start: np.ndarray) -> np.ndarray:
    """A smooth bounded drift (≈ 2 cm/s, within 5 cm of ``start``), as a hand would move it."""
    return start + np.array(
        [
            0.04 * math.sin(0.45 * t),
            0.05 * math.sin(0.35 * t + 1.0),
            0.02 * math.sin(0.6 * t + 2.0),
        ]
    )


def head_walk(
    t: float, target: np.ndarray, look_away: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Head pose of a robot walking forward at 0.2 m/s with sway, bob and a wobbling gaze.

    During ``look_away = (t0, t1)`` the gaze swings 2 m to the left and back (raised cosine),
    enough to lose the ball from both cameras for the middle of that window.
    """
    position = np.array(
        [0.2 * t, 0.025 * math.sin(2 * math.pi * 0.625 * t), 1.35 + 0.01 * math.sin(7.85 * t)]
    )
    gaze = target + np.array([0.0, 0.06 * math.sin(3.0 * t), 0.04 * math.sin(2.2 * t)])
    if look_away is not None and look_away[0] <= t < look_away[1]:
        phase = (t - look_away[0]) / (look_away[1] - look_away[0])
        gaze = gaze + np.array([0.0, 1.0 - math.cos(2.0 * math.pi * phase), 0.0])
    return position, look_rotation(gaze - position)


@dataclass
class Trace:
    """Per control tick: time, truth, estimate, status; per camera tick: the views' indices."""

    t: np.ndarray  # (T,)
    truth: np.ndarray  # (T, 3)
    estimate: np.ndarray  # (T, 3)
    truth_cam: np.ndarray  # (T, 3) in the left camera frame at that tick
    estimate_cam: np.ndarray  # (T, 3)
    covariance: np.ndarray  # (T, 6, 6)
    seen: np.ndarray  # (T,) bool
    status: list[str]
    camera_ticks: np.ndarray  # (F,) indices into t
    perception: object = None

    def error(self) -> np.ndarray:
        return np.linalg.norm(self.estimate - self.truth, axis=1)


def simulate(
    scene: StereoScene,
    perception,
    duration: float,
    ball_start: np.ndarray,
    occlude: tuple[float, float] | None = None,
    look_away: tuple[float, float] | None = None,
) -> Trace:
    """Run ``perception`` on ``scene`` for ``duration`` s: the head walks, the ball drifts.

    ``occlude = (t0, t1)`` puts a grey plate between the cameras and the ball from t0 to t1;
    ``look_away = (t0, t1)`` turns the head away from the ball and back (see :func:`head_walk`).
    """
    n = round(duration / CONTROL_DT)
    rows: dict[str, list] = {k: [] for k in ("t", "tr", "es", "trc", "esc", "P", "seen", "st")}
    cam_ticks = []
    for k in range(n):
        t = k * CONTROL_DT
        p_ball = ball_drift(t, ball_start)
        head_p, head_r = head_walk(t, ball_start, look_away)
        scene.set_head(head_p, head_r)
        scene.set_ball("ball", p_ball)
        camera_tick = (
            math.floor(k * CONTROL_DT * CAMERA_HZ + 1e-9)
            != math.floor((k - 1) * CONTROL_DT * CAMERA_HZ + 1e-9)
            or k == 0
        )
        if occlude is not None:
            on = occlude[0] <= t < occlude[1]
            plate = head_p + 0.6 * (p_ball - head_p) / np.linalg.norm(p_ball - head_p)
            scene.set_occluder(plate if on else None)
        if camera_tick:
            views = scene.render() if perception.needs_images else _pose_views(scene)
            perception.observe(t, views, {"ball": p_ball})
            cam_ticks.append(k)
        else:
            views = _pose_views(scene)
        perception.predict(t)
        est = perception.estimate("ball")
        left = views["left"]
        rows["t"].append(t)
        rows["tr"].append(p_ball)
        rows["es"].append(est.position)
        rows["trc"].append(left.to_camera(p_ball))
        rows["esc"].append(est.position_in(left.rotation, left.position))
        rows["P"].append(est.covariance)
        rows["seen"].append(est.seen)
        rows["st"].append(est.status)
    return Trace(
        np.array(rows["t"]),
        np.array(rows["tr"]),
        np.array(rows["es"]),
        np.array(rows["trc"]),
        np.array(rows["esc"]),
        np.array(rows["P"]),
        np.array(rows["seen"]),
        rows["st"],
        np.array(cam_ticks),
        perception,
    )


def _pose_views(scene: StereoScene) -> dict[str, CameraView]:
    """The camera poses without rendering (what the engine knows between camera ticks)."""
    mujoco.mj_kinematics(scene.model, scene.data)
    mujoco.mj_camlight(scene.model, scene.data)
    out = {}
    for name, spec in scene.specs.items():
        cam = scene.model.camera(name).id
        rotation = scene.data.cam_xmat[cam].reshape(3, 3) @ FLIP
        out[name] = CameraView(name, spec, rotation, scene.data.cam_xpos[cam].copy())
    return out
