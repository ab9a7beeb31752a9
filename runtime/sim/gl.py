"""The off-screen OpenGL backend: EGL (Mesa's software renderer works on CPUs), else OSMesa.

``MUJOCO_GL`` set by the user is honoured (``egl`` or ``osmesa``). Otherwise each backend is tried
in a short child process (creating an 8×8 context), because PyOpenGL binds its platform on first
import and cannot switch afterwards: the first that works is written to ``MUJOCO_GL`` and
``PYOPENGL_PLATFORM`` before this process creates any context. Neither working raises
:class:`runtime.errors.MissingDependencyError` naming the Debian packages to install.

The child process takes about half a second (a Python start and ``import mujoco``):
:func:`prefetch_backend` starts it early, so that it runs while the scene and the walking pattern
are built, and :func:`select_backend` only collects its answer.
"""

from __future__ import annotations

import atexit
import importlib
import os
import subprocess
import sys
from functools import cache
from typing import Any

from runtime.errors import MissingDependencyError

__all__ = ["BACKENDS", "create_context", "gl_context_class", "prefetch_backend", "select_backend"]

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


_PENDING: dict[str, subprocess.Popen[str]] = {}  # probes started by prefetch_backend


def prefetch_backend() -> None:
    """Start probing the first backend in the background (a no-op when ``MUJOCO_GL`` is set, a
    backend was already selected, or a probe is running); :func:`select_backend` waits for it."""
    if os.environ.get("MUJOCO_GL", "").strip() or select_backend.cache_info().currsize:
        return
    name = next(iter(BACKENDS))
    if name not in _PENDING:
        _PENDING[name] = _start_probe(name)


def _start_probe(name: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", _PROBE, name],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _probe(name: str) -> tuple[int, str]:
    """(return code, stderr) of the probe of ``name``: the prefetched one, or a new one."""
    proc = _PENDING.pop(name, None) or _start_probe(name)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:  # as subprocess.run(timeout=60) does
        proc.kill()
        proc.communicate()
        raise
    return proc.returncode, err


@atexit.register
def _end_probes() -> None:
    """Probes nobody waited for (the process rendered nothing) are ended with it."""
    for proc in _PENDING.values():
        proc.kill()
        proc.communicate()
    _PENDING.clear()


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
        returncode, stderr = _probe(name)
        if returncode == 0:
            os.environ["MUJOCO_GL"] = name
            os.environ.setdefault("PYOPENGL_PLATFORM", name)
            return name
        lines = stderr.strip().splitlines()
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


def create_context(width: int, height: int) -> Any:
    """An off-screen OpenGL context of (width, height) pixels of the selected backend, current.

    A backend named by ``MUJOCO_GL`` is not probed first (the user chose it): when it cannot
    make a context (no display for EGL, a broken driver), whatever its platform raises is
    reported as what to install."""
    name = select_backend()
    context_class = gl_context_class()
    try:
        context = context_class(width, height)
        context.make_current()
    except Exception as exc:
        raise MissingDependencyError(
            f"cannot make an off-screen OpenGL context with the {name} backend "
            f"({type(exc).__name__}: {exc}); install {BACKENDS[name]}, or unset MUJOCO_GL to "
            f"let sotlang pick a backend that works, or run with perception 'oracle' and "
            f"without video"
        ) from exc
    return context
