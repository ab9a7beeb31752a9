"""The off-screen OpenGL backend: EGL (Mesa's software renderer works on CPUs), else OSMesa.

``MUJOCO_GL`` set by the user is honoured (``egl`` or ``osmesa``). Otherwise each backend is tried
in a short child process (creating an 8×8 context), because PyOpenGL binds its platform on first
import and cannot switch afterwards: the first that works is written to ``MUJOCO_GL`` and
``PYOPENGL_PLATFORM`` before this process creates any context. Neither working raises
:class:`runtime.errors.MissingDependencyError` naming the Debian packages to install.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from functools import cache
from typing import Any

from runtime.errors import MissingDependencyError

__all__ = ["BACKENDS", "gl_context_class", "select_backend"]

BACKENDS: dict[str, str] = {  # backend -> Debian package that provides it
    "egl": "libegl-mesa0 (and libegl1, libgl1-mesa-dri)",
    "osmesa": "libosmesa6",
}

_PROBE = (
    "import os, sys; os.environ['MUJOCO_GL'] = sys.argv[1]; "
    "os.environ['PYOPENGL_PLATFORM'] = sys.argv[1]; "
    "import importlib; m = importlib.import_module('mujoco.' + sys.argv[1]); "
    "c = m.GLContext(8, 8); c.make_current(); c.free()"
)


@cache
def select_backend() -> str:
    """The backend to render with (``egl`` or ``osmesa``); see the module docstring."""
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    if requested:
        if requested not in BACKENDS:
            raise MissingDependencyError(
                f"MUJOCO_GL={requested!r} cannot render off-screen here; "
                f"use one of: {', '.join(BACKENDS)}"
            )
        return requested
    failures = []
    for name in BACKENDS:
        probe = subprocess.run(
            [sys.executable, "-c", _PROBE, name], capture_output=True, text=True, timeout=60
        )
        if probe.returncode == 0:
            os.environ["MUJOCO_GL"] = name
            os.environ.setdefault("PYOPENGL_PLATFORM", name)
            return name
        lines = probe.stderr.strip().splitlines()
        failures.append(f"{name}: {lines[-1] if lines else 'failed'}")
    raise MissingDependencyError(
        "no off-screen OpenGL backend works ("
        + "; ".join(failures)
        + "). Install one: apt-get install "
        + " or ".join(BACKENDS.values())
        + ", or run with perception 'oracle' and without video"
    )


def gl_context_class() -> Any:
    """The ``GLContext`` class of the selected backend (``mujoco.egl`` or ``mujoco.osmesa``)."""
    name = select_backend()
    try:
        return importlib.import_module(f"mujoco.{name}").GLContext
    except ImportError as exc:
        raise MissingDependencyError(
            f"cannot load the {name} OpenGL backend ({exc}); install {BACKENDS[name]}, and leave "
            f"PYOPENGL_PLATFORM unset or equal to {name!r}"
        ) from exc
