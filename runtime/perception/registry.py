"""Perceptions by name: the keyword a mission or the command line gives (``--perception``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

from runtime.perception.base import Perception
from runtime.perception.camera import CameraPerception
from runtime.perception.errors import PerceptionError
from runtime.perception.estimate import ObjectSpec
from runtime.perception.oracle import OraclePerception

__all__ = ["PERCEPTIONS", "available_perceptions", "make_perception"]

PERCEPTIONS: Mapping[str, type[Perception]] = MappingProxyType(
    {cls.kind: cls for cls in (CameraPerception, OraclePerception)}
)


def available_perceptions() -> tuple[str, ...]:
    """The registered names, the default (``camera``) first."""
    return tuple(PERCEPTIONS)


def make_perception(name: str, objects: Sequence[ObjectSpec], **options: Any) -> Perception:
    """A perception of kind ``name`` for ``objects``; ``options`` go to its constructor
    (``noise``, ``tracker``, ``stereo``, ``cameras``, ``t0``; ``segmentation`` for camera)."""
    cls = PERCEPTIONS.get(name)
    if cls is None:
        raise PerceptionError(
            f"unknown perception {name!r}; choices: {', '.join(available_perceptions())}"
        )
    try:
        return cls(objects, **options)
    except TypeError as exc:
        raise PerceptionError(f"perception {name!r}: {exc}") from None
