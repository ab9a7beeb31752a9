"""The compiler: checked missions become runtime plans, with the same meaning."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest

import sotlang
from runtime import rules as rt
from runtime.rules.expr import evaluate
from sotlang.compiler import compile_mission


@pytest.mark.parametrize("name", ["grasp_while_walking", "left_hand_grasp", "reach_standing"])
def test_every_declaration_reaches_the_plan(name: str, root: Path) -> None:
    mission = sotlang.load(root / "missions" / f"{name}.sot")
    plan = compile_mission(mission)
    assert plan.name == mission.name and plan.robot == "talos"
    assert plan.control_hz == mission.control_hz and plan.camera_hz == mission.camera_hz
    assert plan.stack == mission.stack
    assert list(plan.tasks) == list(mission.tasks)
    assert [r.line for r in plan.rules] == [r.line for r in mission.rules]
    for obj in plan.objects:
        assert obj.color in {"red", "green", "orange", "blue", "yellow"} and obj.radius == 0.04


def test_showcase_values_are_si_and_names(root: Path) -> None:
    plan = compile_mission(sotlang.load(root / "missions" / "grasp_while_walking.sot"))
    assert plan.tasks["e_3D"].args == {"frame": "right_gripper", "target": "ball"}
    assert plan.tasks["e_chest"].args == {"group": "torso", "target": 0.0}
    assert plan.plans["path"].kind == "straight"
    assert plan.plans["path"].args["step"] == pytest.approx(0.2)
    assert plan.motions["ball"].speed == pytest.approx(0.02)
    assert plan.smooth_rate == 10.0 and plan.joint_limits is not None
    assert plan.joint_limits.margin == pytest.approx(0.1)
    push = plan.rules[0]
    assert push.actions == (rt.Push("e_3D", after="e_theta"),)
    assert push.text.startswith("when distance(right_shoulder, ball) < 0.8 * d_max")


@dataclass
class State:
    time: float = 0.0
    d: float = 1.0
    limit: bool = False
    held: bool = False
    calls: list = field(default_factory=list)

    def distance(self, a, b):
        self.calls.append(("distance", a, b))
        return self.d

    def error_norm(self, task):
        return 0.0

    def approaching_limit(self, group, within, margin=None):
        self.calls.append(("approaching_limit", group, within, margin))
        return self.limit

    def holding(self, gripper, obj):
        return self.held

    def visible(self, obj, camera):
        return True

    def finished(self, plan):
        return True

    def active(self, task):
        return True


def test_conditions_keep_their_meaning(root: Path) -> None:
    """The compiled showcase conditions decide as the text says, on the state they read."""
    mission = sotlang.load(root / "missions" / "grasp_while_walking.sot", {"d_max": "0.6 m"})
    rules = compile_mission(mission).rules
    s = State(d=0.47)
    assert evaluate(rules[0].condition, s)[0] is True  # 0.47 < 0.8 * 0.6
    s.d = 0.49
    assert evaluate(rules[0].condition, s)[0] is False
    assert s.calls[0] == ("distance", "right_shoulder", "ball")
    s.limit = True
    assert evaluate(rules[2].condition, s)[0] is True
    assert evaluate(rules[3].condition, s)[0] is False  # not approaching_limit(...)
    assert ("approaching_limit", "neck", 0.5, 0.2) in s.calls  # the push-back's own margin
    s.time = 30.5
    assert evaluate(rules[7].condition, s)[0] is True


def test_negation_and_hold_compile(minimal: str) -> None:
    text = minimal.replace(
        'when time > 10 s: fail "time out"',
        'when -time < -2 s and not active(e_chest) for 50 ms: log "late"\n'
        'when time > 10 s: fail "time out"',
    )
    rule = compile_mission(sotlang.loads(text)).rules[0]
    assert rule.hold == pytest.approx(0.05)
    assert rule.actions == (rt.Log("late"),)
    s = State(time=3.0)
    s.active = lambda task: False  # type: ignore[method-assign]
    assert evaluate(rule.condition, s)[0] is True


def test_pop_best_of_watches_the_rule_s_limit(root: Path) -> None:
    plan = compile_mission(sotlang.load(root / "missions" / "left_hand_grasp.sot"))
    (best,) = [a for r in plan.rules for a in r.actions if isinstance(a, rt.PopBestOf)]
    assert best.group == "left_arm" and best.horizon == pytest.approx(0.2)


def test_what_the_runtime_refuses_is_reported_at_its_span() -> None:
    text = (
        "mission m\n"
        "robot talos\n"
        "plan turn = arc(radius: 0.01 m, angle: 90 deg, step: 0.2 m, period: 0.8 s)\n"
        "task e_walk = walk(turn) gain 10 /s\n"
        "stack e_walk\n"
        'when time > 10 s: fail "time out"\n'
    )
    assert sotlang.lint_text(text) == []
    with pytest.raises(sotlang.MissionError) as exc:
        compile_mission(sotlang.loads(text, "turn.sot"))
    (d,) = exc.value.diagnostics
    assert (d.code, d.span.line, d.span.path) == ("E704", 3, "turn.sot")
    assert "plan turn" in d.message and "radius" in d.message
    assert d.source_line is not None and d.source_line.startswith("plan turn = arc(")


def _refusals(text: str) -> list[tuple[str, int, str]]:
    """(code, line, message) of what compiling ``text`` refuses; [] when it compiles."""
    assert not [d for d in sotlang.lint_text(text) if d.is_error], "lint must accept it"
    try:
        compile_mission(sotlang.loads(text, "m.sot"))
    except sotlang.MissionError as exc:
        return [(d.code, d.span.line, d.message) for d in exc.diagnostics]
    return []


def _mission(control: str = "200 Hz", plan: str = "stand()") -> str:
    return (
        "mission m\n"
        "robot talos\n"
        f"control {control}\n"
        f"plan p = {plan}\n"
        "task e_walk = walk(p) gain 10 /s\n"
        "stack e_walk\n"
        'when time > 10 s: fail "time out"\n'
    )


@pytest.mark.parametrize(
    ("rate", "words"),
    [
        ("1500 Hz", "above the physics rate 1000 Hz"),
        ("2 kHz", "above the physics rate 1000 Hz"),
        ("300 Hz", r"not a whole number of physics steps.*drift 10 %.*250 Hz and 333\.333 Hz"),
        ("333.33 Hz", "not a whole number of physics steps"),
    ],
)
def test_a_control_rate_the_physics_step_cannot_keep_is_refused_at_its_line(
    rate: str, words: str
) -> None:
    """The simulation advances whole 1 ms physics steps per tick: at 1.5 kHz it refused to
    start (exit 3); at 300 Hz it ran, its clock 10 % slow against the controller's."""
    ((code, line, message),) = _refusals(_mission(control=rate))
    assert (code, line) == ("E702", 3)
    assert re.search(words, message), message


@pytest.mark.parametrize("rate", ["1 kHz", "500 Hz", "1 kHz / 3", "250 Hz", "200 Hz", "10 Hz"])
def test_control_rates_of_whole_physics_steps_compile(rate: str) -> None:
    assert _refusals(_mission(control=rate)) == []


@pytest.mark.parametrize(
    ("plan", "size"),
    [
        ("to(goal: (1e6, 0) m, heading: 0 deg, step: 0.2 m, period: 0.8 s)", "5e+06 steps"),
        ("arc(radius: 4 m, angle: 1e6 deg, step: 0.2 m, period: 0.8 s)", "3.491e+05 steps"),
        ("straight(length: 100 m, step: 0.2 m, period: 0.8 s)", "501 steps"),
    ],
)
def test_a_plan_too_long_is_refused_with_its_size_and_the_limit(plan: str, size: str) -> None:
    """`to(goal: (1e6, 0) m)` passed lint and then allocated gigabytes; `arc(angle: 1e6 deg)`
    never ended: the plan's size is computed from its arguments, before any footstep."""
    ((code, line, message),) = _refusals(_mission(plan=plan))
    assert (code, line) == ("E703", 4)
    assert size in message and "at most 300 s" in message and "MAX_PLAN_DURATION" in message


def test_a_step_the_legs_cannot_reach_is_refused_at_the_plan_s_line() -> None:
    """Inside the signature's ranges, and it stopped the run with 'leg IK did not converge'
    (exit 3): the compiler builds the walking pattern with the leg IK over the whole plan."""
    plan = "straight(length: 2 m, step: 0.45 m, period: 0.8 s)"
    ((code, line, message),) = _refusals(_mission(plan=plan))
    assert (code, line) == ("E704", 4)
    assert "plan p" in message and "step 2 of 6" in message and "0.4 m ahead" in message
    assert "leg IK" in message


@pytest.mark.parametrize(
    ("plan", "words"),
    [
        ("arc(radius: 5 cm, angle: 90 deg, step: 0.2 m, period: 0.8 s)", "rad per step"),
        ("arc(radius: 9 cm, angle: 3 rad, step: 4 cm, period: 0.8 s)", "too tight"),
    ],
)
def test_a_turn_no_step_can_make_is_out_of_reach(plan: str, words: str) -> None:
    ((code, line, message),) = _refusals(_mission(plan=plan))
    assert (code, line) == ("E704", 4) and words in message


def test_feet_closer_than_their_soles_are_refused() -> None:
    plan = "straight(length: 0.4 m, step: 0.2 m, period: 0.8 s, width: 5 cm)"
    ((code, line, message),) = _refusals(_mission(plan=plan))
    assert (code, line) == ("E704", 4)
    assert "0.05 m apart" in message and "soles' width 0.13 m" in message


def test_a_rate_refused_reports_the_plans_without_building_their_patterns() -> None:
    """At a refused rate a pattern sampled at that period would tell nothing: only the plan's
    own checks run, so a too long plan is still named."""
    plan = "to(goal: (1e6, 0) m, heading: 0 deg, step: 0.2 m, period: 0.8 s)"
    found = _refusals(_mission(control="300 Hz", plan=plan))
    assert [(c, n) for c, n, _ in found] == [("E702", 3), ("E703", 4)]


@pytest.mark.parametrize(
    ("cameras", "why"), [("left", "one camera"), ("left, left", "a camera named twice")]
)
def test_the_cameras_must_be_a_stereo_pair(cameras: str, why: str) -> None:
    """The perception triangulates each object from two cameras: with one it refused to start
    (exit 3), with the same camera twice it failed on a singular matrix."""
    text = _mission().replace("plan p", f"camera {cameras} at 30 Hz\nplan p")
    ((code, line, message),) = _refusals(text)
    assert (code, line) == ("E705", 4) and why in message
    assert _refusals(_mission().replace("plan p", "camera right, left at 30 Hz\nplan p")) == []
