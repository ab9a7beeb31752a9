"""The test session's set-up: choose the off-screen OpenGL backend (EGL, else OSMesa) once and
write it to ``MUJOCO_GL``, which the xdist workers and the subprocesses of the tests inherit. The
tests render through :mod:`runtime.sim.render`, which makes its contexts with that backend
explicitly (``mujoco.Renderer`` would bind whatever ``MUJOCO_GL`` said at ``import mujoco``).
The page tests' browser helper, ``chromium``, is put on the path."""

import contextlib
import sys
from pathlib import Path

from runtime.errors import MissingDependencyError
from runtime.sim.gl import select_backend

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import chromium`` (pages)

with contextlib.suppress(MissingDependencyError):  # tests that render will say what is missing
    select_backend()
