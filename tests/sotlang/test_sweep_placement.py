"""Object start positions replaced in the checked mission, before compiling."""

from __future__ import annotations

from pathlib import Path

import pytest

import sotlang
from sotlang.sweep.placement import with_object_positions

FIXTURE = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"


def test_replaces_only_the_start_position() -> None:
    mission = sotlang.load(FIXTURE)
    moved = with_object_positions(mission, {"ball": (0.7, -0.1, 1.05)})
    ball, before = moved.objects["ball"], mission.objects["ball"]
    assert ball.args["at"] == (0.7, -0.1, 1.05)
    assert {k: v for k, v in ball.args.items() if k != "at"} == {
        k: v for k, v in before.args.items() if k != "at"
    }
    assert before.args["at"] == pytest.approx((0.6, -0.2, 1.0))  # the original is untouched
    assert moved.tasks == mission.tasks and moved.rules == mission.rules
    assert moved.source == mission.source and moved.path == mission.path
    assert with_object_positions(mission, {}) is mission


def test_the_compiled_scene_starts_the_object_there() -> None:
    from sotlang.compiler import compile_mission

    moved = with_object_positions(sotlang.load(FIXTURE), {"ball": (0.65, -0.15, 0.95)})
    plan = compile_mission(moved)
    (obj,) = [o for o in plan.objects if o.name == "ball"]
    assert tuple(obj.position) == (0.65, -0.15, 0.95)


def test_errors_name_the_objects() -> None:
    mission = sotlang.load(FIXTURE)
    with pytest.raises(ValueError, match=r"no object 'bal'.*objects: ball.*did you mean 'ball'"):
        with_object_positions(mission, {"bal": (0.0, 0.0, 1.0)})
    with pytest.raises(ValueError, match="3 finite numbers"):
        with_object_positions(mission, {"ball": (0.0, 1.0)})
    with pytest.raises(ValueError, match="3 finite numbers"):
        with_object_positions(mission, {"ball": (0.0, float("nan"), 1.0)})
