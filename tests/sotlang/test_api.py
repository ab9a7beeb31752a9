from __future__ import annotations

import json
from pathlib import Path

import pytest

import sotlang
from sotlang.checked import CheckedMission


def test_load_returns_a_checked_mission(missions: list[Path]) -> None:
    m = sotlang.load(missions[0])
    assert isinstance(m, CheckedMission) and m.path == str(missions[0])


def test_load_raises_mission_error_with_every_diagnostic(tmp_path: Path, minimal: str) -> None:
    path = tmp_path / "bad.sot"
    path.write_text(minimal.replace("stack e_chest", "stack e_chset > e_x\ncontrol 1 m"))
    with pytest.raises(sotlang.MissionError) as err:
        sotlang.load(path)
    assert sorted(d.code for d in err.value.diagnostics) == ["E201", "E201", "E302"]
    assert "3 errors" in str(err.value) and str(path) in str(err.value)
    with pytest.raises(OSError):
        sotlang.load(tmp_path / "missing.sot")


def test_warnings_do_not_stop_load(minimal: str) -> None:
    m = sotlang.loads(minimal.replace("gain 1 /s", "gain 150 /s"))
    assert m.tasks["e_chest"].gain == 150.0


def test_lint_text_accepts_any_str_and_bytes(minimal: str) -> None:
    assert sotlang.lint_text(minimal) == []
    assert sotlang.lint_text(minimal.encode()) == []
    assert [d.code for d in sotlang.lint_text(b"\xff")] == ["E001"]


def test_check_text_gives_the_partial_mission(minimal: str) -> None:
    result = sotlang.check_text(minimal + "task broken = posture(nope) gain 1 /s\n")
    assert (
        not result.ok and "e_chest" in result.mission.tasks and "broken" not in result.mission.tasks
    )


def test_run_validates_options(missions: list[Path]) -> None:
    with pytest.raises(ValueError, match="mode must be one of dynamic, kinematic"):
        sotlang.run(missions[0], mode="fast")
    with pytest.raises(ValueError, match="solver must be one of nullspace, hqp"):
        sotlang.run(missions[0], solver="simplex")


def test_run_returns_the_summary_it_writes(tmp_path: Path) -> None:
    mission = Path(__file__).parent / "fixtures" / "run" / "stand_and_succeed.sot"
    summary = sotlang.run(
        mission, out=tmp_path, mode="kinematic", perception="oracle", video=False, progress=False
    )
    assert summary["outcome"] == "success"
    assert summary["perception"] == "oracle" and "oracle" in str(summary["perception_label"])
    assert json.loads((tmp_path / "summary.json").read_text()) == summary


def test_exceptions_share_one_root() -> None:
    assert issubclass(sotlang.MissionError, sotlang.SotlangError)
