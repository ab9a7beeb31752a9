"""``sotlang sweep``: many runs of one mission with varied constants, object positions and seeds.

From Python::

    from sotlang.sweep import SweepOptions, sweep

    report = sweep(
        "missions/grasp_while_walking.sot",
        SweepOptions(runs=100, jobs=2, vary=("ball.at=±10cm",), seed=1, out=Path("runs/s")),
    )
    report["aggregate"]["success_rate"], report["aggregate"]["wilson_95"]

The report is the content of ``DIR/sweep.json`` (:mod:`sotlang.sweep.report`); each run has
its own run directory ``DIR/run-0007/``. The pieces: ``--vary`` parsing and units
(:mod:`~sotlang.sweep.vary`), the object-position transform of a checked mission
(:mod:`~sotlang.sweep.placement`), the draws (:mod:`~sotlang.sweep.draws`), one run
(:mod:`~sotlang.sweep.work`), the backends (:mod:`~sotlang.sweep.local`,
:mod:`~sotlang.sweep.ray_backend`), the statistics (:mod:`~sotlang.sweep.stats`), the plot
(:mod:`~sotlang.sweep.plot`) and the progress display (:mod:`~sotlang.sweep.progress`).
"""

from sotlang.sweep.draws import Draw, draw_runs
from sotlang.sweep.placement import with_object_positions
from sotlang.sweep.ray_backend import INSTALL_HINT, RayMissing
from sotlang.sweep.report import describe_sweep
from sotlang.sweep.runner import BACKENDS, SweepOptions, sweep
from sotlang.sweep.stats import aggregate, wilson_interval
from sotlang.sweep.vary import SweepUsageError, Varied, VaryError, resolve_vary
from sotlang.sweep.work import CRASH_ENV, WorkItem, run_item

__all__ = [
    "BACKENDS",
    "CRASH_ENV",
    "INSTALL_HINT",
    "Draw",
    "RayMissing",
    "SweepOptions",
    "SweepUsageError",
    "Varied",
    "VaryError",
    "WorkItem",
    "aggregate",
    "describe_sweep",
    "draw_runs",
    "resolve_vary",
    "run_item",
    "sweep",
    "wilson_interval",
    "with_object_positions",
]
