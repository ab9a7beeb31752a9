"""The checker: the checked mission of the showcase, resolution by type, units, overrides."""

from __future__ import annotations

import math

import pytest

import sotlang
from sotlang import checked
from sotlang.units import ANGLE, LENGTH, NUMBER, TIME


def codes(text: str, **kw: object) -> list[str]:
    return [d.code for d in sotlang.lint_text(text, "x.sot", **kw)]  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def mission(showcase_text: str) -> checked.CheckedMission:
    return sotlang.loads(showcase_text, "s.sot")


def test_header_and_rates_are_in_si(mission: checked.CheckedMission) -> None:
    assert (mission.name, mission.robot, mission.seed) == ("grasp_while_walking", "talos", 7)
    assert mission.control_hz == 200.0 and mission.control_period == 0.005
    assert mission.cameras == ("left", "right") and mission.camera_hz == 30.0
    assert mission.smooth_rate == 10.0


def test_declarations_are_resolved_and_in_si(mission: checked.CheckedMission) -> None:
    d_max = mission.consts["d_max"]
    assert (d_max.value, d_max.dimension, d_max.overridden) == (0.65, LENGTH, False)
    ball = mission.objects["ball"]
    assert ball.shape == "sphere" and ball.args["radius"] == pytest.approx(0.04)
    assert ball.args["color"] == checked.Ref("color", "red", ball.span)
    assert ball.args["at"] == (1.4, -0.35, 1.0)
    motion = mission.motions["ball"]
    assert motion.kind == "drift" and motion.args["speed"] == pytest.approx(0.02)
    plan = mission.plans["path"]
    assert plan.kind == "straight" and plan.args["length"] == 2.4 and plan.args["width"] is None
    assert plan.args["height"] == 0.05 and plan.args["double_support"] == 0.2


def test_tasks_have_kinds_arguments_gains(mission: checked.CheckedMission) -> None:
    tasks = mission.tasks
    assert list(tasks) == ["e_walk", "e_chest", "e_G", "e_theta", "e_vert", "e_3D"]
    assert [t.gain for t in tasks.values()] == [10.0, 5.0, 4.0, 3.0, 2.0, 3.0]
    chest = tasks["e_chest"]
    assert chest.args["group"].kind == "group" and chest.args["target"] == 0.0  # type: ignore[union-attr]
    # right_gripper is a frame for position() and a gripper for vertical(): by parameter type
    assert tasks["e_3D"].args["frame"].kind == "frame"  # type: ignore[union-attr]
    assert tasks["e_3D"].args["target"] == checked.Ref("object", "ball", tasks["e_3D"].span)
    assert tasks["e_vert"].args["gripper"].kind == "gripper"  # type: ignore[union-attr]
    assert tasks["e_vert"].args["axis"] == (0.0, 0.0, 1.0)
    assert tasks["e_G"].args["camera"].kind == "camera"  # type: ignore[union-attr]
    assert (tasks["e_walk"].error, tasks["e_G"].error) == (ANGLE, NUMBER)


def test_stack_constraints_and_rules(mission: checked.CheckedMission) -> None:
    assert mission.stack == ("e_walk", "e_chest", "e_G", "e_theta", "e_vert")
    (jl,) = mission.constraints
    assert (jl.kind, jl.args["margin"], jl.gain) == ("joint_limits", 0.1, 1.0)
    first = mission.rules[0]
    assert first.line == 30 and first.index == 0
    assert first.text.startswith("when distance(right_shoulder, ball) < 0.8 * d_max")
    assert first.actions == (checked.Push("e_3D", "e_theta", None, first.span),)
    cond = first.condition
    assert isinstance(cond, checked.Compare) and cond.op == "<"
    assert isinstance(cond.left, checked.Signal) and cond.left.function == "distance"
    assert cond.left.args["a"].kind == "frame"  # type: ignore[union-attr]
    assert isinstance(cond.right, checked.Literal)
    assert cond.right.value == pytest.approx(0.52) and cond.right.dimension == LENGTH
    close = mission.rules[4]
    assert close.hold == pytest.approx(0.1)
    assert isinstance(close.condition, checked.Compare)
    assert isinstance(close.condition.left, checked.Signal)
    assert close.condition.left.dimension == LENGTH  # norm(e_3D) has e_3D's error dimension
    limit = mission.rules[2].condition
    assert isinstance(limit, checked.Signal) and limit.args["within"] == pytest.approx(0.2)
    timeout = mission.rules[7].condition
    assert isinstance(timeout, checked.Compare) and isinstance(timeout.left, checked.Signal)
    assert timeout.left.function == "time" and timeout.left.dimension == TIME


def test_consts_fold_and_later_expressions_use_them(minimal: str) -> None:
    text = minimal.replace("robot talos\n", "robot talos\nconst a = 2 cm\nconst b = 3 * a + 1 mm\n")
    text = text.replace("when time > 10 s", "when time > 10 s and norm(e_chest) < b / 1 m * 1 rad")
    m = sotlang.loads(text)
    assert m.consts["b"].value == pytest.approx(0.061)


def test_overrides_replace_consts_with_units_checked(showcase_text: str) -> None:
    m = sotlang.loads(showcase_text, overrides={"d_max": "70 cm"})
    assert m.consts["d_max"].value == pytest.approx(0.7) and m.consts["d_max"].overridden
    cond = m.rules[0].condition
    assert isinstance(cond, checked.Compare) and isinstance(cond.right, checked.Literal)
    assert cond.right.value == pytest.approx(0.56)
    with pytest.raises(sotlang.MissionError) as err:
        sotlang.loads(showcase_text, overrides={"d_max": "0.7 s"})
    (d,) = [x for x in err.value.diagnostics if x.is_error]  # (and the design's W404)
    assert (
        d.code == "E302"
        and d.span.path == "--set d_max"
        and "like the declared 0.65 m" in d.message
    )
    assert d.source_line == "const d_max = 0.7 s"
    unknown = sotlang.lint_text(showcase_text, overrides={"dmax": "0.7 m"})
    assert [(x.code, x.notes[0].message) for x in unknown if x.is_error] == [
        ("E208", "did you mean 'd_max'?")
    ]
    assert codes(showcase_text, overrides={"d_max": "0.7 m extra"}) == ["E101", "W404"]


def test_set_object_at_moves_where_an_object_starts(showcase_text: str) -> None:
    def errors(text: str, overrides: dict[str, str]) -> list[sotlang.Diagnostic]:
        return [d for d in sotlang.lint_text(text, overrides=overrides) if d.is_error]

    moved = sotlang.loads(showcase_text, overrides={"ball.at": "(130, -30, 95) cm"})
    assert moved.objects["ball"].args["at"] == pytest.approx((1.3, -0.3, 0.95))
    exact = sotlang.loads(showcase_text, overrides={"ball.at": "(0.1234567890123457, 0, 1) m"})
    assert exact.objects["ball"].args["at"][0] == 0.1234567890123457  # a float's repr, exactly
    (d,) = errors(showcase_text, {"bal.at": "(1, 0, 1) m"})
    assert d.code == "E208" and d.message == "--set names unknown object 'bal'"
    assert d.notes[0].message == "did you mean 'ball'?"
    assert d.source_line == "const bal.at = (1, 0, 1) m"
    (r,) = errors(showcase_text, {"ball.radius": "3 cm"})
    assert r.code == "E208" and r.notes[0].message == "what it can: ball.at"
    (w,) = errors(showcase_text, {"ball.at": "(1, 0) m"})
    assert w.code == "E302" and "found a tuple of 2 lengths" in w.message
    assert (w.span.path, w.span.column) == ("--set ball.at", 17)  # the caret under the value


def test_names_resolve_by_the_type_of_their_place(minimal: str) -> None:
    # 'torso' is both a joint group and a frame of Talos
    text = minimal.replace(
        "stack e_chest",
        "task e_t = position(torso, (0.1, 0, 1) m) gain 1 /s\nstack e_chest > e_t",
    )
    m = sotlang.loads(text)
    assert m.tasks["e_chest"].args["group"].kind == "group"  # type: ignore[union-attr]
    assert m.tasks["e_t"].args["frame"].kind == "frame"  # type: ignore[union-attr]


def test_suggestions_come_from_the_right_namespace(minimal: str) -> None:
    text = minimal.replace("posture(torso,", "posture(tors,")
    (d,) = sotlang.lint_text(text)
    assert d.code == "E201" and d.message == "unknown joint group 'tors'"
    assert d.notes[0].message == "did you mean 'torso'?"
    wrong = minimal.replace("posture(torso,", "posture(e_chest,")
    (w,) = sotlang.lint_text(wrong)
    assert w.code == "E303" and "'e_chest' is a task" in w.message


def test_another_robots_name_says_whose_it_is_and_lists_this_robots() -> None:
    text = (
        "mission m\nrobot g1\ntask t = posture(neck, 0 deg) gain 1 /s\nstack t\n"
        "when time > 1 s: succeed\n"
    )
    (d,) = sotlang.lint_text(text)
    assert d.code == "E201" and (d.span.line, d.span.column) == (3, 18)
    assert d.message == "unknown joint group 'neck' (it is a joint group of talos, not of g1)"
    (note,) = d.notes
    assert "waist" in note.message and "right_arm" in note.message and "neck" not in note.message
    assert "did you mean" not in note.message  # no near spelling of another name: g1's names


def test_a_broken_declaration_is_not_reported_again(minimal: str) -> None:
    text = minimal.replace("posture(torso, 0 deg)", "posture(torso 0 deg)")
    assert codes(text) == ["E101"]  # and not E201 for 'e_chest' in the stack


def test_an_unknown_robot_is_reported_once(minimal: str) -> None:
    assert codes(minimal.replace("robot talos", "robot hrp2")) == ["E204"]


def test_gains_need_rates_not_frequencies(minimal: str) -> None:
    (d,) = sotlang.lint_text(minimal.replace("gain 1 /s", "gain 1 Hz"))
    assert d.code == "E302" and d.notes[0].message == "a rate is written in /s: '1 /s'"


def test_thresholds_need_units(minimal: str) -> None:
    (d,) = sotlang.lint_text(minimal.replace("time > 10 s", "time > 10"))
    assert d.code == "E302" and d.notes[0].message == "give the threshold a unit, e.g. '10 s'"


def test_every_seed_below_2_63_is_read_exactly(minimal: str) -> None:
    top = 2**63 - 1  # a float would make it 2**63, out of range
    assert sotlang.loads(minimal + f"seed {top}\n").seed == top
    assert sotlang.loads(minimal + f"seed {top - 1}\n").seed == top - 1  # not rounded either
    assert sotlang.loads(minimal + "seed 1e3\n").seed == 1000
    assert sotlang.loads(minimal + f"const s = {top}\nseed s\n").seed == top
    wait = minimal + "const s = 1\nseed s\n"
    assert sotlang.loads(wait, overrides={"s": str(top - 2)}).seed == top - 2  # --set


def test_a_seed_past_2_63_is_refused_with_the_range(minimal: str) -> None:
    (d,) = sotlang.lint_text(minimal + f"seed {2**63}\n")
    assert d.code == "E308" and d.message == (
        f"the seed must be a whole number in [0, 2**63) (0 to {2**63 - 1}), got {2**63}"
    )
    with pytest.raises(sotlang.MissionError, match=f"got {2**63}"):
        sotlang.loads(minimal + "const s = 1\nseed s\n", overrides={"s": str(2**63)})


def test_seed_argument_reads_the_number_exactly() -> None:
    import argparse

    from sotlang.execution import seed_argument

    assert seed_argument(str(2**63 - 1)) == 2**63 - 1
    assert seed_argument("1e3") == 1000
    for bad in (str(2**63), "-1", "1.5", "seven", "١٠"):
        with pytest.raises(argparse.ArgumentTypeError, match="must be a whole number"):
            seed_argument(bad)


def test_the_seed_is_a_whole_number(minimal: str) -> None:
    assert codes(minimal + "seed 1.5\n") == ["E308"]
    assert sotlang.loads(minimal + "seed 42\n").seed == 42


def test_numbers_that_overflow_are_reported(minimal: str) -> None:
    assert codes(minimal.replace("time > 10 s", "time > 1e999 s")) == ["E308"]
    assert codes(minimal + "const big = 1e300 * 1e300\n") == ["E308"]
    assert codes(minimal + "const z = 1 / 0\n") == ["E308"]
    assert math.isfinite(sotlang.loads(minimal + "const ok = 1e300\nseed 0\n").consts["ok"].value)  # type: ignore[arg-type]
