"""The names a run is chosen by, and how its outputs label them, defined once.

A run is chosen by its simulation mode, its perception and its solver (DESIGN.md §5.1: ``--mode``,
``--perception``, ``--solver``). The command line, the language package's options, the engine's
options and its summaries all read these names here. The module imports nothing, so that
``sotlang lint`` and ``--help`` know them without loading MuJoCo, Pinocchio or numba. The modules
that implement each name (:data:`runtime.sim.simulation.MODES`,
:data:`runtime.perception.registry.PERCEPTIONS`, the engine's solver choice) are checked against
these tuples by tests/runtime/test_choices.py.
"""

from __future__ import annotations

__all__ = ["DEFAULT_QP_SOLVER", "LABELS", "MODES", "PERCEPTIONS", "SOLVERS"]

#: Simulation modes, the default first: full physics, or a kinematic world for speed.
MODES = ("dynamic", "kinematic")
#: Perceptions, the default first: rendered images, or the true positions projected.
PERCEPTIONS = ("camera", "oracle")
#: Solvers of the stack, the default first: eq. (1) of the paper, or a hierarchy of QPs.
SOLVERS = ("nullspace", "hqp")
#: The hierarchy of QPs' backend unless a run names another (benchmarks/bench_solvers.py).
DEFAULT_QP_SOLVER = "daqp"

#: How summaries label each mode and perception: a fast run is never taken for the real one.
LABELS = {
    "camera": "camera (rendered stereo images, OpenCV segmentation, Kalman filter)",
    "oracle": "oracle (true positions projected geometrically, no pixels)",
    "dynamic": "dynamic (full MuJoCo physics)",
    "kinematic": "kinematic (MuJoCo as a kinematic world; support foot held fixed, no physics)",
}
