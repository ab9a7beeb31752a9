"""The simulation's camera views: optical frames read now, snapshots kept apart."""

import numpy as np
import pytest
from sim_helpers import half_sitting

from runtime.sim import Simulation, SimulationError, sphere
from runtime.sim.views import CameraViews, Snapshot


@pytest.fixture(scope="module")
def sim(robot):
    s = Simulation(
        robot, objects=[sphere("ball", 0.04, "red", (1.4, -0.35, 1.0))], mode="kinematic"
    )
    s.reset()
    return s


def test_camera_frame_is_the_camera_pose_and_follows_the_robot(sim):
    assert isinstance(sim, CameraViews)
    before = {cam: sim.camera_frame(cam) for cam in ("left", "right", "external")}
    for cam, (R, p) in before.items():
        pose = sim.camera_pose(cam)
        assert np.array_equal(R, pose.rotation) and np.array_equal(p, pose.translation)
    q = half_sitting(sim)
    q[sim.controlled.index("head_1_joint")] += 0.3
    sim.step(q)
    R, p = sim.camera_frame("left")
    assert not np.allclose(R, before["left"][0])  # the head turned: the camera with it
    with pytest.raises(SimulationError, match=r"unknown camera 'top'.*external, left, right"):
        sim.camera_frame("top")


def test_a_snapshot_is_a_copy_of_now(sim):
    snap = sim.snapshot()
    assert isinstance(snap, Snapshot) and snap.data is not sim.world.data
    kept = snap.data.qpos.copy()
    sim.step(half_sitting(sim) + 0.01)
    assert np.array_equal(snap.data.qpos, kept) and not np.array_equal(sim.world.data.qpos, kept)
