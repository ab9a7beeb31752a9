"""Names of the ``log.npz`` channels (DESIGN.md §5.3), shared by the engine and the reports.

Per tick: ``t`` (s), ``q`` (nq, Pinocchio order), ``qdot`` (n controlled joints, rad/s), ``com``,
``zmp_ref``, ``zmp`` (3, m, world), ``base`` (7: position, quaternion x y z w), ``active`` (ticks ×
tasks, bool), ``error/<task>`` (NaN while inactive), ``object/<name>/world`` (truth) and
``object/<name>/estimate`` (perception), ``object/<name>/in/<frame>`` (estimate in a gripper
frame), ``pixel/<camera>/<object>`` (measured image point, px; NaN when not seen), ``solve_ms``.
Static: ``task_names``, ``controlled_joints``, ``events_t`` and ``events_label``.
"""

from __future__ import annotations

__all__ = [
    "error",
    "object_estimate",
    "object_in_frame",
    "object_world",
    "parse",
    "pixel",
]


def error(task: str) -> str:
    return f"error/{task}"


def object_world(name: str) -> str:
    return f"object/{name}/world"


def object_estimate(name: str) -> str:
    return f"object/{name}/estimate"


def object_in_frame(name: str, frame: str) -> str:
    return f"object/{name}/in/{frame}"


def pixel(camera: str, obj: str) -> str:
    return f"pixel/{camera}/{obj}"


def parse(channel: str) -> tuple[str, ...]:
    """Split a channel name into its parts: ``pixel/left/ball`` -> ``(pixel, left, ball)``."""
    return tuple(channel.split("/"))
