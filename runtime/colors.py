"""Named colours that missions may give objects (``sphere(..., color: red)``).

One table serves the scene (the object's RGBA) and perception (which hue to segment), so that a
colour name means the same thing on both sides. RGB components are in [0, 1]; ``hue_deg`` is the
hue on the 0–360° circle, ``None`` for the achromatic colours that colour segmentation cannot
isolate from a grey robot.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

__all__ = ["NAMED_COLORS", "NamedColor", "color_names", "named_color"]


@dataclass(frozen=True)
class NamedColor:
    name: str
    rgb: tuple[float, float, float]

    @property
    def hue_deg(self) -> float | None:
        """Hue in degrees, or None when the colour has (almost) no saturation."""
        h, _, s = colorsys.rgb_to_hls(*self.rgb)
        return None if s < 0.2 else 360.0 * h

    @property
    def segmentable(self) -> bool:
        """Whether colour segmentation can find it (saturated hue)."""
        return self.hue_deg is not None


NAMED_COLORS: dict[str, NamedColor] = {
    c.name: c
    for c in (
        NamedColor("red", (0.85, 0.08, 0.08)),
        NamedColor("orange", (0.95, 0.45, 0.05)),
        NamedColor("yellow", (0.90, 0.80, 0.05)),
        NamedColor("green", (0.10, 0.70, 0.15)),
        NamedColor("cyan", (0.05, 0.75, 0.80)),
        NamedColor("blue", (0.10, 0.20, 0.85)),
        NamedColor("purple", (0.55, 0.15, 0.75)),
        NamedColor("magenta", (0.85, 0.10, 0.65)),
        NamedColor("white", (0.95, 0.95, 0.95)),
        NamedColor("black", (0.05, 0.05, 0.05)),
        NamedColor("grey", (0.50, 0.50, 0.50)),
    )
}


def color_names() -> tuple[str, ...]:
    return tuple(NAMED_COLORS)


def named_color(name: str) -> NamedColor:
    try:
        return NAMED_COLORS[name]
    except KeyError:
        raise KeyError(f"unknown colour {name!r}; colours: {', '.join(NAMED_COLORS)}") from None
