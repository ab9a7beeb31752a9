"""What a name means, as Markdown: the texts of hover and of completion items' documentation.

Every text comes from the registry that defines the thing, never from a copy: a signature from
:mod:`sotlang.signatures` through the reference page's own renderer
(:func:`sotlang.docgen.signature_lines`, so a hover says what ``docs/signatures.md`` says), a
robot name from its profile, a unit from :data:`sotlang.units.ATOMS`, a declared name from the
index the worker built from lint's checked mission (a const's value in SI, a task's gain).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from runtime.colors import NAMED_COLORS
from runtime.errors import ProfileError
from runtime.robots.profile import RobotProfile, load_profile
from sotlang.docgen import default_text, signature_lines
from sotlang.lsp.index import Index, Symbol
from sotlang.signatures import (
    CONSTRAINTS,
    FUNCTIONS,
    MOTIONS,
    PLANS,
    POSTURE_WORDS,
    SHAPES,
    TARGETS,
    TASK_KINDS,
    Param,
    Signature,
)
from sotlang.units import UnitError, parse_unit

__all__ = [
    "REGISTRIES",
    "call_signature",
    "describe_param",
    "describe_robot_name",
    "describe_signature",
    "describe_symbol",
    "describe_unit",
    "describe_word",
    "profile",
    "robot_kinds",
]

#: The registries of callable things, by the statement whose calls they name (first: the
#: likeliest; a nested ``point(...)`` in a task, functions in rules and ``on entry``).
REGISTRIES: dict[str | None, tuple[Mapping[str, Signature], ...]] = {
    "task": (TASK_KINDS, TARGETS),
    "object": (SHAPES,),
    "motion": (MOTIONS,),
    "plan": (PLANS,),
    "avoid": (CONSTRAINTS,),
    "when": (FUNCTIONS,),
    "on": (FUNCTIONS,),
}
_ALL = (TASK_KINDS, TARGETS, FUNCTIONS, SHAPES, MOTIONS, PLANS, CONSTRAINTS)


def call_signature(name: str, statement: str | None) -> Signature | None:
    """The signature a call named ``name`` has in a statement of that keyword."""
    for registry in (*REGISTRIES.get(statement, ()), *_ALL):
        if name in registry:
            return registry[name]
    return None


def describe_signature(sig: Signature) -> str:
    return "\n".join([f"```sot\n{sig}\n```", "", *signature_lines(sig)]).rstrip() + "\n"


def describe_param(sig: Signature, p: Param) -> str:
    q = getattr(p.type, "dim", None)
    unit = getattr(q, "si_unit", "")
    parts = [f"`{p.name}` of `{sig.name}`: {p.type.name}", f"default: {default_text(p)}"]
    if p.range is not None:
        parts.append(p.range.describe(unit))
    text = "; ".join(parts) + "."
    return f"```sot\n{sig}\n```\n\n{text}" + (f"\n\n{p.doc}" if p.doc else "")


def describe_symbol(sym: Symbol, index: Index) -> str:
    out = [f"```sot\n{sym.text}\n```", ""]
    if sym.kind == "const" and sym.value:
        out.append(f"**const** `{sym.name}` = {sym.value} (SI)")
    elif sym.value:
        out.append(f"**{sym.kind}** `{sym.name}`: {sym.value}")
    else:
        out.append(f"**{sym.kind}** `{sym.name}`")
    if sym.kind == "task" and sym.name in index.stack:
        rank = index.stack.index(sym.name) + 1
        out.append(f"\nIn the initial stack: priority {rank} of {len(index.stack)}.")
    return "\n".join(out) + "\n"


def profile(robot: str | None) -> RobotProfile | None:
    """The robot's profile (cached by :func:`load_profile`), or None if it has none."""
    if robot is None:
        return None
    try:
        return load_profile(robot)
    except ProfileError:
        return None


def robot_kinds(p: RobotProfile, name: str) -> list[str]:
    """What ``name`` is on the robot: ``group``, ``frame``, ``camera``, ``gripper``."""
    tables = {"group": p.joint_groups, "frame": p.frames, "camera": p.cameras}
    kinds = [k for k, table in tables.items() if name in table]
    return kinds + (["gripper"] if name in p.grippers else [])


def describe_robot_name(p: RobotProfile, name: str) -> str | None:
    parts = []
    if name in p.joint_groups:
        joints = p.joint_groups[name]
        listed = "\n".join(f"- `{j}`" for j in joints)
        parts.append(f"**joint group** `{name}` of {p.name}: {len(joints)} joints\n\n{listed}")
    if name in p.frames:
        f = p.frames[name]
        xyz = ", ".join(f"{v:.4g}" for v in f.xyz)
        parts.append(f"**frame** `{name}` of {p.name}: on `{f.parent}` at ({xyz}) m")
    if name in p.cameras:
        c = p.cameras[name]
        parts.append(
            f"**camera** `{name}` of {p.name}: {c.width}×{c.height} px, vertical field of view "
            f"{c.fovy_deg:g}°, focal length {c.focal_px:.1f} px, on `{c.parent}`"
        )
    if name in p.grippers:
        g = p.grippers[name]
        listed = ", ".join(
            f"`{j.name}` (open {j.open:g} rad, closed {j.closed:g} rad)" for j in g.joints
        )
        parts.append(
            f"**gripper** `{name}` of {p.name}: joint{'s' if len(g.joints) > 1 else ''} "
            f"{listed}, grip frame `{g.frame}`"
        )
    return "\n\n".join(parts) + "\n" if parts else None


def describe_unit(text: str) -> str | None:
    try:
        dim, factor = parse_unit(text)
    except UnitError:
        return None
    si = dim.si_unit or "(a number)"
    return f"**unit** `{text}`: {dim.name}; 1 {text} = {factor:.6g} {si}\n"


def describe_word(word: str) -> str | None:
    """The built-in words that are neither calls nor robot names: ``time``, posture words,
    colours."""
    if word in FUNCTIONS and FUNCTIONS[word].bare:
        return describe_signature(FUNCTIONS[word])
    if word in POSTURE_WORDS:
        return f"**posture target** `{word}`: {POSTURE_WORDS[word]}\n"
    if word in NAMED_COLORS:
        c = NAMED_COLORS[word]
        rgb = ", ".join(f"{v:g}" for v in c.rgb)
        hue = c.hue_deg
        seg = f"hue {hue:.0f}°" if hue is not None and math.isfinite(hue) else "not segmentable"
        return f"**colour** `{word}`: RGB ({rgb}), {seg}\n"
    return None
