"""What the cameras and the reports see: occlusion painting, and the jobs of the reports worker.

The engine grabs snapshots of the scene (:class:`runtime.sim.camera_worker.CameraWorker`); the
functions here turn them into what the perception and the run directory receive, in whichever
thread runs them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from runtime.engine.plan import ObjectPlan
from runtime.perception.pinhole import CameraView

__all__ = ["KEY_VIEWS", "REPORTS_BACKLOG", "occlude", "write_key_frames", "write_video_frame"]

KEY_VIEWS = ("external", "left")  # the key frames' views; the video's without an inset
REPORTS_BACKLOG = 4  # frames waiting in the reports worker, at most (each holds a snapshot)


def write_key_frames(
    write: Callable[[str, dict[str, np.ndarray]], None],
    label: str,
    images: Callable[[], dict[str, np.ndarray]],
) -> None:
    """Render grabbed key frames and write them (in the reports worker's thread)."""
    write(label, images())


def write_video_frame(
    write: Callable[[np.ndarray, np.ndarray | None], None],
    images: Callable[[], dict[str, np.ndarray]],
    inset: np.ndarray | None,
) -> None:
    """Render a grabbed video frame and write it (in the reports worker's thread)."""
    rendered = images()
    write(rendered["external"], inset if inset is not None else rendered["left"])


def occlude(
    view: CameraView, objects: Sequence[ObjectPlan], truth: Mapping[str, np.ndarray]
) -> CameraView:
    """``view`` with a grey disc painted over each object's image (an occlusion fault)."""
    if view.image is None:
        return view
    import cv2

    image = view.image.copy()
    for obj in objects:
        centre = view.project(truth[obj.name], obj.radius)
        if not np.all(np.isfinite(centre)):
            continue
        depth = float(np.linalg.norm(view.to_camera(truth[obj.name])))
        r = 1.6 * view.focal_px * obj.radius / max(depth, obj.radius) + 3.0  # px, with margin
        cv2.circle(image, (int(centre[0]), int(centre[1])), int(r), (128, 128, 128), -1)
    return CameraView(view.name, view.spec, view.rotation, view.position, image)
