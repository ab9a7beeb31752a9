"""Running a checked mission: the one entry point the runtime replaces.

:func:`execute` receives a valid :class:`~sotlang.checked.CheckedMission` and the run options
of DESIGN.md §5.1 and returns the run summary (§5.3). Until the execution engine lands
(the compiler, the rules engine and the simulation), it raises
:class:`~sotlang.errors.ExecutionUnavailable`; ``sotlang run`` turns that into a clear
message and exit code 2. Heavy imports (MuJoCo, Pinocchio...) belong inside this function,
never at module level, so that ``sotlang lint`` stays fast.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from sotlang.checked import CheckedMission
from sotlang.errors import ExecutionUnavailable

__all__ = ["MODES", "PERCEPTIONS", "RunOptions", "execute"]

MODES = ("dynamic", "kinematic")
PERCEPTIONS = ("camera", "oracle")


@dataclass(frozen=True)
class RunOptions:
    out: Path | None = None  # the run directory; None: a new one under runs/
    mode: str = "dynamic"  # one of MODES
    perception: str = "camera"  # one of PERCEPTIONS
    seed: int | None = None  # overrides the mission's seed
    video: bool = True  # write video.mp4
    view: bool = False  # open MuJoCo's passive viewer

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, not {self.mode!r}")
        if self.perception not in PERCEPTIONS:
            raise ValueError(
                f"perception must be one of {', '.join(PERCEPTIONS)}, not {self.perception!r}"
            )


def execute(mission: CheckedMission, options: RunOptions) -> Mapping[str, object]:
    """Run ``mission`` and return its summary (``summary.json``'s content)."""
    raise ExecutionUnavailable(
        f"mission '{mission.name}' is valid ({len(mission.tasks)} tasks, {len(mission.rules)} "
        "rules), but execution is not available yet: the runtime's execution engine "
        "(compiler, rules engine, simulation) has not landed. 'sotlang lint' checks missions."
    )
