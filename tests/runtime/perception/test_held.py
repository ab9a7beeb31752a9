"""A held object rides with the hand, and the cameras refine where in the hand it is."""

import math

import numpy as np
from scipy.spatial.transform import Rotation
from stereo_pair import stereo_pair

from runtime.perception import ObjectSpec, OraclePerception
from runtime.perception.held import HeldConfig, HeldObject
from runtime.perception.kalman import GaussianState

RADIUS = 0.04
P_IN_HAND = np.array([0.0, 0.02, -0.1])  # the ball's true position in the gripper frame, m


def _hand(t):
    """A gripper that walks forward at 0.25 m/s and turns about its own z, in front of the
    (static) stereo head of ``stereo_pair``: (rotation (3, 3), position (3,))."""
    R = Rotation.from_euler("z", 0.6 * math.sin(t)).as_matrix()
    o = np.array([0.9 + 0.1 * math.sin(0.7 * t), -0.1 + 0.05 * t, 1.35])
    return R, o


def _world(t, p_g=P_IN_HAND):
    R, o = _hand(t)
    return o + R @ p_g


def _held(offset, sigma=0.03, config=None):
    R, o = _hand(0.0)
    p = _world(0.0) + offset
    state = GaussianState(0.0, np.concatenate([p, np.zeros(3)]), sigma**2 * np.eye(6))
    return HeldObject.grasped("right_gripper", state, (R, o), config)


def test_the_estimate_follows_the_hand_with_its_velocity():
    held = _held(np.zeros(3))
    for k in range(1, 201):
        t = 0.005 * k
        held.carry(t, _hand(t))
        s = held.at(t)
        assert np.allclose(s.x[:3], _world(t), atol=1e-12)
    v = (_world(1.0) - _world(0.995)) / 0.005
    assert np.allclose(s.x[3:], v, atol=1e-9)
    R, _ = _hand(1.0)
    grown = held.P_g + held.config.slip_density * 1.0 * np.eye(3)
    assert np.allclose(R.T @ s.P[:3, :3] @ R, grown, atol=1e-12)


def test_one_camera_corrects_a_grip_offset_in_all_three_axes():
    """The camera sees the ball from the hand's changing poses: the lateral error goes at
    once, the depth error as the hand moves relative to the camera."""
    left = stereo_pair()["left"]
    offset = np.array([0.03, -0.02, 0.03])
    held = _held(offset, config=HeldConfig(slip_density=1e-6))  # a firm grip: no slip here
    errors = []
    for k in range(1, 601):  # 3 s at 200 Hz, a frame every 1/30 s
        t = 0.005 * k
        held.carry(t, _hand(t))
        if k % 7 == 0:
            assert left.visibility(_world(t), RADIUS) == "visible"
            uv = left.project(_world(t), RADIUS)
            assert held.pixel(t, left, uv, 1.0, RADIUS) == "monocular"
        errors.append(np.linalg.norm(held.p_g - P_IN_HAND))
    assert errors[0] > 0.04 and errors[-1] < 0.003
    assert np.linalg.eigvalsh(held.P_g).max() < 0.02**2


def test_a_stereo_point_is_a_linear_update_in_the_hand_frame():
    held = _held(np.array([0.02, 0.0, 0.0]))
    z = _world(0.0)
    assert held.point(0.0, z, 1e-6 * np.eye(3)) == "stereo"
    assert np.allclose(held.p_g, P_IN_HAND, atol=1e-4)
    assert held.last_seen == 0.0


def test_outliers_and_frames_before_the_grasp_are_only_counted():
    left = stereo_pair()["left"]
    held = _held(np.zeros(3), sigma=0.005)
    held.carry(0.1, _hand(0.1))
    before = held.p_g.copy()
    far = left.project(_world(0.1) + np.array([0.3, 0.0, 0.0]), RADIUS)
    assert held.pixel(0.1, left, far, 1.0, RADIUS) == "gated"
    assert held.pixel(-0.05, left, left.project(_world(0.0), RADIUS), 1.0, RADIUS) == (
        "before_grasp"
    )
    back = stereo_pair(head_rotation=Rotation.from_euler("z", math.pi).as_matrix())["left"]
    assert held.pixel(0.1, back, np.array([160.0, 120.0]), 1.0, RADIUS) == "behind"
    assert np.array_equal(held.p_g, before)
    assert held.counts["gated"] == 1 and held.counts["before_grasp"] == 1
    assert held.counts["behind"] == 1
    assert held.last_seen == -math.inf


def test_perception_carries_a_held_object_and_hands_it_back_on_release():
    views = stereo_pair()
    p = OraclePerception([ObjectSpec("ball", "red", RADIUS)])
    truth = _world(0.0)
    p.observe(0.0, views, {"ball": truth})
    p.predict(0.0)
    assert p.estimate("ball").status == "tracking"
    for k in range(1, 201):
        t = 0.005 * k
        if k % 7 == 0:
            p.observe(t, views, {"ball": _world(t)})
        p.predict(t)
        p.hold("ball", "right_gripper", t, _hand(t))
        est = p.estimate("ball")
        assert est.status == "held"
        assert np.linalg.norm(est.position - _world(t)) < 0.01
    assert p.held() == {"ball": "right_gripper"}
    counts = p.summary()["objects"]["ball"]["held"]
    assert counts["stereo"] > 20 and counts["gated"] == 0
    p.release("ball", 1.0)
    est = p.estimate("ball")
    assert p.held() == {} and est.status == "tracking"
    assert np.linalg.norm(est.position - _world(1.0)) < 0.01
    assert np.array_equal(est.velocity, np.zeros(3))


def test_a_hand_over_starts_from_the_held_estimate():
    views = stereo_pair()
    p = OraclePerception([ObjectSpec("ball", "red", RADIUS)])
    p.observe(0.0, views, {"ball": _world(0.0)})
    p.predict(0.0)
    p.hold("ball", "right_gripper", 0.0, _hand(0.0))
    for k in range(1, 41):  # carried 0.2 s away from where the world track last saw it
        p.predict(0.005 * k)
        p.hold("ball", "right_gripper", 0.005 * k, _hand(0.005 * k))
    R, o = _hand(0.2)
    other = (R, o + np.array([0.0, 0.1, 0.0]))  # the left hand, 10 cm beside
    p.hold("ball", "left_gripper", 0.2, other)
    assert p.held() == {"ball": "left_gripper"}
    assert np.linalg.norm(p.estimate("ball").position - _world(0.2)) < 1e-9


def test_the_estimate_is_the_matmul_formula_bit_for_bit():
    """at() is written with ndarray.dot: the numbers of o + R p_g, R P_g Rᵀ with @, exactly."""
    held = _held(np.array([0.01, -0.02, 0.005]))
    for k in range(1, 50):
        t = 0.005 * k
        held.carry(t, _hand(t))
        s = held.at(t + 0.002)
        (Rp, op), (R, o) = held._poses[-2], held._poses[-1]
        x = o + R @ held.p_g
        v = (x - (op + Rp @ held.p_g)) / (held._times[-1] - held._times[-2])
        grown = held.P_g + held.config.slip_density * max(t + 0.002 - held._t, 0.0) * np.eye(3)
        assert s.x[:3].tobytes() == x.tobytes() and s.x[3:].tobytes() == v.tobytes()
        assert s.P[:3, :3].tobytes() == (R @ grown @ R.T).tobytes()
        assert not s.P[3:].any() and not s.P[:, 3:].any()


def test_a_covariance_read_late_is_the_one_of_its_time():
    """at()'s covariance is computed when first read, from the operands of its own time: an
    update in between (a new P_g, a later grasp time) does not change it."""
    held = _held(np.array([0.02, 0.0, 0.0]))
    held.carry(0.01, _hand(0.01))
    s = held.at(0.01)
    R, P_g, t_g = held._poses[-1][0], held.P_g, held._t
    assert held.point(0.01, _world(0.01), 1e-6 * np.eye(3)) == "stereo"
    assert not np.array_equal(held.P_g, P_g)
    grown = P_g + held.config.slip_density * max(0.01 - t_g, 0.0) * np.eye(3)
    assert s.P[:3, :3].tobytes() == (R @ grown @ R.T).tobytes()
    assert "P" in vars(s)  # computed once, then kept


def test_reading_is_at_with_velocity_and_covariance_when_asked():
    """reading(t): at()'s position, and functions giving its velocity and covariance, bit for
    bit, even when called after the next tick or an update."""
    a, b = _held(np.array([0.01, 0.0, 0.0])), _held(np.array([0.01, 0.0, 0.0]))
    late = []
    for k in range(1, 20):
        t = 0.005 * k
        for held in (a, b):
            held.carry(t, _hand(t))
        s = a.at(t)
        position, velocity, covariance = b.reading(t)
        late.append((s, position.copy(), velocity, covariance))
        if k == 10:
            for held in (a, b):
                assert held.point(t, _world(t), 1e-6 * np.eye(3)) == "stereo"
    assert np.any(late[0][2]() != 0.0)  # a finite difference from the first tick on
    for s, position, velocity, covariance in late:
        assert s.x[:3].tobytes() == position.tobytes()
        assert s.x[3:].tobytes() == velocity().tobytes()
        assert s.P.tobytes() == covariance().tobytes()


def test_a_held_estimate_hands_out_a_copy_of_the_position():
    """Writing into an estimate's position cannot change the next tick's velocity."""
    perception = OraclePerception([ObjectSpec("ball", "red", RADIUS)])
    views = stereo_pair()
    perception.observe(0.0, views, {"ball": _world(0.0)})
    perception.hold("ball", "right_gripper", 0.0, _hand(0.0))
    twin = OraclePerception([ObjectSpec("ball", "red", RADIUS)])
    twin.observe(0.0, views, {"ball": _world(0.0)})
    twin.hold("ball", "right_gripper", 0.0, _hand(0.0))
    for k in range(1, 4):
        t = 0.005 * k
        for p in (perception, twin):
            p.predict(t)
            p.hold("ball", "right_gripper", t, _hand(t))
        e = perception.estimate("ball")
        e.position[:] = 0.0
        kept = twin.estimate("ball")
        assert e.status == "held" and e.velocity.tobytes() == kept.velocity.tobytes()
