"""Which joint group moves which frame: hints for a frame given where a group is expected.

``posture(head, 0 deg)`` names the frame ``head`` where a joint group is expected; the
useful answer is the group that moves the head (``neck`` on Talos). The profile says which
URDF link each frame is attached to and which joints each group holds; the URDF's joint tree
links the two: the joints that move a frame are those on the path from its link to the root,
and the one nearest to the frame is the one that moves it most directly. So:

* the groups that move a frame are the smallest groups holding its nearest moving joint
  (``head`` -> ``head_2_joint`` -> ``neck``, not ``upper_body``);
* the frames a group moves are those whose nearest moving joint is in the group.

Nothing here is specific to a robot. The URDF is read with the standard library's XML parser,
once per process, and only when such a hint is wanted (a lint of a valid mission never reads
it). When the model files are not installed, or do not parse, there is simply no hint.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from pathlib import Path

from runtime.robots.profile import RobotProfile

__all__ = ["HINTS", "frames_moved_by", "groups_moving", "nearest_joint"]

_FIXED = {"fixed"}


def _urdf_path(profile: RobotProfile) -> Path | None:
    """The profile's URDF, or None when its package is not installed (no hint then)."""
    try:
        return profile.model.urdf_path()
    except Exception:  # a missing package: hints are a help, never a lint failure
        return None


@cache
def _parents(urdf: Path) -> dict[str, tuple[str, str, bool]] | None:
    """Child link -> (joint, parent link, whether the joint moves), or None if unreadable."""
    import xml.etree.ElementTree as ET  # here: a lint that needs no hint never loads it

    try:
        root = ET.parse(urdf).getroot()
    except Exception:  # not installed, unreadable, not XML: no hint, never a lint failure
        return None
    out: dict[str, tuple[str, str, bool]] = {}
    for j in root.iter("joint"):
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            continue
        moves = j.get("type", "fixed") not in _FIXED
        out[child.get("link", "")] = (j.get("name", ""), parent.get("link", ""), moves)
    return out


def nearest_joint(profile: RobotProfile, frame: str) -> str | None:
    """The moving joint nearest to ``frame`` on its path to the root, or None."""
    spec = profile.frames.get(frame)
    urdf = _urdf_path(profile) if spec else None
    tree = _parents(urdf) if urdf is not None else None
    if spec is None or tree is None:
        return None
    link, seen = spec.parent, set()
    while link in tree and link not in seen:  # a malformed tree with a cycle ends too
        seen.add(link)
        joint, link, moves = tree[link]
        if moves:
            return joint
    return None


def groups_moving(profile: RobotProfile, frame: str) -> tuple[str, ...]:
    """The smallest joint groups that hold the joint nearest to ``frame``."""
    joint = nearest_joint(profile, frame)
    holding = [(len(js), g) for g, js in profile.joint_groups.items() if joint in js]
    if not holding:
        return ()
    least = min(n for n, _ in holding)
    return tuple(g for n, g in holding if n == least)


def frames_moved_by(profile: RobotProfile, group: str) -> tuple[str, ...]:
    """The frames whose nearest moving joint is one of ``group``'s."""
    joints = set(profile.joint_groups.get(group, ()))
    return tuple(f for f in profile.frames if nearest_joint(profile, f) in joints)


def _quoted(names: tuple[str, ...]) -> str:
    return " or ".join(f"'{n}'" for n in names)


def _group_for_frame(profile: RobotProfile, frame: str) -> str | None:
    groups = groups_moving(profile, frame)
    if not groups:
        return None
    what = "the joint group that moves" if len(groups) == 1 else "the joint groups that move"
    return f"did you mean {_quoted(groups)}, {what} the frame '{frame}'?"


def _frame_for_group(profile: RobotProfile, group: str) -> str | None:
    frames = frames_moved_by(profile, group)
    if not frames:
        return None
    if len(frames) == 1:
        return f"did you mean '{frames[0]}', the frame that the joint group '{group}' moves?"
    shown = ", ".join(f"'{f}'" for f in frames[:6]) + (", ..." if len(frames) > 6 else "")
    return f"did you mean one of the frames that the joint group '{group}' moves: {shown}?"


#: (kind expected, kind of the name given) -> the hint, from the profile and the name.
HINTS: dict[tuple[str, str], Callable[[RobotProfile, str], str | None]] = {
    ("group", "frame"): _group_for_frame,
    ("frame", "group"): _frame_for_group,
}
