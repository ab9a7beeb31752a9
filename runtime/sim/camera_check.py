"""A robot's cameras rendered at its initial posture, for ``sotlang robot check``.

Each image comes with what its pixels show, from MuJoCo's segmentation rendering (every pixel
labelled with the geom it shows, none for the background): the robot, the floor, or the sky.
A camera whose image is mostly robot looks back at the body; one that sees no floor at all looks
up or is mounted upside down.
"""

from __future__ import annotations

import numpy as np

from runtime.robots.model import RobotModel
from runtime.sim.render import ROBOT_STYLE, OffscreenRenderer
from runtime.sim.simulation import Simulation

__all__ = ["render_cameras"]


def render_cameras(robot: RobotModel) -> dict[str, tuple[np.ndarray, dict[str, float]]]:
    """camera -> (its image (h, w, 3) uint8 RGB, the fractions of pixels showing the
    ``robot``, the ``floor`` and the ``sky``), the robot standing at its reference posture."""
    sim = Simulation(robot, mode="kinematic", stabilizer=None)
    sim.reset()
    model, data = sim.world.model, sim.world.data
    world_geoms = np.array([g for g in range(model.ngeom) if model.geom_bodyid[g] == 0])
    renderer = OffscreenRenderer(model)
    out = {}
    try:
        for name, spec in robot.profile.cameras.items():
            camera = sim.world.cameras[name]
            image = renderer.render(data, camera, spec.width, spec.height, ROBOT_STYLE)
            geom = renderer.segment(data, camera, spec.width, spec.height)
            floor = np.isin(geom, world_geoms)
            n = float(geom.size)
            seen = {
                "floor": float(floor.sum()) / n,
                "robot": float(((geom >= 0) & ~floor).sum()) / n,
                "sky": float((geom < 0).sum()) / n,
            }
            out[name] = (image, seen)
    finally:
        renderer.close()
    return out
