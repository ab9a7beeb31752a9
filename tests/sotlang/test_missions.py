"""The shipped missions: the showcase verbatim, and every mission lint-clean and canonical."""

from __future__ import annotations

from pathlib import Path

import pytest

import sotlang

DESIGN = Path(__file__).resolve().parents[3] / "shared" / "DESIGN.md"


def test_showcase_is_the_design_text_verbatim(showcase_text: str) -> None:
    if not DESIGN.is_file():
        pytest.skip("DESIGN.md is not next to the checkout")
    design = DESIGN.read_text(encoding="utf-8")
    start = design.index("# Visually-guided grasping while walking (Mansard")
    assert showcase_text == design[start : design.index("```", start)]


@pytest.mark.parametrize("newline", ["\n", "\r\n"], ids=["LF", "CRLF"])
def test_showcase_checks_with_either_line_ending(showcase_text: str, newline: str) -> None:
    text = showcase_text.replace("\n", newline)
    assert sotlang.lint_text(text, "showcase.sot") == []
    mission = sotlang.loads(text, "showcase.sot")
    assert mission.name == "grasp_while_walking"
    assert len(mission.rules) == 8


def test_every_mission_lints_clean(missions: list[Path]) -> None:
    for path in missions:
        diags = sotlang.lint_file(path)
        assert diags == [], f"{path.name}: {[str(d) for d in diags]}"


def test_every_mission_is_already_formatted(missions: list[Path]) -> None:
    for path in missions:
        text = path.read_text(encoding="utf-8")
        assert sotlang.format_text(text, str(path)) == text, f"{path.name} is not canonical"


def test_missions_show_the_language(missions: list[Path]) -> None:
    """Together, the missions use every task kind, plan kind and action."""
    kinds, plans, actions = set(), set(), set()
    for path in missions:
        m = sotlang.load(path)
        kinds |= {t.kind for t in m.tasks.values()}
        plans |= {p.kind for p in m.plans.values()}
        actions |= {type(a).__name__ for r in m.rules for a in r.actions}
    assert kinds >= {"walk", "posture", "position", "center", "gripper_axis", "vertical"}
    assert plans >= {"straight", "arc", "to", "stand"}
    assert actions >= {"Push", "Pop", "PopBest", "Close", "SetGain", "Succeed", "Fail", "Log"}
