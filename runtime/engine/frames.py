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

__all__ = ["REPORTS_BACKLOG", "key_views", "occlude", "write_key_frames", "write_video_frame"]

REPORTS_BACKLOG = 4  # frames waiting in the reports worker, at most (each holds a snapshot)


def key_views(inset: str) -> tuple[str, str]:
    """The key frames' views: the external one and camera ``inset``, the first of the mission's
    perception (Talos's ``left``), which is also the video's inset."""
    return ("external", inset)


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
    camera: str,
) -> None:
    """Render a grabbed video frame and write it (in the reports worker's thread); the inset is
    ``camera``'s image rendered with it when none was delivered."""
    rendered = images()
    write(rendered["external"], inset if inset is not None else rendered[camera])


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
