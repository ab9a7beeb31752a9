"""The test session's set-up: choose the off-screen OpenGL backend (EGL, else OSMesa) before any
test module imports MuJoCo, whose ``mujoco.Renderer`` binds the backend named by ``MUJOCO_GL``
when it is first imported (the perception tests render with it directly)."""

import contextlib

from runtime.errors import MissingDependencyError
from runtime.sim.gl import select_backend

with contextlib.suppress(MissingDependencyError):  # tests that render will say what is missing
    select_backend()
