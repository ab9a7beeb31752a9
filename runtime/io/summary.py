"""Atomic JSON writes (``summary.json`` is replaced in one step, never left half written)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from runtime.io.events import jsonable

__all__ = ["write_json_atomic"]


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)
