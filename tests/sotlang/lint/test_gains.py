from __future__ import annotations

import sotlang


def lint_codes(text: str) -> list[str]:
    return [d.code for d in sotlang.lint_text(text)]


def test_lambda_dt_limit_uses_the_control_rate(minimal: str) -> None:
    assert lint_codes(minimal.replace("gain 1 /s", "gain 99 /s")) == []  # 0.495 at 200 Hz
    assert lint_codes(minimal.replace("gain 1 /s", "gain 100 /s")) == ["W401"]
    faster = minimal.replace("robot talos", "robot talos\ncontrol 1 kHz")
    assert lint_codes(faster.replace("gain 1 /s", "gain 100 /s")) == []


def test_set_gain_is_checked_too(minimal: str) -> None:
    text = minimal + "when time > 1 s: set gain e_chest = 200 /s\n"
    (d,) = sotlang.lint_text(text)
    assert d.code == "W401" and "set gain e_chest" in d.message
    assert lint_codes(minimal + "when time > 1 s: set gain e_chest = -1 /s\n") == ["E401"]


def test_constraint_gain_and_rates_must_be_positive(minimal: str) -> None:
    assert lint_codes(minimal + "avoid joint_limits() gain 0 /s\n") == ["E401"]
    assert lint_codes(minimal + "smooth -1 /s\n") == ["E402"]
    text = minimal.replace("robot talos", "robot talos\ncamera left at 0 Hz")
    assert lint_codes(text) == ["E402"]
