"""How a mission is run (not what it says): simulation mode, perception, solver, outputs, limits.

The one definition of a run's options, for the command line, the language package's
:func:`sotlang.run` and the engine alike. Light on purpose: it imports the names of
:mod:`runtime.choices` and the faults' plain dataclasses, neither MuJoCo nor Pinocchio nor
numba, so ``sotlang`` validates a run's options before it loads any of them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from runtime.choices import DEFAULT_QP_SOLVER, MODES, PERCEPTIONS, SOLVERS
from runtime.errors import RuntimeFault
from runtime.faults import Faults

__all__ = [
    "DEFAULT_MAX_TIME",
    "MODES",
    "PERCEPTIONS",
    "SOLVERS",
    "OptionError",
    "RunOptions",
    "time_limit",
]

DEFAULT_MAX_TIME = 120.0
"""s: the time limit of a run whose mission sets none (outcome ``failure`` when it is reached
without a rule ending the mission); the final paragraph names it when it ends a run."""


class OptionError(RuntimeFault, ValueError):
    """A run option out of its range: the value, and what it may be (a caller's mistake)."""


@dataclass(frozen=True)
class RunOptions:
    """Options of one run.

    ``max_time`` (s) ends a mission that no rule has ended by then (outcome ``failure``); None:
    the mission's own ``limit``, else :data:`DEFAULT_MAX_TIME`, 120 s (:func:`time_limit`). A
    value given here overrides the mission's (as ``--set`` overrides a constant).
    ``video_fps`` is the rate of the external view in ``video.mp4``; ``video`` False skips it.
    ``seed`` overrides the mission's seed when given. ``faults`` are injected faults: camera frame
    drops, pixel noise, latency, occlusions, actuator noise, pushes (:mod:`runtime.faults`).

    ``vision_latency`` (s) is the time from a frame's capture to the Kalman filter, the vision
    loop's own delay (a ``latency`` fault adds to it). It gives the vision loop time to work:
    with ``vision_thread`` (the default) each stereo frame is rendered, segmented and
    triangulated in a thread beside the control loop, which collects it when it is due, and the
    video's frames are rendered and written in another. Where the work runs never changes a
    result (:mod:`runtime.perception.base`), only the wall time.

    ``out`` is the run directory (None: the caller chooses one, as ``sotlang run`` does under
    ``runs/``; :func:`runtime.engine.run_mission` needs it). ``record`` keeps the run's sensor
    stream for ``sotlang replay``; ``replay`` is the recorded run a replay drives instead of a
    simulation (:mod:`runtime.engine.replay`).
    """

    out: Path | None = None
    mode: str = "dynamic"
    perception: str = "camera"
    solver: str = "nullspace"
    qp_solver: str = DEFAULT_QP_SOLVER  # the hierarchy of QPs' backend (daqp; osqp, ...)
    seed: int | None = None
    video: bool = True
    view: bool = False  # MuJoCo's passive viewer on the run (needs a display)
    video_fps: float = 15.0
    frames: bool = True
    plots: bool = True
    report: bool = True  # report.html, the run's page (runtime.reports.page), written last
    max_time: float | None = None  # s; None: the mission's `limit`, else DEFAULT_MAX_TIME
    physics_dt: float = 0.001
    vision_latency: float = 0.03  # s, capture to filter: the vision loop's own delay
    vision_thread: bool = True  # cameras and video rendered beside the control loop
    faults: Faults = field(default_factory=Faults)  # what goes wrong (runtime.faults)
    record: bool = False  # record the sensor stream in recording/ (runtime.engine.recording)
    # the mission as a replay compiles it again: its name, path, text and --set overrides
    mission_source: Mapping[str, Any] | None = None
    # replay this recorded run (runtime.engine.recording.Recording) instead of simulating
    replay: Any = None

    def __post_init__(self) -> None:
        for label, value, choices in (
            ("mode", self.mode, MODES),
            ("perception", self.perception, PERCEPTIONS),
            ("solver", self.solver, SOLVERS),
        ):
            if value not in choices:
                raise OptionError(f"{label} must be one of {', '.join(choices)}, not {value!r}")
        if not self.vision_latency >= 0.0:
            raise OptionError(f"vision_latency must be ≥ 0 s, got {self.vision_latency!r}")
        if self.seed is not None and not 0 <= self.seed < 2**63:
            raise OptionError(f"seed must be a whole number in [0, 2**63), got {self.seed!r}")
        if self.max_time is not None and not self.max_time > 0.0:
            raise OptionError(f"max_time must be > 0 s, got {self.max_time!r}")
        if self.replay is not None:
            renders = [n for n in ("video", "frames", "view") if getattr(self, n)]
            if renders or self.record:
                raise OptionError(
                    "a replay has no simulation: it renders no "
                    f"{', '.join(renders) or 'recording'} and records nothing"
                )


def time_limit(mission_limit: float | None, options: RunOptions) -> tuple[float, str]:
    """The run's time limit (s) and where it comes from: ``"run"`` (``options.max_time``),
    ``"mission"`` (its ``limit`` statement) or ``"default"`` (:data:`DEFAULT_MAX_TIME`); a
    replay's is at most the recording's length (``"recording"``: its stream ends there)."""
    limit, source = _limit(mission_limit, options)
    if options.replay is not None:
        recorded = options.replay.duration
        if recorded < limit - 1e-9:
            return recorded, "recording"
    return limit, source


def _limit(mission_limit: float | None, options: RunOptions) -> tuple[float, str]:
    if options.max_time is not None:
        return options.max_time, "run"
    if mission_limit is not None:
        return mission_limit, "mission"
    return DEFAULT_MAX_TIME, "default"
