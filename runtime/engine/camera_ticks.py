"""The stereo cameras at their rate: :class:`CameraTicks`.

On each camera tick (``camera ... at N Hz``) the cameras' poses are taken from the estimate
(the estimated base and the encoders through the robot model), the images from the robot port
(rendered later, in the camera worker, when there is one) and handed to the perception; every
control tick the perception then delivers the frames whose latency has passed and predicts.
The ``oracle`` perception gets, instead of images, the objects' true positions as the real
cameras see them, and the ``occlusion`` fault hides the objects where they truly are: both
read the backend's truth (:mod:`runtime.engine.backend`), never the controller.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor

import numpy as np

from runtime.engine.backend import Backend
from runtime.engine.frames import occlude
from runtime.engine.logrow import NAN2
from runtime.engine.plan import ObjectPlan
from runtime.faults import Faults
from runtime.perception import Perception
from runtime.perception.pinhole import CameraView
from runtime.port.protocol import RobotPort
from runtime.reports import channels as ch
from runtime.robots.profile import CameraSpec

__all__ = ["CameraTicks"]

Pose = tuple[np.ndarray, np.ndarray]  # rotation (3, 3) world <- frame, position (3,) m


class CameraTicks:
    """The capture schedule of ``cameras`` at ``rate`` (Hz), the perception it feeds, and the
    image points of the frames it delivers (:attr:`pixels`, the log's ``pixel/...``).

    ``pose(camera)`` is a camera's estimated pose now; ``executor`` renders and processes the
    frames beside the control loop (None: at capture). The first camera is the video's inset:
    :attr:`inset_image` is its image of the last frame delivered."""

    def __init__(
        self,
        cameras: Sequence[str],
        rate: float,
        specs: Mapping[str, CameraSpec],
        objects: Sequence[ObjectPlan],
        perception: Perception,
        port: RobotPort,
        backend: Backend,
        pose: Callable[[str], Pose],
        faults: Faults,
        executor: Executor | None,
    ) -> None:
        self.cameras = tuple(cameras)
        self.period = 1.0 / rate  # s
        self.specs = specs
        self.objects = tuple(objects)
        self.perception = perception
        self.port = port
        self.backend = backend
        self.pose = pose
        self.faults = faults
        self.executor = executor
        self.inset = self.cameras[0]  # the video's inset and the key frames' robot camera
        self.inset_image: np.ndarray | None = None  # its image of the last frame delivered
        self.pixels: dict[str, np.ndarray] = {}  # channel -> image point, of frames delivered now
        self._next = 0.0  # s, the next capture
        self._inset_images: dict[float, np.ndarray] = {}  # capture time -> image, until delivered
        self._delivered = -np.inf  # capture time of the last frame delivered

    def sense(self, t: float) -> None:
        """The control tick at ``t`` (s): capture a stereo frame on a camera tick, then let the
        perception deliver what is due and predict; :attr:`pixels` are then this tick's."""
        perception = self.perception
        if t + 1e-9 >= self._next:
            self._next += self.period
            self._capture(t)
        perception.predict(t)
        self.pixels = {}
        delivered = perception.last_delivered()
        if delivered is not None and delivered > self._delivered:
            self._delivered = delivered
            self.inset_image = self._inset_images.pop(delivered, self.inset_image)
            for old in [k for k in list(self._inset_images) if k < delivered]:
                del self._inset_images[old]
            self.pixels = {
                ch.pixel(cam, name): pixels.get(cam, NAN2)
                for name, pixels in perception.pixels().items()
                for cam in self.cameras
            }

    def _capture(self, t: float) -> None:
        """The camera tick at ``t``: the cameras' estimated poses now, the images from a
        snapshot of now; for the oracle, the objects' true positions as the cameras see them
        (:meth:`_apparent`)."""
        perception = self.perception
        poses = {cam: self.pose(cam) for cam in self.cameras}
        truth = {o.name: self.backend.object_position(o.name) for o in self.objects}
        hidden = tuple(truth) if self.faults.occluded(t) else ()
        specs, cameras = self.specs, self.cameras
        if not perception.needs_images:
            views = [CameraView(c, specs[c], *poses[c], None) for c in cameras]
            perception.observe(t, views, self._apparent(truth, poses), hidden)
            return
        images = self.port.capture(cameras).images

        def make_views() -> list[CameraView]:
            rendered = images()
            views = [CameraView(c, specs[c], *poses[c], rendered[c]) for c in cameras]
            if hidden:
                views = [occlude(view, self.objects, truth) for view in views]
            for view in views:
                if view.name == self.inset and view.image is not None:
                    self._inset_images[t] = view.image  # the video's inset, once delivered
            return views

        perception.observe(t, make_views, truth, hidden, executor=self.executor)

    def _apparent(
        self, truth: dict[str, np.ndarray], poses: dict[str, Pose]
    ) -> dict[str, np.ndarray]:
        """Where the oracle must put each object for its projection through the estimated
        camera pose (R̂, ĉ) to land where the real camera (R, c) sees it: p' = R̂·Rᵀ(p − c) + ĉ
        (the first camera's: the stereo pair rides on one link, so the estimate's error is one
        rigid motion for both)."""
        cam = self.cameras[0]
        R, c = self.backend.camera_frame(cam)
        R_est, c_est = poses[cam]
        A = R_est.dot(R.T)
        return {name: A.dot(p - c) + c_est for name, p in truth.items()}
