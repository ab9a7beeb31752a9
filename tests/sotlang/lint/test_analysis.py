from __future__ import annotations

import math

from sotlang.lint.analysis import Interval


def test_intersection_prefers_the_open_bound() -> None:
    a = Interval(hi=1.0)  # (-inf, 1)
    b = Interval(lo=1.0, lo_open=False)  # [1, inf)
    assert a.intersect(b).empty
    assert not Interval(hi=1.0, hi_open=False).intersect(b).empty  # {1}
    assert Interval(0.0, math.inf, False, True).intersect(Interval(hi=0.0)).empty


def test_closures_meet_without_a_gap() -> None:
    assert Interval(hi=0.5).closure_meets(Interval(lo=0.5))
    assert not Interval(hi=0.4).closure_meets(Interval(lo=0.5))
