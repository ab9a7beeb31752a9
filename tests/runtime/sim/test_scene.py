"""The MuJoCo world built from the URDF: what touches what, where the soles and cameras are."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from runtime.robots.mujoco_model import JointMap
from runtime.sim.cameras import ExternalView
from runtime.sim.errors import SimulationError
from runtime.sim.objects import sphere
from runtime.sim.props import CONTACT_FLOOR, CONTACT_GRIP
from runtime.sim.scene import SceneConfig, build_scene
from runtime.sim.servos import profile_gains

TALOS_MASS = 90.272  # kg (example-robot-data 6.0.0)


@pytest.fixture(scope="module")
def scene(robot):
    return build_scene(robot.profile, [sphere("ball", 0.04, "red", (1.4, -0.35, 1.0), mass=0.1)])


@pytest.fixture(scope="module")
def half_sitting(scene, robot):
    data = mujoco.MjData(scene.model)
    JointMap.build(scene.model, list(robot.joints)).to_mujoco_qpos(robot.q_reference, data.qpos)
    mujoco.mj_kinematics(scene.model, data)
    return data


def test_dimensions_mass_and_physics(scene):
    m = scene.model
    # Pinocchio's 39/38 + 12 finger joints (6 per gripper) + the ball's free joint
    assert (m.nq, m.nv) == (39 + 12 + 7, 38 + 12 + 6)
    assert float(m.body_mass.sum()) == pytest.approx(TALOS_MASS + 0.1, abs=1e-3)
    assert m.opt.timestep == 0.001
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.nu == 32 and scene.actuated[:30] == scene.profile.joint_groups["controlled"]


def test_only_soles_touch_the_floor_and_only_grippers_touch_objects(scene, robot):
    m = scene.model
    floor, ball = m.geom("floor").id, m.geom("object:ball").id
    gripping_bodies = set()
    for g in range(m.ngeom):
        if g in (floor, ball):
            continue
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        body = m.body(m.geom_bodyid[g]).name
        touches_floor = bool(m.geom_contype[g] & m.geom_conaffinity[floor])
        touches_ball = bool(m.geom_contype[g] & m.geom_conaffinity[ball])
        assert touches_floor == name.startswith("sole:"), name
        assert not touches_ball or name.startswith("sole:") or "gripper" in body, body
        if touches_ball and "gripper" in body:
            gripping_bodies.add(body)
    # palm and the seven moving links of each gripper
    assert len(gripping_bodies) == 2 * 8
    assert m.geom_contype[ball] & CONTACT_FLOOR and m.geom_contype[ball] & CONTACT_GRIP


def test_sole_boxes_lie_on_the_floor_at_half_sitting(scene, robot, half_sitting):
    m, d = scene.model, half_sitting
    for side, foot in robot.profile.feet.items():
        g = m.geom(f"sole:{side}").id
        np.testing.assert_allclose(2 * m.geom_size[g, :2], foot.size)
        bottom = d.geom_xpos[g] - d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g, 2]
        sole = d.site_xpos[m.site(f"frame:{foot.frame}").id]
        np.testing.assert_allclose(bottom, sole, atol=1e-12)
        assert abs(sole[2]) < 1e-3


def test_cameras_agree_with_the_pinocchio_optical_frames(scene, robot, half_sitting):
    m, d = scene.model, half_sitting
    mujoco.mj_camlight(m, d)
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, robot.q_reference)
    for name, spec in robot.profile.cameras.items():
        cam = m.camera(name).id
        optical = data.oMf[robot.frame_id(name)]
        np.testing.assert_allclose(d.cam_xpos[cam], optical.translation, atol=1e-9)
        R = d.cam_xmat[cam].reshape(3, 3)  # MuJoCo: looks along −Z, Y up
        np.testing.assert_allclose(-R[:, 2], optical.rotation[:, 2], atol=1e-9)  # forward
        np.testing.assert_allclose(-R[:, 1], optical.rotation[:, 1], atol=1e-9)  # image down
        assert m.cam_fovy[cam] == pytest.approx(spec.fovy_deg)
        assert tuple(m.cam_resolution[cam]) == (spec.width, spec.height)


def test_external_camera_follows_the_robot_com(scene):
    m = scene.model
    cam = m.camera("external").id
    assert m.cam_mode[cam] == mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    assert m.cam_bodyid[cam] == m.body(scene.profile.model.base).id


def test_the_external_view_turns_to_either_side_of_the_robot():
    view = ExternalView(offset=(1.2, 3.4, 0.35))
    right = view.beside("right")
    assert right.offset == (1.2, -3.4, 0.35) and right.side == "right"
    assert right.beside("left") == view and view.beside("left") == view
    assert view.side == "left"


def test_servo_gains_come_from_the_effort_limits(scene):
    m = scene.model
    gains = profile_gains(scene.profile)
    for name, group, saturation in (
        ("leg_left_4_joint", "legs", gains["legs"].saturation),
        ("arm_right_2_joint", "arms", gains["arms"].saturation),
        ("gripper_right_joint", "grippers", gains["grippers"].saturation),
    ):
        a = m.actuator(name).id
        effort = m.actuator_forcerange[a, 1]
        assert effort == pytest.approx(m.jnt_actfrcrange[m.joint(name).id, 1])
        assert m.actuator_gainprm[a, 0] == pytest.approx(effort / saturation)
        assert -m.actuator_biasprm[a, 2] > 0  # damping from the damping ratio
        assert m.dof_armature[m.joint(name).dofadr[0]] == gains[group].armature
    assert m.actuator_forcerange[m.actuator("leg_left_4_joint").id, 1] == 300.0  # URDF knee


def test_objects_may_take_any_name_of_the_robot_or_the_scene(robot):
    names = ("floor", "world", "base_link", "torso_1_link")
    balls = [sphere(n, 0.04, "red", (1.0, 0.1 * i, 1.0)) for i, n in enumerate(names)]
    m = build_scene(robot.profile, balls).model
    for i, n in enumerate(names):
        assert m.body_pos[m.body(f"object:{n}").id][1] == pytest.approx(0.1 * i)
        assert m.geom(f"object:{n}").type == mujoco.mjtGeom.mjGEOM_SPHERE
    assert m.body("base_link").mass[0] > 10  # the robot's own base, untouched


def test_bad_scene_inputs_are_rejected(robot):
    ball = sphere("ball", 0.04, "red", (1.0, 0.0, 1.0))
    with pytest.raises(SimulationError, match="unique"):
        build_scene(robot.profile, [ball, ball])
    with pytest.raises(SimulationError, match="physics_dt"):
        build_scene(robot.profile, [], SceneConfig(physics_dt=0.01))
