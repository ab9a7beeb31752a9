"""The camera worker: the robot's cameras rendered from snapshots in a thread of their own."""

import threading

import numpy as np
import pytest

from runtime.sim import Simulation, sphere
from runtime.sim.camera_worker import CameraWorker
from runtime.sim.errors import SimulationError


@pytest.fixture(scope="module")
def sim(robot):
    s = Simulation(robot, objects=[sphere("ball", 0.04, "red", (1.0, -0.2, 1.0))], mode="kinematic")
    s.reset()
    yield s
    s.close_renderer()


@pytest.mark.parametrize("started", [True, False])
def test_a_snapshot_renders_in_the_worker_what_the_cameras_saw_then(sim, started):
    """Pixel for pixel what the simulation's own renderer draws, also from the worker's
    smaller off-screen buffer (``start``: 320×240 instead of the model's 640×480)."""
    sim.world.place_object("ball", np.array([1.0, -0.2, 1.0]))
    sim.world.sync()
    worker = CameraWorker(sim)
    try:
        if started:
            worker.start(("left", "right"))
            assert worker._renderer is not None and worker._size == (320, 240)
        before = {cam: sim.render(cam) for cam in ("left", "right")}
        grabbed = worker.grab(("left", "right"))
        sim.world.place_object("ball", np.array([1.0, 0.3, 0.7]))  # the scene moves on
        sim.world.sync()
        moved = sim.render("left")
        images = worker.submit(grabbed).result(timeout=60)
        assert set(images) == {"left", "right"}
        for cam in ("left", "right"):
            assert images[cam].shape == (240, 320, 3) and images[cam].dtype == np.uint8
            assert np.array_equal(images[cam], before[cam]), cam  # pixel for pixel
        assert not np.array_equal(moved, before["left"])  # so the test can fail
    finally:
        worker.shutdown()


def test_jobs_run_in_submission_order_and_the_context_stays_in_its_thread(sim):
    worker = CameraWorker(sim)
    try:
        order: list[int] = []
        futures = [worker.submit(order.append, k) for k in range(5)]
        for f in futures:
            f.result(timeout=10)
        assert order == list(range(5))
        grabbed = worker.grab(("left",))
        worker.submit(grabbed).result(timeout=60)
        with pytest.raises(SimulationError, match="current in 'cameras"):
            grabbed()  # in the test's thread: the worker's OpenGL context is not current here
    finally:
        worker.shutdown()


def test_shutdown_cancels_what_has_not_started_and_frees_the_context(sim):
    worker = CameraWorker(sim)
    worker.submit(worker.grab(("left",))).result(timeout=60)
    release = threading.Event()
    busy = worker.submit(release.wait, 10)  # the worker is busy until released
    queued = [worker.submit(worker.grab(("left", "right"))) for _ in range(5)]
    threading.Timer(0.2, release.set).start()
    worker.shutdown(cancel_futures=True)
    assert busy.result() is True
    assert all(f.cancelled() for f in queued)
    assert worker._renderer is None
