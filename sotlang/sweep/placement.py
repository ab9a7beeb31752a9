"""Moving declared objects: a transform of the checked mission, before it is compiled.

A sweep varies where an object starts (``--vary ball.at=±10cm``) without touching the mission
text or the runtime: :func:`with_object_positions` returns a copy of the
:class:`~sotlang.checked.CheckedMission` whose ``Object.args["at"]`` (the start position in the
world frame, m) is replaced. The compiler then builds the scene from it as from any mission;
an object's ``motion`` (e.g. ``drift(within: 5 cm)``) is relative to its start, so it moves
with it.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import replace
from types import MappingProxyType

from sotlang.checked import CheckedMission, Object, Value

__all__ = ["with_object_positions"]


def with_object_positions(
    mission: CheckedMission, positions: Mapping[str, Sequence[float]]
) -> CheckedMission:
    """``mission`` with each named object starting at ``positions[name]`` (x, y, z in m).

    Raises ValueError for an unknown object (with "did you mean") or a position that is not
    three finite numbers.
    """
    if not positions:
        return mission
    objects: dict[str, Object] = dict(mission.objects)
    for name, at in positions.items():
        obj = objects.get(name)
        if obj is None:
            close = difflib.get_close_matches(name, list(objects), n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            known = "objects: " + (", ".join(objects) or "none")
            raise ValueError(f"no object '{name}' in mission {mission.name} ({known}){hint}")
        xyz = tuple(float(v) for v in at)
        if len(xyz) != 3 or not all(v == v and abs(v) != float("inf") for v in xyz):
            raise ValueError(f"object '{name}' must start at 3 finite numbers (m), got {at!r}")
        args: dict[str, Value] = dict(obj.args)
        args["at"] = xyz
        objects[name] = replace(obj, args=MappingProxyType(args))
    return replace(mission, objects=MappingProxyType(objects))
