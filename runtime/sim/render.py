"""Off-screen rendering of the scene's cameras into RGB images.

One OpenGL context and one MuJoCo render context per simulation serve every camera: the
off-screen buffer is as large as the largest camera, and each image is drawn in its own viewport
and read back (rows flipped from OpenGL's bottom-up order, so that row 0 is the top of the image,
as :mod:`runtime.sim.cameras` states). Lights cast no shadows; the robot's cameras also skip the
skybox and reflections (:data:`ROBOT_STYLE`), which costs 5-10× on a software renderer.

The person's drawn hand (:mod:`runtime.sim.person`) is in the external view only
(:data:`EXTERNAL_STYLE`): the robot's cameras see the object as they did before it was drawn.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from runtime.sim.gl import create_context
from runtime.sim.scene import COLLISION_GROUP, HIDDEN_GROUP, PERSON_GROUP

__all__ = ["EXTERNAL_STYLE", "ROBOT_STYLE", "OffscreenRenderer", "RenderStyle"]


@dataclass(frozen=True)
class RenderStyle:
    """Which costly effects a view draws, which meshes show the robot, and whether it shows
    the person's hand.

    ``detailed`` draws the URDF's visual meshes (159k triangles for Talos); otherwise its
    collision meshes (26k triangles, same shapes and colours at a glance), 2-3× cheaper.
    ``person`` draws the hand holding each object (:data:`~runtime.sim.scene.PERSON_GROUP`):
    for the video, not for the robot's cameras, whose images it would change.
    """

    skybox: bool = False
    reflection: bool = False
    shadow: bool = False
    detailed: bool = False
    person: bool = False


ROBOT_STYLE = RenderStyle()
EXTERNAL_STYLE = RenderStyle(skybox=True, person=True)
_VISUAL_GROUP = 1  # where MuJoCo's URDF importer puts the visual meshes


@contextlib.contextmanager
def _offscreen_size(model: mujoco.MjModel, width: int, height: int) -> Iterator[None]:
    """The model's off-screen buffer size set to (width, height) for the block."""
    with _SIZE_LOCK:
        saved = int(model.vis.global_.offwidth), int(model.vis.global_.offheight)
        model.vis.global_.offwidth, model.vis.global_.offheight = width, height
        try:
            yield
        finally:
            model.vis.global_.offwidth, model.vis.global_.offheight = saved


_SIZE_LOCK = threading.Lock()


class OffscreenRenderer:
    """Renders ``model``'s cameras from an :class:`mujoco.MjData` into (H, W, 3) uint8 arrays."""

    def __init__(
        self,
        model: mujoco.MjModel,
        max_geom: int = 2000,
        size: tuple[int, int] | None = None,
    ) -> None:
        """``size`` (width, height) of the off-screen buffer: the model's ``offwidth`` and
        ``offheight`` by default (large enough for every camera); a renderer that draws only
        smaller images gets a smaller buffer, 13 % cheaper per 320×240 frame with its 4×
        multisampling, and the same pixels. (MuJoCo reads the size from the model when the
        context is made: it is set on the model for that instant and restored.)"""
        self._model = model
        width, height = size or (int(model.vis.global_.offwidth), int(model.vis.global_.offheight))
        self._gl = create_context(width, height)
        with _offscreen_size(model, width, height):
            self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=max_geom)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._buffers: dict[tuple[int, int], np.ndarray] = {}

    def render(
        self, data: mujoco.MjData, camera_id: int, width: int, height: int, style: RenderStyle
    ) -> np.ndarray:
        """The image (height, width, 3) uint8 of camera ``camera_id``; row 0 is the top."""
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        groups = self._option.geomgroup
        groups[_VISUAL_GROUP] = style.detailed
        groups[COLLISION_GROUP] = not style.detailed
        groups[HIDDEN_GROUP] = False
        groups[PERSON_GROUP] = style.person
        self._update_scene(data)
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = style.skybox
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = style.reflection
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = style.shadow
        rect = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(rect, self._scene, self._context)
        buffer = self._buffers.get((width, height))
        if buffer is None:
            buffer = self._buffers[(width, height)] = np.empty((height, width, 3), np.uint8)
        mujoco.mjr_readPixels(buffer, None, rect, self._context)
        return np.flipud(buffer).copy()

    def segment(self, data: mujoco.MjData, camera_id: int, width: int, height: int) -> np.ndarray:
        """Which geom each pixel of camera ``camera_id`` shows: (height, width) int, -1 for the
        background (MuJoCo's segmentation rendering: each geom drawn in a colour that encodes
        its index in the scene, without lighting)."""
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        self._update_scene(data)
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            rect = mujoco.MjrRect(0, 0, width, height)
            mujoco.mjr_render(rect, self._scene, self._context)
            rgb = np.empty((height, width, 3), np.uint8)
            mujoco.mjr_readPixels(rgb, None, rect, self._context)
        finally:
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = False
            flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = False
        rgb = np.flipud(rgb).astype(np.int64)
        segid = rgb[:, :, 0] + (rgb[:, :, 1] << 8) + (rgb[:, :, 2] << 16) - 1  # -1: background
        geoms = np.full(self._scene.ngeom + 1, -1, dtype=np.int64)
        for i in range(self._scene.ngeom):
            g = self._scene.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                geoms[i] = g.objid
        return np.where((segid >= 0) & (segid < self._scene.ngeom), geoms[segid.clip(0)], -1)

    def _update_scene(self, data: mujoco.MjData) -> None:
        """The scene of ``data`` seen from the current camera, with the current options."""
        mujoco.mjv_updateScene(
            self._model,
            data,
            self._option,
            None,
            self._camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )

    def close(self) -> None:
        """Free the OpenGL resources (the renderer cannot be used afterwards)."""
        if self._gl is not None:
            self._context.free()
            self._gl.free()
            self._gl = None
