"""Running a checked mission: compile it, run it in simulation, report.

:func:`execute` receives a valid :class:`~sotlang.checked.CheckedMission` and the run options of
DESIGN.md §5.1, compiles it (:mod:`sotlang.compiler`), runs it with
:func:`runtime.engine.run_mission`, and returns the run summary (§5.3). Heavy imports (MuJoCo,
Pinocchio...) happen inside this function, never at module level, so that ``sotlang lint`` stays
fast.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime.choices import MODES, PERCEPTIONS, SOLVERS
from runtime.run_options import RunOptions
from sotlang.checked import CheckedMission
from sotlang.printable import printable
from sotlang.seed import MAX_SEED, parse_seed

if TYPE_CHECKING:
    from runtime.engine.plan import MissionPlan

__all__ = [
    "MAX_SEED",
    "MODES",
    "PERCEPTIONS",
    "SOLVERS",
    "RunOptions",
    "default_run_dir",
    "execute",
    "seed_argument",
]


def seed_argument(text: str) -> int:
    """``--seed N`` of ``run`` and ``sweep``: refused on the command line (exit 2) unless a
    whole number in [0, 2**63), read as the mission reads its ``seed`` (:mod:`sotlang.seed`)."""
    import argparse

    try:
        return parse_seed(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def default_run_dir(mission: str, root: Path = Path("runs")) -> Path:
    """``runs/<mission>-<date>-<time>``, with a numeric suffix if it already exists."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    out = root / f"{mission}-{stamp}"
    k = 1
    while out.exists():
        k += 1
        out = root / f"{mission}-{stamp}-{k}"
    return out


def import_mujoco() -> None:
    """``import mujoco``, which itself loads the OpenGL backend ``MUJOCO_GL`` names: a backend
    whose library is missing fails there with PyOpenGL's error (an AttributeError on a library
    it could not load), reported instead as what to install."""
    try:
        import mujoco  # noqa: F401
    except Exception as exc:
        requested = os.environ.get("MUJOCO_GL", "").strip()
        if not requested:
            raise
        from runtime.errors import MissingDependencyError

        raise MissingDependencyError(
            f"MuJoCo cannot load the OpenGL backend MUJOCO_GL={requested!r} "
            f"({type(exc).__name__}: {exc}); install it (egl: apt-get install libegl-mesa0 "
            f"libegl1 libgl1-mesa-dri; osmesa: apt-get install libosmesa6), or unset MUJOCO_GL "
            f"to let sotlang pick a backend that works"
        ) from exc


def execute(
    mission: CheckedMission,
    options: RunOptions,
    *,
    progress: bool | None = None,
    overrides: Mapping[str, str] | None = None,
) -> Mapping[str, object]:
    """Run ``mission`` and return its summary (``summary.json``'s content).

    ``options.out`` None: a new directory under ``runs/``. The run directory is claimed first
    (:func:`runtime.engine.recorder.claim_run_directory`), so that a bad ``--out`` (a file, a
    folder that cannot be written, one another run is writing, or one with files no run wrote)
    raises :class:`runtime.io.RunDirectoryError` before anything is compiled or run.
    ``progress`` shows the live line (None: on a terminal); ``overrides`` are the ``--set`` the
    mission was loaded with (a recording keeps them for ``sotlang replay``)."""
    import_mujoco()
    from runtime.engine.recorder import claim_run_directory

    out = options.out or default_run_dir(mission.name)
    with claim_run_directory(out):
        return _execute(mission, options, out, progress, overrides or {})


def _execute(
    mission: CheckedMission,
    options: RunOptions,
    out: Path,
    progress: bool | None,
    overrides: Mapping[str, str],
) -> Mapping[str, object]:
    from sotlang.compiler import compile_mission

    plan = compile_mission(mission)
    run_options = dataclasses.replace(
        options,
        out=out,
        view=options.view and _can_view(),
        mission_source=mission_source(mission, overrides),
    )
    return run_with_progress(plan, run_options, progress, mission.name)


def mission_source(mission: CheckedMission, overrides: Mapping[str, str]) -> dict[str, Any]:
    """What a recording keeps of the mission, for ``sotlang replay`` to compile it again: its
    name, path, text and ``--set`` overrides."""
    return {
        "name": mission.name,
        "path": mission.path,
        "text": mission.source,
        "overrides": dict(overrides),
    }


def run_with_progress(
    plan: MissionPlan, engine_options: RunOptions, progress: bool | None, name: str
) -> Mapping[str, object]:
    """:func:`runtime.engine.run_mission`, with the live progress line on a terminal."""
    from runtime.engine import run_mission
    from runtime.kernels import on_compile

    show = sys.stderr.isatty() if progress is None else progress
    with on_compile(_compiling_notice):
        if not show:
            return run_mission(plan, engine_options)
        with _ProgressDisplay(name, engine_options.mode, engine_options.perception) as bar:
            return run_mission(plan, engine_options, bar.update)


def _compiling_notice() -> None:
    """Said once, when a first run on this machine compiles the runtime's kernels."""
    print(
        "sotlang run: compiling the runtime's numeric kernels (numba) for this machine, once "
        "(about 40 s); later runs load them from the cache in about a second",
        file=sys.stderr,
        flush=True,
    )


def _can_view() -> bool:
    """Whether ``--view`` can open a window; if not, say so and run headless."""
    from runtime.engine.viewer import display_available

    if display_available():
        return True
    print(
        "sotlang run: --view needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
        "running headless — the run directory has the video and key frames",
        file=sys.stderr,
    )
    return False


class _ProgressDisplay:
    """A one-line live display on stderr: simulated time, real-time factor, current stack."""

    def __init__(self, mission: str, mode: str, perception: str) -> None:
        from rich.console import Console
        from rich.live import Live

        self.title = printable(f"{mission} [{mode}, {perception}]")
        self._live = Live(console=Console(stderr=True), refresh_per_second=4, transient=True)
        self.update: Callable[[Any], None] = self._update

    def _update(self, p: Any) -> None:
        stack = printable(" > ".join(p.stack) or "(empty)")
        self._live.update(  # the loop's factor, as summary.json's real_time_factor
            f"{self.title}  t = {p.t:6.2f} s  ×{p.real_time_factor:4.2f} real time (control "
            f"loop)  stack: {stack}"
        )

    def __enter__(self) -> _ProgressDisplay:
        self._live.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._live.__exit__(None, None, None)
