"""What the simulation's cameras see: their optical frames now, and images rendered on demand.

A mixin of :class:`~runtime.sim.simulation.Simulation` (its robot, world, scene and renderer):
the poses are read from MuJoCo's data (positions updated by each step), images are rendered
only when asked, from now or from a :class:`Snapshot` of an earlier instant.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from runtime.robots.model import RobotModel
from runtime.sim.cameras import optical_frame, optical_pose
from runtime.sim.errors import unknown_name
from runtime.sim.render import EXTERNAL_STYLE, ROBOT_STYLE, OffscreenRenderer, RenderStyle
from runtime.sim.scene import Scene
from runtime.sim.world import World

__all__ = ["CameraViews", "Snapshot"]


@dataclass(frozen=True)
class Snapshot:
    """The simulation's state at one instant (a copy of its ``mujoco.MjData``), for rendering
    later what the cameras saw then (:meth:`Simulation.snapshot`)."""

    data: mujoco.MjData


class CameraViews:
    """Camera poses and images of a simulation (the attributes below are the simulation's)."""

    robot: RobotModel
    world: World
    scene: Scene
    _renderer: OffscreenRenderer | None

    # -- cameras -----------------------------------------------------------------------------------
    def camera_pose(self, camera: str) -> pin.SE3:
        """World pose of ``camera``'s optical frame (Z forward, X right, Y down) now."""
        if camera not in self.robot.profile.cameras and camera != "external":
            raise unknown_name("camera", camera, [*self.robot.profile.cameras, "external"])
        return optical_pose(self.world.data, self.world.cameras[camera])

    def camera_frame(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`camera_pose` as new arrays (rotation (3, 3), position (3,) m), the same
        numbers without building a ``pin.SE3`` (5 µs; the engine asks for it every tick)."""
        if camera not in self.robot.profile.cameras and camera != "external":
            raise unknown_name("camera", camera, [*self.robot.profile.cameras, "external"])
        return optical_frame(self.world.data, self.world.cameras[camera])

    def render(
        self, camera: str, style: RenderStyle | None = None, at: Snapshot | None = None
    ) -> np.ndarray:
        """Image (height, width, 3) uint8 of a robot camera of the profile, now (or as it was
        at a :meth:`snapshot`).

        ``style`` defaults to :data:`runtime.sim.render.ROBOT_STYLE` (no skybox, reflections or
        shadows; the robot drawn with its collision meshes).
        """
        try:
            spec = self.robot.profile.cameras[camera]
        except KeyError:
            raise unknown_name("camera", camera, self.robot.profile.cameras) from None
        return self._render(camera, spec.width, spec.height, style or ROBOT_STYLE, at)

    def render_external(
        self, style: RenderStyle | None = None, at: Snapshot | None = None
    ) -> np.ndarray:
        """Image of the external camera that follows the robot (for the video), now (or at a
        :meth:`snapshot`)."""
        w, h = self.scene.config.external.resolution
        return self._render("external", w, h, style or EXTERNAL_STYLE, at)

    def snapshot(self) -> Snapshot:
        """The scene as it is now, to render later: :meth:`render` ``at`` it gives the images of
        now, pixel for pixel (a copy of MuJoCo's data, under 1 ms; a render costs 10-200 ms)."""
        return Snapshot(copy.copy(self.world.data))

    def _render(
        self, camera: str, width: int, height: int, style: RenderStyle, at: Snapshot | None
    ) -> np.ndarray:
        if self._renderer is None:
            self._renderer = OffscreenRenderer(self.world.model)
        cam = self.world.cameras[camera]
        data = self.world.data if at is None else at.data
        return self._renderer.render(data, cam, width, height, style)

    def close_renderer(self) -> None:
        """Free the OpenGL context, if one was made."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
