"""The random draws of a sweep: one seed and one value of each varied quantity per run.

One master generator, ``numpy.random.default_rng(S)``, is consumed in a fixed order: for run
0, 1, ..., N−1, first the run's seed (an integer in [0, 2³²)), then each varied quantity in the
order of the ``--vary`` options, each component drawn uniformly in [low, high]. Every draw is
made before any run starts, so the draws depend only on S, N and the ``--vary`` list, never on
the number of workers or on which run finishes first; and the first N draws of a sweep of
N' > N runs are those of the sweep of N runs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from sotlang.sweep.vary import Number, Varied

__all__ = ["SEED_BOUND", "Draw", "draw_runs"]

SEED_BOUND = 2**32  # run seeds are drawn in [0, SEED_BOUND)


@dataclass(frozen=True)
class Draw:
    """What run ``index`` gets: its seed and the value of each varied quantity (SI, by name)."""

    index: int
    seed: int
    values: Mapping[str, Number]


def draw_runs(master_seed: int, runs: int, varied: Sequence[Varied]) -> tuple[Draw, ...]:
    """The draws of runs 0..runs−1 from ``default_rng(master_seed)``."""
    import numpy as np  # here, so that importing the CLI stays light

    if runs < 0:
        raise ValueError(f"the number of runs must be ≥ 0, got {runs}")
    rng = np.random.default_rng(master_seed)
    out = []
    for index in range(runs):
        seed = int(rng.integers(0, SEED_BOUND))
        values: dict[str, Number] = {}
        for v in varied:
            x = rng.uniform(np.asarray(v.low), np.asarray(v.high))  # (size,)
            values[v.name] = v.value(tuple(float(c) for c in x))
        out.append(Draw(index, seed, values))
    return tuple(out)
