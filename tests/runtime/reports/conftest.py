"""The page tests' helper on the path: ``runs`` (a run directory made without a simulation);
``chromium`` (a headless browser over the DevTools pipe) is in ``tests/``."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import runs``

from runs import make_run


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    return make_run(tmp_path / "run")
