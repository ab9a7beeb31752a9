"""The checked mission as plain data (dicts, lists, str, float, bool, None): JSON-ready.

For consumers that must not import :mod:`sotlang` types (the runtime's model analysis, see
:mod:`sotlang.lint.model`) and for dumping. A reference becomes its name (the parameter it
fills says what kind of name); a dimension becomes its name (``length``); spans are dropped
except each rule's ``line``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from sotlang import checked
from sotlang.units import Dimension

__all__ = ["to_plain"]


def _plain(v: object) -> Any:
    if isinstance(v, checked.Ref):
        return v.name
    if isinstance(v, Dimension):
        return v.name
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, tuple | list):
        return [_plain(x) for x in v]
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        out = {"node": type(v).__name__}
        for f in dataclasses.fields(v):
            if f.name not in ("span", "source"):
                out[f.name] = _plain(getattr(v, f.name))
        return out
    return v


def to_plain(mission: checked.CheckedMission) -> dict[str, Any]:
    """Every field of the mission except its source text, as plain data."""
    out = _plain(mission)
    out.pop("node", None)
    return dict(out)
