"""Rendering: the backend choice, and the pinhole convention shared with perception.

A sphere of radius r centred at (X, Y, Z) in a camera's optical frame images as an ellipse
centred at (X, Y)·Z/(Z² − r²) in normalised coordinates (see :mod:`runtime.perception.pinhole`),
so at pixel (w/2 + f·x, h/2 + f·y), f = (h/2)/tan(fovy/2), (0, 0) the top-left image corner.
"""

import numpy as np
import pinocchio as pin
import pytest

from runtime.errors import MissingDependencyError
from runtime.sim import Simulation, gl, sphere
from runtime.sim.gl import select_backend

RADIUS = 0.04


@pytest.fixture(scope="module")
def sim(robot):
    s = Simulation(
        robot, objects=[sphere("ball", RADIUS, "red", (1.0, 0.0, 1.0))], mode="kinematic"
    )
    s.reset()
    yield s
    s.close_renderer()


def _red_centroid(image: np.ndarray) -> tuple[float, float]:
    """Centroid (u, v) in pixels of the red pixels (hue only, not brightness: the shading would
    bias a weighted centroid towards the light); pixel i spans [i, i+1)."""
    img = image.astype(float)
    weight = (img[:, :, 0] > 40.0) & (img[:, :, 0] > 2.0 * np.maximum(img[:, :, 1], img[:, :, 2]))
    v, u = np.indices(weight.shape)
    total = weight.sum()
    assert total > 0, "the ball is not in the image"
    return float((weight * (u + 0.5)).sum() / total), float((weight * (v + 0.5)).sum() / total)


def _put_ball(sim, camera: str, point: np.ndarray) -> None:
    sim.world.place_object("ball", sim.camera_pose(camera).act(point))
    sim.world.sync()


@pytest.mark.parametrize(
    "point",
    [(0.0, 0.0, 1.0), (0.2, 0.1, 1.2), (-0.3, -0.15, 1.5), (0.35, 0.2, 1.0), (0.05, -0.3, 2.0)],
)
def test_rendered_sphere_lands_where_the_pinhole_model_says(sim, point):
    spec = sim.robot.profile.cameras["left"]
    X, Y, Z = point
    _put_ball(sim, "left", np.array(point))
    image = sim.render("left")
    assert image.shape == (spec.height, spec.width, 3) and image.dtype == np.uint8
    s = Z / (Z * Z - RADIUS * RADIUS)
    expected = (spec.width / 2 + spec.focal_px * X * s, spec.height / 2 + spec.focal_px * Y * s)
    u, v = _red_centroid(image)
    assert abs(u - expected[0]) < 1.0 and abs(v - expected[1]) < 1.0, (u, v, expected)


def test_stereo_disparity_matches_the_baseline(sim):
    left, right = sim.robot.profile.cameras["left"], sim.robot.profile.cameras["right"]
    baseline = np.linalg.norm(np.subtract(left.xyz, right.xyz))
    _put_ball(sim, "left", np.array([0.1, 0.05, 1.5]))
    u_left, v_left = _red_centroid(sim.render("left"))
    u_right, v_right = _red_centroid(sim.render("right"))
    assert u_left - u_right == pytest.approx(left.focal_px * baseline / 1.5, abs=1.0)
    assert v_left == pytest.approx(v_right, abs=0.5)


def test_camera_pose_is_the_pinocchio_optical_frame(sim, robot):
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, sim.q)
    for camera in robot.profile.cameras:
        expected = data.oMf[robot.frame_id(camera)]
        pose = sim.camera_pose(camera)
        np.testing.assert_allclose(pose.translation, expected.translation, atol=1e-9)
        np.testing.assert_allclose(pose.rotation, expected.rotation, atol=1e-9)


def test_external_view_shows_the_robot(sim):
    w, h = sim.scene.config.external.resolution
    image = sim.render_external()
    assert image.shape == (h, w, 3)
    centre = image[h // 4 : 3 * h // 4, w // 3 : 2 * w // 3].astype(float)
    assert centre.std() > 20.0  # a robot, not an empty floor


def test_a_requested_backend_that_cannot_render_offscreen_is_refused(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "glx")
    select_backend.cache_clear()
    try:
        with pytest.raises(MissingDependencyError, match="use one of: egl, osmesa"):
            select_backend()
    finally:
        monkeypatch.undo()
        select_backend.cache_clear()


def test_backend_is_chosen_automatically_when_unset(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    select_backend.cache_clear()
    try:
        assert select_backend() in ("egl", "osmesa")
    finally:
        monkeypatch.undo()
        select_backend.cache_clear()


def test_a_prefetched_probe_chooses_the_same_backend(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    select_backend.cache_clear()
    try:
        chosen = select_backend()
        monkeypatch.delenv("MUJOCO_GL", raising=False)
        select_backend.cache_clear()
        gl.prefetch_backend()
        assert gl._PENDING  # running in the background
        gl.prefetch_backend()  # a second call starts no second probe
        assert len(gl._PENDING) == 1
        assert select_backend() == chosen and not gl._PENDING
        gl.prefetch_backend()  # a backend is chosen: nothing to probe
        assert not gl._PENDING
    finally:
        gl._end_probes()
        monkeypatch.undo()
        select_backend.cache_clear()


def test_a_snapshot_renders_later_what_the_cameras_saw_then(robot):
    s = Simulation(
        robot, objects=[sphere("ball", RADIUS, "red", (1.0, -0.2, 1.0))], mode="dynamic", seed=3
    )
    s.reset()
    q = s.q[s.controlled_q].copy()
    for _ in range(20):
        s.step(q)
    then = {"left": s.render("left"), "external": s.render_external()}
    snap = s.snapshot()
    q[s.controlled.index("head_1_joint")] += 0.3  # the head turns, the robot moves on
    for _ in range(20):
        s.step(q)
    assert not np.array_equal(s.render("left"), then["left"])
    assert np.array_equal(s.render("left", at=snap), then["left"])
    assert np.array_equal(s.render_external(at=snap), then["external"])
    s.close_renderer()
