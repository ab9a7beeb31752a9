"""The standing reference holds a posture in double support."""

from __future__ import annotations

import numpy as np

from runtime.walking import LegReferenceProvider, Standing


def test_standing_holds_the_posture() -> None:
    q = np.linspace(-0.5, 0.5, 12)
    stand = Standing(q, support_foot="left")
    assert isinstance(stand, LegReferenceProvider)
    ref = stand.leg_reference(3.0)
    np.testing.assert_array_equal(ref.q, q)
    assert np.all(ref.qdot == 0.0)
    assert (ref.support, ref.support_foot) == ("double", "left")
    assert stand.finished(0.0)
