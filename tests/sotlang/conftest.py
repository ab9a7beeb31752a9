"""Shared fixtures of the language tests: where the missions and fixtures are."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def missions() -> list[Path]:
    found = sorted((ROOT / "missions").glob("*.sot"))
    assert len(found) >= 4, "missions/ must hold the showcase and at least three more"
    return found


@pytest.fixture(scope="session")
def showcase_text() -> str:
    """The showcase as DESIGN.md §3.1 writes it (verbatim): the language's reference text."""
    path = ROOT / "tests" / "sotlang" / "fixtures" / "design" / "grasp_while_walking.sot"
    return path.read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def shipped_showcase_text() -> str:
    """The showcase as shipped in missions/, with Talos's numbers."""
    return (ROOT / "missions" / "grasp_while_walking.sot").read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def minimal() -> str:
    """A small valid mission that lints clean, for tests to vary."""
    return (
        "mission m\n"
        "robot talos\n"
        "task e_chest = posture(torso, 0 deg) gain 1 /s\n"
        "stack e_chest\n"
        'when time > 10 s: fail "time out"\n'
    )
