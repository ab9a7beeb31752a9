"""Kinematic mode: references applied as they are, the support foot fixed, grasps attach."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from sim_helpers import grasp_point, half_sitting

from runtime.sim import Simulation, sphere
from runtime.sim.kinematic import FingerCoupling


@pytest.fixture
def sim(robot):
    ball = sphere("ball", 0.04, "red", tuple(grasp_point(robot)))
    s = Simulation(robot, objects=[ball], mode="kinematic")
    s.reset()
    return s


def _sole(sim, side: str) -> pin.SE3:
    return sim.world.frame_pose(sim.robot.profile.feet[side].frame)


def test_joint_references_are_applied_and_the_support_foot_stays(sim):
    q = half_sitting(sim)
    left = _sole(sim, "left")
    knee = sim.controlled.index("leg_right_4_joint")
    hip = sim.controlled.index("leg_left_3_joint")
    for _ in range(50):
        q[knee] += 0.01
        q[hip] -= 0.004
        sim.step(q, support="left", support_foot="left")
    np.testing.assert_allclose(sim.q[sim.controlled_q], q, atol=1e-12)
    now = _sole(sim, "left")
    np.testing.assert_allclose(now.translation, left.translation, atol=1e-9)
    np.testing.assert_allclose(now.rotation, left.rotation, atol=1e-9)
    assert not np.allclose(_sole(sim, "right").translation, _sole(sim, "left").translation)


def test_the_new_support_foot_is_anchored_where_it_is(sim):
    q = half_sitting(sim)
    knee = sim.controlled.index("leg_left_4_joint")
    sim.step(q, support_foot="left")
    right = _sole(sim, "right")
    for _ in range(20):
        q[knee] += 0.01
        sim.step(q, support="right", support_foot="right")
    np.testing.assert_allclose(_sole(sim, "right").translation, right.translation, atol=1e-9)


def test_velocity_is_the_change_over_the_tick(sim):
    q = half_sitting(sim)
    elbow = sim.controlled.index("arm_right_4_joint")
    q[elbow] -= 0.01
    sim.step(q)
    assert sim.v[sim.robot.joint("arm_right_4_joint").idx_v] == pytest.approx(-0.01 / 0.005)


def test_a_closing_gripper_attaches_the_ball_and_carries_it(sim):
    q = half_sitting(sim)
    sim.close("right_gripper")
    for _ in range(100):
        sim.step(q)
    assert sim.holding("right_gripper", "ball")
    gripper_q = sim.q[sim.robot.joint("gripper_right_joint").idx_q]
    assert -0.3 < gripper_q < -0.05  # stopped on the ball, far from fully closed (-1)
    in_grip = sim.world.frame_pose("right_gripper").actInv(sim.object_position("ball"))
    elbow = sim.controlled.index("arm_right_4_joint")
    for _ in range(60):
        q[elbow] -= 0.01
        sim.step(q)
    moved = sim.world.frame_pose("right_gripper").actInv(sim.object_position("ball"))
    np.testing.assert_allclose(moved, in_grip, atol=1e-9)
    assert not sim.held_by_hand("ball")
    sim.open("right_gripper")
    left_at = sim.object_position("ball")
    for _ in range(10):
        q[elbow] += 0.01
        sim.step(q)
    assert not sim.holding("right_gripper", "ball")
    np.testing.assert_array_equal(sim.object_position("ball"), left_at)  # stays where let go


def test_contacts_are_computed_while_a_gripper_closes_on_nothing(sim):
    """The grasp test is the only reader of a kinematic world's contacts: they are those of
    MuJoCo's collision pass while a gripper closes, and none otherwise."""
    q = half_sitting(sim)
    sim.step(q)
    assert sim.world.data.ncon == 0  # open grippers: nothing computed
    sim.close("right_gripper")
    touched = False
    for _ in range(200):  # the ball is held within 100 ticks (the test above)
        sim.step(q)
        if sim.holding("right_gripper", "ball"):
            break
        m, d = sim.world.model, sim.world.data
        check = mujoco.MjData(m)
        mujoco.mj_copyData(check, m, d)
        mujoco.mj_collision(m, check)
        assert check.ncon == d.ncon
        assert check.contact.geom[: d.ncon].tolist() == d.contact.geom[: d.ncon].tolist()
        touched |= d.ncon > 0
    assert touched and sim.holding("right_gripper", "ball")
    sim.step(q)
    assert sim.world.data.ncon == 0  # attached: no contact is read any more


def test_no_contact_forces_but_the_zmp_the_motion_needs(sim):
    q = half_sitting(sim)
    sim.step(q)
    sim.step(q)
    assert all(np.isnan(c.force).all() for c in sim.foot_contacts().values())
    np.testing.assert_allclose(sim.zmp()[:2], sim.com()[:2], atol=1e-9)  # at rest
    shoulder = sim.controlled.index("arm_right_1_joint")
    q[shoulder] += 0.02  # a sudden arm swing needs a moment from the floor: the ZMP moves
    sim.step(q)
    assert np.linalg.norm(sim.zmp()[:2] - sim.com()[:2]) > 0.01
    assert not sim.fell()


def _sequential_mimics(model, qpos):
    """The joint equalities applied one by one, in model order (what FingerCoupling replaces)."""
    for e in range(model.neq):
        if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
            a = model.jnt_qposadr[model.eq_obj1id[e]]
            b = model.jnt_qposadr[model.eq_obj2id[e]]
            qpos[a] = model.eq_data[e, 0] + model.eq_data[e, 1] * qpos[b]


def test_finger_coupling_equals_the_equalities_one_by_one(sim):
    model = sim.world.model
    coupling = FingerCoupling(model)
    assert coupling.driven.size >= 4 and not coupling.chained  # fingers follow their gripper
    rng = np.random.default_rng(0)
    for _ in range(20):
        qpos = rng.uniform(-1.0, 1.0, model.nq)
        expected = qpos.copy()
        _sequential_mimics(model, expected)
        coupling.apply(qpos)
        assert qpos.tobytes() == expected.tobytes()
    coupling.chained = True  # the ordered fallback gives the same here
    qpos = rng.uniform(-1.0, 1.0, model.nq)
    expected = qpos.copy()
    _sequential_mimics(model, expected)
    coupling.apply(qpos)
    assert qpos.tobytes() == expected.tobytes()


def test_fingers_follow_their_gripper_at_every_tick_and_after_a_reset(sim):
    """The coupling is applied again only when a driver moved: the fingers are still where
    the equalities put them, closing, held still, and after a reset."""
    model, qpos = sim.world.model, sim.world.data.qpos
    inputs = sim.mode._mimic_inputs
    assert inputs is not None and np.array_equal(
        sim.world.q_of_qpos[inputs], np.unique(sim.mode._mimic.driver)
    )

    def coupled() -> bool:
        expected = qpos.copy()
        _sequential_mimics(model, expected)
        return np.array_equal(qpos, expected)

    q = half_sitting(sim)
    sim.close("right_gripper")
    for _ in range(30):
        sim.step(q)
        assert coupled()
    sim.open("right_gripper")
    for _ in range(40):  # open again, then at rest
        sim.step(q)
        assert coupled()
    closing = sim.world.data.qpos.copy()
    sim.reset()
    assert coupled() and not np.array_equal(qpos, closing)


def test_objects_move_with_their_hand_unrotated_and_at_rest(sim):
    """After the first placement only the position is written: the rest stays as placed."""
    w = sim.world
    a, v = w.objects["ball"].qpos, w.objects["ball"].qvel
    w.data.qpos[a + 3 : a + 7] = [0.0, 1.0, 0.0, 0.0]  # as if something had turned it
    w.data.qvel[v : v + 6] = 1.0
    sim.reset()  # placed again: unrotated, at rest
    q = half_sitting(sim)
    for k in range(5):
        sim.step(q)
        t = (k + 1) * sim.control_dt
        assert np.array_equal(w.data.qpos[a : a + 3], sim.hands["ball"].position(t))
        assert w.data.qpos[a + 3 : a + 7].tolist() == [1.0, 0.0, 0.0, 0.0]
        assert not np.any(w.data.qvel[v : v + 6])
    w.position_views["ball"][:] = [0.1, 0.2, 0.3]  # a view of qpos
    assert w.object_position("ball").tolist() == [0.1, 0.2, 0.3]


def test_world_q_is_the_joint_maps_conversion(sim):
    rng = np.random.default_rng(5)
    world = sim.world
    for _ in range(20):
        world.data.qpos[:] = rng.normal(size=world.data.qpos.shape)
        q = world.q()
        assert q.tobytes() == world.joint_map.from_mujoco_qpos(world.data.qpos).tobytes()
        q[0] += 1.0  # a new array each time, not a view of qpos
        assert q.tobytes() != world.q().tobytes()


def test_world_set_q_writes_what_the_joint_map_writes(sim):
    rng = np.random.default_rng(6)
    world = sim.world
    for _ in range(20):
        start = rng.normal(size=world.data.qpos.shape)
        q = rng.normal(size=sim.robot.nq)
        expected = start.copy()
        world.joint_map.to_mujoco_qpos(q, expected)
        world.data.qpos[:] = start
        world.set_q(q)
        assert world.data.qpos.tobytes() == expected.tobytes()


def test_base_frame_is_the_base_pose(sim):
    sim.step(half_sitting(sim))
    rotation, position = sim.world.base_frame()
    pose = sim.world.base_pose()
    assert rotation.tobytes() == pose.rotation.tobytes()
    assert position.tobytes() == pose.translation.tobytes()


def test_a_frame_at_the_current_q_is_the_frames_forward_kinematics_one(sim):
    """_frame: ʷT_b · ᵇT_f from the tick's one forward kinematics (the base at the origin) is
    framesForwardKinematics' placement at q (to rounding), for the soles and the grip frames,
    after steps on either foot and after a reset."""
    mode, robot = sim.mode, sim.robot
    data = robot.create_data()
    q = half_sitting(sim)
    rng = np.random.default_rng(9)
    frames = [*mode.sole_frames.values(), *mode.grip_frames.values()]

    def check() -> None:
        pin.framesForwardKinematics(robot.model, data, mode.q)
        for fid in frames:
            got = mode._frame(fid).homogeneous
            np.testing.assert_allclose(got, data.oMf[fid].homogeneous, rtol=0, atol=1e-14)

    check()
    for foot in ("left", "left", "right", "right", "left"):
        q += 0.05 * rng.normal(size=q.shape)
        sim.step(q, support=foot, support_foot=foot)
        check()
    sim.reset(mode.q)
    check()


def test_the_zmp_is_the_matmul_formula_bit_for_bit(sim):
    """zmp() with ndarray.dot and float arithmetic: the numbers of R f_b, R n_b + p × f."""
    import pinocchio as pin

    q = half_sitting(sim)
    sim.step(q)
    q[sim.controlled.index("arm_right_1_joint")] += 0.02
    sim.step(q)
    mode = sim.mode
    wrench = pin.rnea(sim.robot.model, mode.pin_data, mode.q, mode.v, mode.a)[:6]
    base = pin.XYZQUATToSE3(mode.q[:7])
    f = base.rotation @ wrench[:3]
    n = base.rotation @ wrench[3:] + np.cross(base.translation, f)
    expected = np.array([-n[1] / f[2], n[0] / f[2], 0.0])
    assert sim.zmp().tobytes() == expected.tobytes()
