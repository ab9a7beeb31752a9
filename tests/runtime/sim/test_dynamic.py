"""Dynamic mode: Talos stands, keeps its balance while an arm waves, and really grasps a ball."""

import numpy as np
import pytest
from sim_helpers import grasp_point, half_sitting

from runtime.sim import Simulation, StillSpec, sphere

WEIGHT = 90.272 * 9.81  # N


def _inside_support(sim, point: np.ndarray, margin: float = 0.0) -> bool:
    """Whether ``point`` (x, y) is inside the rectangle around both soles (axis-aligned feet)."""
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for foot in sim.robot.profile.feet.values():
        c = sim.world.frame_pose(foot.frame).translation[:2]
        half = np.array(foot.size) / 2
        lo, hi = np.minimum(lo, c - half), np.maximum(hi, c + half)
    return bool(np.all(point >= lo + margin) and np.all(point <= hi - margin))


@pytest.mark.slow
def test_stands_ten_seconds_in_half_sitting_without_drifting(robot):
    sim = Simulation(robot, mode="dynamic")
    sim.reset()
    q = half_sitting(sim)
    start = sim.base_pose.translation.copy()
    settled = None
    for k in range(2000):  # 10 s at 200 Hz
        sim.step(q)
        if k == 199:
            settled = sim.base_pose.translation.copy()
    end = sim.base_pose.translation
    assert not sim.fell()
    assert np.linalg.norm(end - start) < 3e-3  # settling on the soles included
    assert np.linalg.norm(end - settled) < 0.5e-3  # from 1 s to 10 s: no drift
    feet = sim.foot_contacts()
    assert sum(c.normal for c in feet.values()) == pytest.approx(WEIGHT, rel=0.01)
    assert _inside_support(sim, sim.zmp()[:2], margin=0.05)
    assert np.linalg.norm(sim.zmp()[:2] - sim.com()[:2]) < 2e-3  # static: ZMP under the CoM


@pytest.mark.slow
def test_stands_while_an_arm_waves_through_its_range(robot):
    sim = Simulation(robot, mode="dynamic")
    sim.reset()
    q0 = half_sitting(sim)
    lo, hi = robot.position_limits
    arm = [sim.controlled.index(j) for j in robot.profile.joint_groups["right_arm"]]
    idx = sim.controlled_q[arm]
    mid, amp = (lo[idx] + hi[idx]) / 2, 0.4 * (hi[idx] - lo[idx])  # 80 % of each range
    worst_margin = np.inf
    seen = []
    for k in range(1600):  # 8 s, a 4 s period, joints out of phase
        t = (k + 1) * sim.control_dt
        q = q0.copy()
        wave = mid + amp * np.sin(2 * np.pi * t / 4.0 + np.arange(7))
        q[arm] = q0[arm] + min(1.0, t) * (wave - q0[arm])
        sim.step(q)
        seen.append(sim.q[idx])
        assert not sim.fell(), f"fell at t = {sim.t:.2f} s"
        zmp = sim.zmp()[:2]
        for m in (0.05, 0.04, 0.03, 0.02, 0.01, 0.0):
            if _inside_support(sim, zmp, margin=m):
                worst_margin = min(worst_margin, m)
                break
        else:
            worst_margin = -1.0
    assert worst_margin >= 0.02  # the ZMP stayed 2 cm inside the support rectangle
    covered = np.ptp(np.array(seen), axis=0) / (hi[idx] - lo[idx])
    assert np.all(covered > 0.6)  # each arm joint really swept most of its range


@pytest.mark.slow
def test_gripper_closes_on_the_ball_and_keeps_it_when_the_hand_lets_go(robot):
    ball = sphere("ball", 0.04, "red", tuple(grasp_point(robot)))
    sim = Simulation(robot, objects=[ball], motions={"ball": StillSpec()}, mode="dynamic")
    sim.reset()
    q = half_sitting(sim)
    for _ in range(20):
        sim.step(q)
    assert not sim.holding("right_gripper", "ball")
    assert sim.held_by_hand("ball")
    sim.close("right_gripper")
    for _ in range(200):  # up to 1 s
        sim.step(q)
        if sim.holding("right_gripper", "ball"):
            break
    assert sim.holding("right_gripper", "ball")
    assert not sim.held_by_hand("ball")  # the hand let go
    assert not sim.holding("left_gripper", "ball")
    grip = sim.world.frame_pose("right_gripper")
    in_grip = grip.actInv(sim.object_position("ball"))
    # lift the forearm for 1 s: the ball comes along
    elbow = sim.controlled.index("arm_right_4_joint")
    for k in range(200):
        q[elbow] = half_sitting(sim)[elbow] - 0.4 * min(1.0, (k + 1) / 100)
        sim.step(q)
    assert sim.holding("right_gripper", "ball")
    grip = sim.world.frame_pose("right_gripper")
    assert np.linalg.norm(grip.actInv(sim.object_position("ball")) - in_grip) < 0.01
    height = sim.object_position("ball")[2]
    sim.open("right_gripper")
    for _ in range(200):
        sim.step(q)
    assert not sim.holding("right_gripper", "ball")
    assert sim.object_position("ball")[2] < height - 0.2  # dropped


def test_same_seed_same_trajectory_bit_for_bit(robot):
    from runtime.sim import DriftSpec

    def run(sim: Simulation) -> np.ndarray:
        sim.reset()
        q = half_sitting(sim)
        out = []
        for k in range(100):
            q[sim.controlled.index("arm_left_1_joint")] += 0.002
            sim.step(q, grippers={"left_gripper": "close"} if k == 50 else None)
            out.append(np.concatenate([sim.q, sim.v, sim.object_position("ball")]))
        return np.array(out)

    def make() -> Simulation:
        ball = sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))
        return Simulation(robot, objects=[ball], motions={"ball": DriftSpec(0.02, 0.05)}, seed=7)

    a, b = make(), make()
    first = run(a)
    assert np.array_equal(first, run(b))
    assert np.array_equal(first, run(a))  # reset really resets
    assert not np.array_equal(first[:, -3:], first[0, -3:])  # the hand moved the ball
