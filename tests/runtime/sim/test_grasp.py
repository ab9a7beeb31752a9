"""Grasp detection, and a grasp that holds a 0.1 kg, 4 cm ball while the arm swings at ~1 m/s."""

import math

import mujoco
import numpy as np
import pytest
from sim_helpers import grasp_point, half_sitting

from runtime.robots.profile import GripperJoint, GripperSpec
from runtime.sim import GraspCriteria, Simulation, StillSpec, sphere
from runtime.sim.grasp import GraspMonitor, GripperDrive, _clamp

SWING = {  # joint: (amplitude rad, frequency Hz): shoulder and elbow, out of phase
    "arm_right_1_joint": (0.25, 0.7),
    "arm_right_2_joint": (0.20, 0.55),
    "arm_right_4_joint": (0.30, 0.8),
}


# -- the monitor -----------------------------------------------------------------------------------
def test_holding_needs_a_firm_grip_for_the_settle_time():
    m = GraspMonitor(GraspCriteria(settle=0.1, loss=0.05))
    times = np.arange(0.0, 0.2, 0.005)
    states = [m.update(t, firm=True) for t in times]
    first = times[states.index(True)]
    assert first == pytest.approx(0.1)
    assert all(states[states.index(True) :])


def test_a_short_dip_is_not_a_release_but_a_lasting_one_is():
    m = GraspMonitor(GraspCriteria(settle=0.1, loss=0.05))
    t = 0.0
    for _ in range(30):
        t += 0.005
        m.update(t, firm=True)
    assert m.holding
    for _ in range(8):  # 40 ms without a firm grip: still holding
        t += 0.005
        assert m.update(t, firm=False)
    m.update(t + 0.005, firm=True)
    for _ in range(11):  # 55 ms: released
        t += 0.005
        m.update(t + 0.01, firm=False)
    assert not m.holding


def test_opening_ends_holding_at_once():
    m = GraspMonitor(GraspCriteria(settle=0.0))
    assert m.update(0.0, firm=True)
    assert not m.update(0.005, firm=True, closing=False)


def test_firm_needs_both_jaws_no_slip_and_the_object_in_the_hand():
    m = GraspMonitor(GraspCriteria(min_force=1.0, max_slip=0.03, reach=0.08))
    assert m.firm(5.0, 4.0, slip=0.0, distance=0.01)
    assert not m.firm(5.0, 0.5, slip=0.0, distance=0.01)  # one jaw only
    assert not m.firm(5.0, 4.0, slip=0.1, distance=0.01)  # sliding out
    assert not m.firm(5.0, 4.0, slip=0.0, distance=0.2)  # pressed by a fingertip, far out


# -- the grasp in the scene ------------------------------------------------------------------------
def test_a_4_cm_ball_passes_the_open_fingers_to_the_grip_centre(robot):
    """Along the gripper axis, from 10 cm out to the grip centre, the open fingers clear the ball's
    surface by at least 5 mm (the largest ball that passes is ≈ 4.5 cm in radius)."""
    sim = Simulation(
        robot, objects=[sphere("ball", 0.04, "red", (2.0, 0.0, 1.0))], mode="kinematic"
    )
    sim.reset()
    m, d = sim.world.model, sim.world.data
    ball = m.geom("object:ball").id
    fingers = list(sim.world.jaws["right_gripper"])
    frame = sim.world.frame_pose("right_gripper")
    fromto = np.zeros(6)
    for out in np.linspace(0.10, 0.0, 11):
        sim.world.place_object("ball", frame.translation + out * frame.rotation[:, 2])
        mujoco.mj_kinematics(m, d)
        gap = min(mujoco.mj_geomDistance(m, d, ball, g, 0.1, fromto) for g in fingers)
        assert gap > 0.005, f"{out:.2f} m out: {1e3 * gap:.1f} mm"


def _swing(sim: Simulation, seconds: float) -> dict[str, float]:
    """Swing shoulder and elbow; returns the worst ball offset (m) from its start in the grip
    frame, the peak gripper speed (m/s) and whether ``holding`` ever dropped."""
    q0 = half_sitting(sim)
    idx = {j: sim.controlled.index(j) for j in SWING}
    start = sim.world.frame_pose("right_gripper").actInv(sim.object_position("ball"))
    worst, speed, dropped = 0.0, 0.0, False
    before = sim.world.frame_pose("right_gripper").translation
    t0 = sim.t
    for _ in range(round(seconds / sim.control_dt)):
        t = sim.t - t0 + sim.control_dt
        ramp = 0.5 - 0.5 * np.cos(np.pi * min(1.0, t))
        q, qdot = q0.copy(), np.zeros_like(q0)
        for joint, (a, f) in SWING.items():
            w = 2 * np.pi * f
            q[idx[joint]] += ramp * a * np.sin(w * t)
            qdot[idx[joint]] = ramp * a * w * np.cos(w * t)
        sim.step(q, velocities=qdot)
        grip = sim.world.frame_pose("right_gripper")
        speed = max(speed, float(np.linalg.norm(grip.translation - before)) / sim.control_dt)
        before = grip.translation
        worst = max(worst, float(np.linalg.norm(grip.actInv(sim.object_position("ball")) - start)))
        dropped |= not sim.holding("right_gripper", "ball")
    return {"worst": worst, "speed": speed, "dropped": dropped}


@pytest.mark.slow
def test_the_ball_held_deep_stays_while_the_arm_swings(robot):
    ball = sphere("ball", 0.04, "red", tuple(grasp_point(robot)), mass=0.1)
    sim = Simulation(robot, objects=[ball], motions={"ball": StillSpec()}, mode="dynamic")
    sim.reset()
    q = half_sitting(sim)
    sim.close("right_gripper")
    for _ in range(120):  # 0.6 s
        sim.step(q)
        assert sim.held_by_hand("ball") or sim.holding("right_gripper", "ball")
    assert sim.holding("right_gripper", "ball") and not sim.held_by_hand("ball")
    # deep: the centre within 1 cm of the grip centre, not out at the fingertips
    in_grip = sim.world.frame_pose("right_gripper").actInv(sim.object_position("ball"))
    assert np.linalg.norm(in_grip) < 0.01
    for _ in range(40):  # the ball's weight now on the fingers
        sim.step(q)
    result = _swing(sim, 4.0)
    assert result["speed"] > 0.9  # m/s: the brief's arm speeds were reached
    assert not result["dropped"]
    assert result["worst"] < 0.01
    assert not sim.fell()


@pytest.mark.slow
def test_the_same_in_kinematic_mode(robot):
    ball = sphere("ball", 0.04, "red", tuple(grasp_point(robot)))
    sim = Simulation(robot, objects=[ball], mode="kinematic")
    sim.reset()
    q = half_sitting(sim)
    sim.close("right_gripper")
    for _ in range(100):
        sim.step(q)
    assert sim.holding("right_gripper", "ball") and not sim.held_by_hand("ball")
    result = _swing(sim, 4.0)
    assert result["speed"] > 0.9 and not result["dropped"]
    assert result["worst"] < 1e-9


def test_the_reference_clamp_follows_np_clip_to_the_sign_of_zero():
    values = [-0.0, 0.0, 1.0, -1.0, 0.5, 2.0, math.inf, -math.inf, math.nan]
    for x in values:
        for lo in values[:-1]:
            for hi in values[:-1]:
                want, got = float(np.clip(x, lo, hi)), _clamp(x, lo, hi)
                if math.isnan(want):
                    assert math.isnan(got)
                else:
                    assert (got, math.copysign(1.0, got)) == (want, math.copysign(1.0, want))


def test_the_gripper_drive_ramps_to_its_goal_and_stays_as_np_clip_makes_it():
    """advance(): reference += clip(goal − reference, −v·T, v·T) (np.clip's numbers), the same
    bits when it skips the step at the goal; a new command ramps from where it is set."""
    drive = GripperDrive(GripperSpec("g", (GripperJoint("j", 0.0, -1.0),), "f"), [1.0])
    reference, goal = 0.0, 0.0
    for k, duration in enumerate([0.005] * 250 + [0.003] * 200):
        if k == 20:
            drive.set("close")
            goal = -1.0
        if k == 300:
            drive.set("open", [-0.4])
            reference, goal = -0.4, 0.0
        step = 1.0 * duration
        reference += float(np.clip(goal - reference, -step, step))
        assert drive.advance(duration) == [reference]
    assert drive.references == [0.0] and drive.goals == [0.0]  # reopened: back at its goal


def test_a_hand_drives_each_joint_at_its_speed_and_holds_one_that_does_not_move():
    """Three joints: two at their own speeds (each stops at its goal), one held (open = closed)."""
    spec = GripperSpec(
        "hand",
        (GripperJoint("a", 0.0, 1.0), GripperJoint("b", 0.0, -0.5), GripperJoint("c", 0.3, 0.3)),
        "f",
    )
    drive = GripperDrive(spec, [2.0, 1.0, 5.0])
    drive.set("close", [0.0, 0.0, 0.3])
    for _ in range(100):
        drive.advance(0.005)
        a, b, c = drive.references
        assert 0.0 <= a <= 1.0 and -0.5 <= b <= 0.0 and c == 0.3
    assert drive.references == [1.0, -0.5, 0.3]  # 0.5 s: both at their closed positions
    drive.set("open")
    drive.advance(0.1)
    assert drive.references == pytest.approx([0.8, -0.4, 0.3])
