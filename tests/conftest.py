"""The test session's set-up: choose the off-screen OpenGL backend (EGL, else OSMesa) once and
write it to ``MUJOCO_GL``, which the xdist workers and the subprocesses of the tests inherit. The
tests render through :mod:`runtime.sim.render`, which makes its contexts with that backend
explicitly (``mujoco.Renderer`` would bind whatever ``MUJOCO_GL`` said at ``import mujoco``)."""

import contextlib

from runtime.errors import MissingDependencyError
from runtime.sim.gl import select_backend

with contextlib.suppress(MissingDependencyError):  # tests that render will say what is missing
    select_backend()
