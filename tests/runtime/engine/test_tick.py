"""The tick's own arithmetic: the commanded joints integrate the solver's q̇ and stay in range."""

from __future__ import annotations

import numpy as np
from engine_plans import look_plan

from runtime.engine import RunOptions
from runtime.engine.engine import Engine


def test_q_ref_integrates_qdot_clipped_to_the_joint_range(tmp_path):
    """q_ref ← clip(q_ref + dt·q̇, lo, hi), np.clip's numbers bit for bit; a reference pushed
    past a limit comes back to it."""
    options = RunOptions(
        out=tmp_path, mode="kinematic", perception="oracle", video=False, frames=False
    )
    engine = Engine(look_plan(), options)
    lo, hi = engine.c.joint_range
    for k in range(20):
        if k == 10:
            engine.q_ref = engine.q_ref.copy()
            engine.q_ref[3] = hi[3] + 0.5  # past the upper limit
        before = engine.q_ref.copy()
        engine.tick()
        qdot = engine.last_result.qdot
        expected = np.clip(before + engine.dt * qdot, lo, hi)
        assert engine.q_ref.tobytes() == expected.tobytes()
        assert engine.q_ref is not before and engine.qdot is qdot
        if k == 10:
            assert engine.q_ref[3] == hi[3]
