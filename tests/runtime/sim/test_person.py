"""The person's drawn hand: in the external view, not in the robot's cameras, not in the physics."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import grasp_point, half_sitting

from runtime.engine.setup import initial_posture
from runtime.sim import DriftSpec, SceneConfig, Simulation, sphere
from runtime.sim.person import PERSON_GROUP, WITHDRAWN, toward_person
from runtime.sim.render import EXTERNAL_STYLE, ROBOT_STYLE


def _in_front_of_left_camera(robot, depth: float = 0.7) -> tuple[float, float, float]:
    """A point ``depth`` (m) ahead of the left camera at the start, a little below its axis:
    where the robot's camera would see the hand under the ball if it drew it."""
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, initial_posture(robot))
    return tuple(data.oMf[robot.frame_id("left")].act(np.array([0.0, 0.03, depth])))


def _sim(robot, person: bool, at, mode: str = "kinematic", **kwargs) -> Simulation:
    ball = sphere("ball", 0.04, "red", at)
    sim = Simulation(robot, objects=[ball], mode=mode, scene=SceneConfig(person=person), **kwargs)
    sim.reset()
    return sim


def _skin(image: np.ndarray) -> np.ndarray:
    """Pixels of the person's skin, however lit (shading scales R, G, B alike: G/R ≈ 0.79,
    B/R ≈ 0.64), and not the blends of the ball's red or the grippers' orange with the grey
    around them. Mask (H, W) bool."""
    rgb = image.astype(float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio_g, ratio_b = g / r, b / r
    return (
        (r > 60) & (g > b) & (ratio_g > 0.7) & (ratio_g < 0.9) & (ratio_b > 0.5) & (ratio_b < 0.7)
    )


def _near(mask: np.ndarray, pixel: np.ndarray, radius: float) -> int:
    """How many pixels of ``mask`` lie within ``radius`` px of ``pixel`` (u, v)."""
    v, u = np.indices(mask.shape)
    return int((mask & (np.hypot(u + 0.5 - pixel[0], v + 0.5 - pixel[1]) < radius)).sum())


def _pixel(p: np.ndarray, focal: float, width: int, height: int) -> np.ndarray:
    """The pinhole image (u, v) px of a point ``p`` (3,) of a camera's optical frame."""
    return np.array([width / 2 + focal * p[0] / p[2], height / 2 + focal * p[1] / p[2]])


def _external_pixel(sim: Simulation, point: np.ndarray) -> np.ndarray:
    """Where ``point`` (3,) world lands in the external view (u, v) px."""
    view = sim.scene.config.external
    w, h = view.resolution
    focal = (h / 2) / np.tan(np.radians(view.fovy_deg) / 2)
    return _pixel(sim.camera_pose("external").actInv(point), focal, w, h)


@pytest.fixture(scope="module")
def pair(robot):
    """The same scene with and without the drawn hand, the ball before the left camera."""
    at = _in_front_of_left_camera(robot)
    drawn, bare = _sim(robot, True, at), _sim(robot, False, at)
    yield drawn, bare
    drawn.close_renderer()
    bare.close_renderer()


def test_the_drawn_hand_touches_nothing_and_weighs_nothing(pair):
    drawn, bare = pair
    m = drawn.world.model
    person = np.flatnonzero(m.geom_group == PERSON_GROUP)
    assert len(person) >= 8  # palm, fingers, thumb, forearm
    assert not m.geom_contype[person].any() and not m.geom_conaffinity[person].any()
    assert set(m.geom_bodyid[person].tolist()) == {m.body("hand:ball").id}
    assert m.body_mocapid[m.body("hand:ball").id] >= 0  # moved by the simulation, not forces
    np.testing.assert_array_equal(m.body_mass, bare.world.model.body_mass)
    assert not (bare.world.model.geom_group == PERSON_GROUP).any()


def test_the_external_view_shows_the_hand_under_the_ball(pair):
    drawn, bare = pair
    ball = drawn.object_position("ball")
    pixel = _external_pixel(drawn, ball - np.array([0.0, 0.0, 0.05]))  # the palm, under it
    assert _near(_skin(drawn.render_external()), pixel, 40.0) > 30
    assert _near(_skin(bare.render_external()), pixel, 40.0) == 0


def test_the_robot_cameras_do_not_see_the_hand(pair):
    """Pixel for pixel the images of a ball held by an invisible hand: the controller's
    segmentation, and every outcome, are those of before the hand was drawn."""
    drawn, bare = pair
    spec = drawn.robot.profile.cameras["left"]
    palm = drawn.object_position("ball") - np.array([0.0, 0.0, 0.05])
    in_camera = drawn.camera_pose("left").actInv(palm)
    u, v = _pixel(in_camera, spec.focal_px, spec.width, spec.height)
    assert 0 <= u < spec.width and 0 <= v < spec.height  # the palm is in the camera's field
    for camera in drawn.robot.profile.cameras:
        np.testing.assert_array_equal(drawn.render(camera), bare.render(camera))
    seen = drawn.render("left", style=replace(ROBOT_STYLE, person=True))
    assert _near(_skin(seen), np.array([u, v]), 30.0) > 30  # what it would see, if it drew it


def test_the_forearm_reaches_from_where_the_person_stands():
    np.testing.assert_allclose(toward_person((1.4, -0.35, 1.0)), [0.970, -0.243, 0.0], atol=1e-3)
    np.testing.assert_array_equal(toward_person((0.0, 0.0, 1.0)), [1.0, 0.0, 0.0])


@pytest.mark.parametrize("mode", ["kinematic", "dynamic"])
def test_the_hand_goes_out_of_sight_when_the_person_lets_go(robot, mode):
    """The kinematic mode lets go when the gripper closes on the ball; the dynamic one when
    the grasp holds (:mod:`runtime.sim.grasp`, tested in test_dynamic): its release here."""
    sim = _sim(robot, True, tuple(grasp_point(robot)), mode=mode)
    mocap = sim.world.objects["ball"].mocap
    q = half_sitting(sim)
    sim.step(q)
    np.testing.assert_array_equal(sim.world.data.mocap_pos[mocap], sim.hand_position("ball"))
    palm = sim.object_position("ball") - np.array([0.0, 0.0, 0.05])
    assert _near(_skin(sim.render_external()), _external_pixel(sim, palm), 60.0) > 30
    if mode == "dynamic":
        sim.mode.release("ball")
    else:
        sim.close("right_gripper")
    for _ in range(100):
        sim.step(q)
        if not sim.held_by_hand("ball"):
            break
    sim.step(q)
    assert not sim.held_by_hand("ball")
    assert sim.world.data.mocap_pos[mocap].tolist() == list(WITHDRAWN)
    without = sim.render_external(style=replace(EXTERNAL_STYLE, person=False))
    np.testing.assert_array_equal(sim.render_external(), without)  # nothing of it is drawn
    sim.close_renderer()


def test_the_drawn_hand_changes_no_bit_of_the_physics(robot):
    """1 s of dynamic simulation, the hand moving the ball and letting go of it half-way:
    the robot's and the ball's trajectories are the same to the bit with and without it."""

    def run(person: bool) -> np.ndarray:
        ball = (1.4, -0.35, 1.0)
        sim = _sim(robot, person, ball, "dynamic", motions={"ball": DriftSpec(0.02, 0.05)}, seed=7)
        q = half_sitting(sim)
        wave = sim.controlled.index("arm_right_1_joint")
        out = []
        for k in range(200):
            q[wave] -= 0.002
            sim.step(q)
            if k == 100:
                sim.mode.release("ball")
            out.append(np.concatenate([sim.q, sim.v, sim.object_position("ball")]))
        return np.array(out)

    drawn = run(True)
    np.testing.assert_array_equal(drawn, run(False))
    assert not np.array_equal(drawn[0, -3:], drawn[-1, -3:])  # the ball moved, then fell
