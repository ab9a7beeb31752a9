"""The test session's set-up: choose the off-screen OpenGL backend (EGL, else OSMesa) once and
write it to ``MUJOCO_GL``, which the xdist workers and the subprocesses of the tests inherit. The
tests render through :mod:`runtime.sim.render`, which makes its contexts with that backend
explicitly (``mujoco.Renderer`` would bind whatever ``MUJOCO_GL`` said at ``import mujoco``).
The page tests' browser helper, ``chromium``, is put on the path.

Hypothesis draws its examples at random on a developer's machine (new ones each run, to find
what the fixed ones miss) and the same ones in CI (``SOTLANG_HYPOTHESIS=ci``, set by
``.ci/run``): a landing is not decided by the draw of the day. A case a random draw finds
goes into the test as an ``@example``."""

import contextlib
import os
import sys
from pathlib import Path

from hypothesis import settings

from runtime.errors import MissingDependencyError
from runtime.sim.gl import select_backend

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import chromium`` (pages)

settings.register_profile("ci", derandomize=True)
settings.load_profile(os.environ.get("SOTLANG_HYPOTHESIS", "default"))

with contextlib.suppress(MissingDependencyError):  # tests that render will say what is missing
    select_backend()
