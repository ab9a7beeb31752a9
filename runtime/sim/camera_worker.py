"""The robot's cameras rendered in a thread of their own, beside the control loop.

The paper's robot runs vision at 30 Hz and control at 200 Hz as two loops (§IV). Here the
control loop takes a :meth:`CameraWorker.grab` at each camera tick — a snapshot of the scene
(a copy of MuJoCo's data, well under 1 ms) — and the images are rendered from it later, in the
worker's thread, with the worker's own OpenGL context (a context is current in one thread only).
MuJoCo's physics and render calls release the GIL, so on two cores the software renderer draws
the stereo pair (~10 ms) while the control loop steps the physics.

The worker has one thread: jobs run in the order they were submitted. A snapshot renders pixel
for pixel what the main renderer would have drawn at that instant (the same model and style).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from runtime.sim.errors import SimulationError
from runtime.sim.render import EXTERNAL_STYLE, ROBOT_STYLE, OffscreenRenderer, RenderStyle

if TYPE_CHECKING:
    from runtime.sim.simulation import Simulation

__all__ = ["CameraWorker", "Images"]

T = TypeVar("T")
Images = Callable[[], dict[str, np.ndarray]]  # call it in the worker's thread


class CameraWorker(Executor):
    """One thread, one OpenGL context: renders snapshots of ``sim``'s cameras (the robot's and
    the external view), and runs the jobs that use the images, in submission order."""

    def __init__(self, sim: Simulation, name: str = "cameras") -> None:
        self._sim = sim
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=name)
        self._renderer: OffscreenRenderer | None = None
        self._thread: threading.Thread | None = None
        self._size: tuple[int, int] | None = None  # off-screen buffer; the model's by default
        self._jobs: list[Future[Any]] = []  # submitted and not collected yet

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        """Run ``fn(*args, **kwargs)`` in the worker's thread (after the jobs before it).

        A job that failed raises its error here, at the next submit (or :meth:`throttle`), if
        nobody collected it."""
        self._collect()
        future = self._pool.submit(fn, *args, **kwargs)
        self._jobs.append(future)
        return future

    def throttle(self, limit: int) -> None:
        """Wait until fewer than ``limit`` jobs are unfinished (a bound on the snapshots held)."""
        while len(self._jobs) >= limit:
            self._jobs[0].result()
            self._collect()

    def _collect(self) -> None:
        """Forget the finished jobs; raise the first error among them."""
        done = [f for f in self._jobs if f.done()]
        self._jobs = [f for f in self._jobs if not f.done()]
        for future in done:
            error = None if future.cancelled() else future.exception()
            if error is not None:
                raise error

    def grab(self, cameras: Sequence[str]) -> Images:
        """Snapshot the scene now; returns the function that renders ``cameras`` from it
        (name -> (H, W, 3) uint8, row 0 at the top), to be called in the worker's thread.
        ``external`` is the video's view (its resolution and style), the others the robot's."""
        views = {cam: self._view(cam) for cam in cameras}
        snapshot = self._sim.snapshot()

        def render() -> dict[str, np.ndarray]:
            renderer = self._own_renderer()
            return {
                cam: renderer.render(snapshot.data, cam_id, width, height, style)
                for cam, (cam_id, width, height, style) in views.items()
            }

        return render

    def _view(self, camera: str) -> tuple[int, int, int, RenderStyle]:
        """(MuJoCo camera id, width, height, style) of ``camera``."""
        sim = self._sim
        if camera == "external":
            width, height = sim.scene.config.external.resolution
            return sim.world.cameras[camera], width, height, EXTERNAL_STYLE
        spec = sim.robot.profile.cameras[camera]
        return sim.world.cameras[camera], spec.width, spec.height, ROBOT_STYLE

    def _own_renderer(self) -> OffscreenRenderer:
        here = threading.current_thread()
        if self._thread is not None and here is not self._thread:
            raise SimulationError(
                f"CameraWorker: images rendered in thread {here.name!r}; its OpenGL context is "
                f"current in {self._thread.name!r} only (call grab()'s function through submit)"
            )
        if self._renderer is None:
            self._thread = here
            self._renderer = OffscreenRenderer(self._sim.world.model, size=self._size)
        return self._renderer

    def start(self, cameras: Sequence[str]) -> None:
        """Make the worker's OpenGL context now (the caller waits), with an off-screen buffer
        just large enough for ``cameras`` (the views its jobs will render)."""
        sizes = [self._view(cam)[1:3] for cam in cameras]
        self._size = (max(w for w, _ in sizes), max(h for _, h in sizes))
        self.submit(self._own_renderer).result()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Finish (or cancel) the jobs, free the OpenGL context in its thread, end the thread."""
        if cancel_futures:
            for future in self._jobs:
                future.cancel()  # those not started yet
        self._jobs = []  # the rest run first: the pool is FIFO, the context is freed after them
        if self._renderer is not None:
            renderer, self._renderer = self._renderer, None
            self._pool.submit(renderer.close)
        self._pool.shutdown(wait=wait)
