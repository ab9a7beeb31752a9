"""The draws of a sweep: reproducible from the master seed, in range, prefix-stable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sotlang
from sotlang.sweep.draws import SEED_BOUND, draw_runs
from sotlang.sweep.vary import resolve_vary

FIXTURE = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"


@pytest.fixture(scope="module")
def varied() -> list:
    mission = sotlang.load(FIXTURE)
    return [resolve_vary("wait=0.3s..0.6s", mission), resolve_vary("ball.at=±10cm", mission)]


def test_same_master_seed_same_draws(varied: list) -> None:
    assert draw_runs(3, 20, varied) == draw_runs(3, 20, varied)
    assert draw_runs(3, 20, varied) != draw_runs(4, 20, varied)


def test_draws_are_in_range_and_typed(varied: list) -> None:
    draws = draw_runs(0, 200, varied)
    assert [d.index for d in draws] == list(range(200))
    for d in draws:
        assert 0 <= d.seed < SEED_BOUND and isinstance(d.seed, int)
        assert isinstance(d.values["wait"], float) and 0.3 <= d.values["wait"] <= 0.6
        at = d.values["ball.at"]
        assert isinstance(at, tuple) and len(at) == 3
        assert all(
            lo <= x <= hi for x, lo, hi in zip(at, varied[1].low, varied[1].high, strict=True)
        )
    xs = np.array([d.values["ball.at"] for d in draws])  # (200, 3)
    assert np.all(xs.std(axis=0) > 0.04)  # uniform over 20 cm: σ ≈ 5.8 cm; not constant
    assert len({d.seed for d in draws}) == 200


def test_a_longer_sweep_starts_with_the_shorter_one(varied: list) -> None:
    assert draw_runs(9, 30, varied)[:10] == draw_runs(9, 10, varied)


def test_the_order_is_seed_then_each_vary_in_option_order(varied: list) -> None:
    rng = np.random.default_rng(5)
    seed = int(rng.integers(0, SEED_BOUND))
    wait = float(rng.uniform(np.array([0.3]), np.array([0.6]))[0])
    first = draw_runs(5, 1, varied)[0]
    assert (first.seed, first.values["wait"]) == (seed, wait)


def test_nothing_varied_still_draws_seeds() -> None:
    draws = draw_runs(1, 3, [])
    assert [dict(d.values) for d in draws] == [{}, {}, {}]
    assert len({d.seed for d in draws}) == 3
