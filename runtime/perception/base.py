"""The interface both perceptions implement, and the pipeline they share after detection.

Per camera tick (30 Hz in the paper, §IV) the engine calls :meth:`Perception.observe` with the
capture time and the stereo pair (each :class:`CameraView` carrying its pose at capture time and,
for ``camera``, the rendered image); per control tick (200 Hz) it calls :meth:`Perception.predict`
and reads :meth:`Perception.estimate`. Between the two, for every frame:

    drop? (``drop_rate``)  →  detect (segmentation, or geometry for the oracle)
    → pixel noise (``pixel_sigma``)  →  stereo triangulation with covariance
    →  delay line (``latency``)  →  track (gating, Kalman update at the capture time)

An object the robot holds (:meth:`Perception.hold`, every control tick while a gripper holds
it) is estimated in the gripper's frame instead and carried with the hand
(:mod:`runtime.perception.held`); the frames then refine where in the hand it is, from both
cameras or from the one that still sees it. :meth:`Perception.release` hands it back to its
world track.

The paper runs vision and control as two loops, "a Kalman filter is used to synchronize the two
process loops" (§IV). So may this one: ``observe`` can take the views as a function that makes
them (renders the images) and an executor to run it in, with the detection and the
triangulation, while the control loop goes on. The frame reaches the filter ``latency`` after its
capture either way; :meth:`Perception.predict` waits for the work then if it is not done. All
random draws (drop, then the pixel noise of each object in each camera) happen in ``observe``, in
capture order, and the worker changes nothing but its own frame (the summary counts it when it is
delivered), so where the work runs never changes a result.

A subclass only implements :meth:`Perception.detect`; ``kind`` labels every estimate.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection, Mapping, Sequence
from concurrent.futures import Executor, Future
from functools import partial
from typing import Any, ClassVar

import numpy as np

from runtime.perception import kalman_kernel, stereo_kernel
from runtime.perception.deferred import construct, deferred_key
from runtime.perception.detection import Detection
from runtime.perception.errors import PerceptionError
from runtime.perception.estimate import ObjectEstimate, ObjectSpec
from runtime.perception.frame import Frame, monocular_points
from runtime.perception.held import HeldConfig, HeldObject, Pose
from runtime.perception.kalman import GaussianState
from runtime.perception.noise import DelayLine, PerceptionNoise
from runtime.perception.pinhole import CameraView
from runtime.perception.stats import FrameCounts
from runtime.perception.stereo import (
    StereoConfig,
    StereoPoint,
    triangulate,
)
from runtime.perception.track import Measurement, ObjectTrack, TrackerConfig

__all__ = ["Perception", "Views"]

_LATER_VELOCITY, _LATER_COVARIANCE = deferred_key("velocity"), deferred_key("covariance")

Views = Mapping[str, CameraView] | Sequence[CameraView]


class Perception(ABC):
    """Estimates of the objects' world positions from camera frames, at the control rate."""

    kind: ClassVar[str]
    needs_images: ClassVar[bool]  # whether the engine must render the cameras
    detector_sigma_px: ClassVar[float]  # the detector's own centroid error (px, per axis)

    def __init__(
        self,
        objects: Sequence[ObjectSpec],
        *,
        cameras: Sequence[str] = ("left", "right"),
        noise: PerceptionNoise | None = None,
        tracker: TrackerConfig | None = None,
        stereo: StereoConfig | None = None,
        t0: float = 0.0,
    ) -> None:
        names = [o.name for o in objects]
        if len(set(names)) != len(names):
            raise PerceptionError(f"{self.kind} perception: duplicate object names in {names}")
        if len(cameras) < 2:
            raise PerceptionError(f"{self.kind} perception needs two cameras, got {cameras!r}")
        self.objects: dict[str, ObjectSpec] = {o.name: o for o in objects}
        self.cameras = tuple(cameras)
        self.noise = noise or PerceptionNoise()
        self.tracker_config = tracker or TrackerConfig()
        self.stereo_config = stereo or StereoConfig()
        self.sigma_px = math.hypot(self.detector_sigma_px, self.noise.pixel_sigma)
        self._rng = np.random.default_rng(self.noise.seed)
        self._tracks = {
            o.name: ObjectTrack(self.tracker_config, _array(o.prior), t0) for o in objects
        }
        self._held: dict[str, HeldObject] = {}
        self.held_config = HeldConfig()
        self._queue: DelayLine[Frame | Future[Frame]] = DelayLine()
        self._latest: dict[str, Frame] = {}
        self._pixel_memo: dict[str, tuple[Frame | None, dict[str, np.ndarray]]] = {}
        self._now = t0
        self._last_capture = -math.inf
        self._delivered: float | None = None
        self.counts = FrameCounts(names)  # for the summary
        # the compiled triangulation and Kalman update loaded now, not at the first camera tick
        stereo_kernel.prepare_kernel()
        kalman_kernel.prepare_kernel()

    # --- what a subclass provides ----------------------------------------------------------
    @abstractmethod
    def detect(
        self, views: Sequence[CameraView], truth: Mapping[str, np.ndarray] | None
    ) -> dict[str, tuple[Detection, ...]]:
        """Each object's detection in each view (in the order of ``self.cameras``)."""

    # --- the engine's calls ----------------------------------------------------------------
    def observe(
        self,
        t: float,
        views: Views | Callable[[], Views],
        truth: Mapping[str, np.ndarray] | None = None,
        hidden: Collection[str] = (),
        *,
        executor: Executor | None = None,
    ) -> None:
        """A camera tick: the stereo pair captured at time ``t`` (s). ``truth`` maps object
        names to true world positions (3,) (the oracle's input; ``camera`` ignores it).
        ``hidden`` names objects occluded in this frame (an injected fault): they are not
        detected in any view, whatever the images show.

        ``views`` may be a function that returns them (it renders the images; it is not called
        for a dropped frame). With an ``executor`` (one worker: frames are processed in capture
        order), that function, the detection and the triangulation run there, and the frame
        is collected when it is due (``t + latency``)."""
        if t < self._last_capture or t < self._now:
            raise PerceptionError(
                f"{self.kind} perception: frame captured at t = {t!r} s arrives after "
                f"t = {max(self._last_capture, self._now)!r} s; time must not go backwards"
            )
        self._last_capture = t
        item: Frame | Future[Frame]
        dropped = self._rng.random() < self.noise.drop_rate
        self.counts.captured(dropped)
        if dropped:
            item = Frame(t, True)
        else:
            job = partial(self._process, t, views, truth, tuple(hidden), self._draw_noise())
            item = executor.submit(job) if executor is not None else job()
        self._queue.push(t + self.noise.latency, item)
        self.predict(t)

    def predict(self, t: float) -> None:
        """A control tick at time ``t`` (s): deliver the frames due by then, predict to ``t``."""
        if t < self._now:
            raise PerceptionError(
                f"{self.kind} perception: predict(t = {t!r} s) is before the current "
                f"t = {self._now!r} s"
            )
        self._now = t
        for item in self._queue.pop_ready(t):
            frame = item.result() if isinstance(item, Future) else item
            self._delivered = frame.t
            for name, track in self._tracks.items():
                point = frame.points.get(name)
                self.counts.delivered(name, frame.detections.get(name, ()), point)
                held = self._held.get(name)
                if held is not None:
                    self._deliver_held(name, held, frame, point)
                elif point is not None and point.ok:
                    track.deliver(self._measurement(name, frame.t, point), t)
                self._latest[name] = frame

    def hold(self, name: str, gripper: str, t: float, pose: Pose) -> None:
        """A control tick at ``t`` (s) at which ``gripper``, at world ``pose`` (rotation (3, 3),
        position (3,)), holds object ``name``: the first call starts carrying the estimate
        with the hand, from the track's estimate now (the gripper's centre if there is none,
        the other hand's estimate in a hand-over)."""
        held = self._held.get(name)
        if held is not None and held.gripper == gripper:
            held.carry(t, pose)
            return
        # a hand-over from the other gripper starts from the held estimate, else from the track
        state = held.at(t) if held is not None else self._track(name).at(t)
        if state is None:
            r = self.objects[name].radius
            state = GaussianState(t, np.concatenate([pose[1], np.zeros(3)]), r * r * np.eye(6))
        self._held[name] = HeldObject.grasped(gripper, state, pose, self.held_config)

    def release(self, name: str, t: float) -> None:
        """No gripper holds ``name`` any more at ``t`` (s): its world track restarts from the
        held estimate (velocity 0 ± the tracker's σ_v)."""
        held = self._held.pop(name, None)
        if held is not None:
            start = held.world_state(t, self.tracker_config.velocity_sigma)
            self._tracks[name].restart(start, max(held.last_seen, held.t0))

    def held(self) -> dict[str, str]:
        """The objects held now, with the gripper that holds each."""
        return {name: h.gripper for name, h in self._held.items()}

    def _deliver_held(
        self, name: str, held: HeldObject, frame: Frame, point: StereoPoint | None
    ) -> None:
        if point is not None and point.ok:
            outcome = held.point(frame.t, point.position, point.covariance)
        elif name in frame.monocular:
            view, uv = frame.monocular[name]
            outcome = held.pixel(frame.t, view, uv, self.sigma_px, self.objects[name].radius)
        else:
            return
        self.counts.held(name, outcome)

    def pending(self) -> int:
        """Frames captured and not yet delivered to the filter."""
        return len(self._queue)

    def last_delivered(self) -> float | None:
        """Capture time (s) of the last frame delivered to the filter (dropped or not), if any."""
        return self._delivered

    def _track(self, name: str) -> ObjectTrack:
        track = self._tracks.get(name)
        if track is None:
            raise PerceptionError(
                f"{self.kind} perception: unknown object {name!r}; objects: "
                f"{', '.join(self._tracks) or 'none'}"
            )
        return track

    def estimate(self, name: str) -> ObjectEstimate:
        """The estimate of object ``name`` at the current time (a prediction's covariance, a
        held object's velocity and covariance computed when first read:
        :mod:`runtime.perception.deferred`)."""
        track = self._tracks.get(name)
        if track is None:
            track = self._track(name)  # raises: an unknown name
        now = self._now
        held = self._held.get(name)
        frame = self._latest.get(name)
        state: dict[str, Any] = {  # the estimate's fields (runtime.perception.deferred)
            "kind": self.kind,
            "name": name,
            "t": now,
            "pixels": self._pixels(name, frame),
            "frame_t": frame.t if frame is not None else math.nan,
        }
        if held is not None:  # velocity and covariance computed when (if ever) read
            position, state[_LATER_VELOCITY], state[_LATER_COVARIANCE] = held.reading(now)
            state["position"] = position.copy()  # the held object keeps its own
            last_seen = held.last_seen
            seen = frame is not None and last_seen == frame.t  # its measurement was used
            status = "held"
        else:
            filtered, own, measured, last_seen, lost = track.reading(now)
            seen = frame is not None and last_seen == frame.t
            if filtered is None:
                status = "unseen"
            elif not measured:
                status = "prior"
            elif lost:
                status = "lost"
            else:
                status = "tracking" if seen else "coasting"
            if filtered is None:
                state["position"], state["velocity"] = np.full(3, np.nan), np.full(3, np.nan)
                state["covariance"] = np.full((6, 6), np.nan)
            elif own:  # the filter's own arrays: copies
                x = filtered.x
                state["position"], state["velocity"] = x[:3].copy(), x[3:].copy()
                state["covariance"] = filtered.P.copy()
            else:  # a prediction made for this call: nobody else holds its arrays
                x = filtered.x
                state["position"], state["velocity"] = x[:3], x[3:]
                state[_LATER_COVARIANCE] = lambda: filtered.P  # when (if ever) it is read
        state["status"], state["seen"], state["last_seen"] = status, seen, last_seen
        return construct(ObjectEstimate, state)

    def _pixels(self, name: str, frame: Frame | None) -> dict[str, np.ndarray]:
        """Camera -> the object's image point (2,) px in ``frame`` (NaN without a detection),
        read-only arrays made once per frame and object: every tick's estimate reads them."""
        kept = self._pixel_memo.get(name)
        if kept is not None and kept[0] is frame:
            return kept[1]
        dets = frame.detections.get(name) if frame is not None else None
        pixels = {}
        for i, c in enumerate(self.cameras):
            px = dets[i].pixel.copy() if dets is not None else np.full(2, np.nan)
            px.setflags(write=False)
            pixels[c] = px
        self._pixel_memo[name] = (frame, pixels)
        return pixels

    def estimates(self) -> dict[str, ObjectEstimate]:
        return {name: self.estimate(name) for name in self._tracks}

    def pixels(self) -> dict[str, Mapping[str, np.ndarray]]:
        """Object -> camera -> its image point (2,) px in the latest frame delivered (NaN
        without a detection): every estimate's ``pixels``, without making the estimates."""
        latest = self._latest
        return {name: self._pixels(name, latest.get(name)) for name in self._tracks}

    def summary(self) -> dict[str, Any]:
        """Counts for a run's summary, labelled with ``kind``."""
        return {
            "kind": self.kind,
            "frames": self.counts.frames,
            "dropped": self.counts.dropped,
            "noise": {
                "pixel_sigma_px": self.noise.pixel_sigma,
                "drop_rate": self.noise.drop_rate,
                "latency_s": self.noise.latency,
                "seed": self.noise.seed,
            },
            "objects": self.counts.objects({n: t.counts() for n, t in self._tracks.items()}),
        }

    # --- the shared pipeline ---------------------------------------------------------------
    def _ordered(self, views: Views) -> tuple[CameraView, ...]:
        if isinstance(views, list | tuple):  # the usual call, in order: no Mapping ABC check
            ordered = tuple(views)
            if tuple([v.name for v in ordered]) == self.cameras:
                return ordered
        by_name = dict(views) if isinstance(views, Mapping) else {v.name: v for v in views}
        missing = [c for c in self.cameras if c not in by_name]
        if missing:
            raise PerceptionError(
                f"{self.kind} perception: no view for camera(s) {missing}; got "
                f"{sorted(by_name)}, expected {list(self.cameras)}"
            )
        return tuple(by_name[c] for c in self.cameras)

    def _draw_noise(self) -> np.ndarray | None:
        """The pixel noise (objects, cameras, 2) of one frame, or None without noise; drawn for
        every object in every camera, seen or not, so that the random stream stays stable."""
        s = self.noise.pixel_sigma
        if s <= 0.0:
            return None
        return np.array([[self._rng.normal(0.0, s, 2) for _ in self.cameras] for _ in self.objects])

    def _process(
        self,
        t: float,
        views: Views | Callable[[], Views],
        truth: Mapping[str, np.ndarray] | None,
        hidden: tuple[str, ...],
        noise: np.ndarray | None,
    ) -> Frame:
        """One frame from capture to stereo points: render (when ``views`` is a function),
        detect, hide, add ``noise``, triangulate."""
        ordered = self._ordered(views() if callable(views) else views)
        found = self.detect(ordered, truth)
        for name in hidden:
            if name in found:
                found[name] = tuple(Detection.missing("occluded") for _ in ordered)
        if noise is not None:
            found = {
                name: tuple(
                    d.with_pixel(d.pixel + noise[i, c]) if d.ok else d
                    for c, d in enumerate(found[name])
                )
                for i, name in enumerate(self.objects)
            }
        points = {n: self._triangulate(n, ordered, d) for n, d in found.items()}
        return Frame(t, False, found, points, monocular_points(ordered, found))

    def _measurement(self, name: str, t: float, point: StereoPoint) -> Measurement:
        views = np.concatenate([v.packed for v in point.views])  # (15n,)
        return Measurement(
            t, point.position, point.covariance, views, self.objects[name].radius, self.sigma_px
        )

    def _triangulate(
        self, name: str, views: Sequence[CameraView], dets: tuple[Detection, ...]
    ) -> StereoPoint | None:
        if not all(d.ok for d in dets):
            return None
        return triangulate(
            views,
            [d.pixel for d in dets],
            self.objects[name].radius,
            self.sigma_px,
            self.stereo_config,
            [d.radius_px for d in dets],
        )


def _array(v: tuple[float, float, float] | None) -> np.ndarray | None:
    return None if v is None else np.asarray(v, dtype=float)
