"""``sotlang robots`` (the profiles a mission may name) and ``sotlang robot check PROFILE``.

``robot check`` is what a user runs while writing a profile for a new URDF (docs/robots.md): it
loads the profile, then the robot in Pinocchio and in MuJoCo, and says what is missing or
disagrees, each problem on its own line, all of them at once:

1. the profile file itself (YAML, sections, the name that is its file's stem);
2. every name it gives that the URDF lacks (joints of the groups, parents of frames and cameras,
   gripper joints, the base link), with the nearest URDF name;
3. the Pinocchio model (the free-flyer base, the SRDF's posture, the frames added);
4. the MuJoCo model beside it: the same joints with the same limits, the same total mass;
5. the cameras rendered at the initial posture (``--out DIR`` keeps the images), each saying
   how much of its image is the robot, the floor and the sky, so that a camera mounted
   backwards (over half of its image the robot) is seen at once. (One inside a link sees
   through it, as a rasteriser draws a mesh from outside only: look at its image.)

Exit codes: 0 nothing is wrong, 1 something is (listed), 2 misuse (no such profile).
"""

from __future__ import annotations

import argparse
import difflib
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from runtime.errors import ProfileError
from runtime.reports.printable import printable
from runtime.robots.profile import (
    PROFILE_DIR,
    RobotProfile,
    available_robots,
    find_profile,
    load_profile_file,
)

__all__ = ["add_robot_parsers"]


def add_robot_parsers(
    sub: argparse._SubParsersAction, robots_option: Callable[[argparse.ArgumentParser], None]
) -> None:
    """Add ``robots`` and ``robot check`` to the subcommands of ``sotlang``."""
    p = sub.add_parser("robots", help="list the robot profiles a mission's robot line may name")
    robots_option(p)
    p.set_defaults(handler=_robots)

    robot = sub.add_parser("robot", help="check a robot profile against its models")
    actions = robot.add_subparsers(dest="action", required=True, metavar="ACTION")
    check = actions.add_parser(
        "check",
        help="load a profile in Pinocchio and MuJoCo, compare them, render its cameras",
        description="Check a robot profile (a name, or the path of a .yaml file): every name "
        "it gives against the URDF, the Pinocchio and MuJoCo models against each other, and "
        "its cameras rendered. Exit 0 when nothing is wrong, 1 when something is, 2 on misuse.",
    )
    check.add_argument("profile", metavar="PROFILE", help="a robot's name or a profile file")
    check.add_argument(
        "--out", type=Path, metavar="DIR", help="write each camera's image there (PNG)"
    )
    robots_option(check)
    check.set_defaults(handler=_check)


# --- robots ------------------------------------------------------------------------------------


def _robots(args: argparse.Namespace) -> int:
    names = available_robots()
    if not names:
        print("no robot profiles found")
        return 0
    rows = []
    for name in names:
        path = find_profile(name)
        try:
            p = load_profile_file(path)
        except ProfileError as exc:
            rows.append((name, _where(path), f"(broken: {exc})"))
            continue
        summary = (
            f"{len(p.joint_groups['controlled'])} controlled joints, "
            f"{_count(len(p.cameras), 'camera')} ({', '.join(p.cameras) or 'none'}), "
            f"grippers {', '.join(p.grippers) or 'none'}"
        )
        rows.append((name, _where(path), f"{_first_sentence(p.description)}; {summary}"))
    width = max(len(r[0]) for r in rows)
    for name, where, text in rows:
        print(f"{name:<{width}}  {printable(text)}")
        print(f"{'':<{width}}  {printable(where)}")
    return 0


def _where(path: Path) -> str:
    return f"shipped: {path}" if path.parent == PROFILE_DIR else str(path)


def _first_sentence(text: str) -> str:
    head = text.split(". ")[0].strip().rstrip(".")
    return head or "(no description)"


# --- robot check -------------------------------------------------------------------------------


class _Report:
    """The problems found, printed as they are found."""

    def __init__(self) -> None:
        self.problems = 0

    def ok(self, what: str) -> None:
        print(f"  ok    {printable(what)}")

    def bad(self, what: str) -> None:
        self.problems += 1
        print(f"  FAIL  {printable(what)}")

    def note(self, what: str) -> None:
        print(f"  note  {printable(what)}")


def _check(args: argparse.Namespace) -> int:
    target = str(args.profile)
    try:
        path = Path(target) if target.endswith((".yaml", ".yml")) else find_profile(target)
    except ProfileError as exc:
        print(f"sotlang robot check: {printable(str(exc))}", file=sys.stderr)
        return 2
    if not path.is_file():
        print(f"sotlang robot check: {printable(str(path))}: no such file", file=sys.stderr)
        return 2
    print(f"robot profile {printable(str(path))}")
    report = _Report()
    try:
        profile = load_profile_file(path.resolve())
    except ProfileError as exc:
        report.bad(str(exc))
        return _end(report)
    report.ok(f"profile {profile.name!r} reads ({_first_sentence(profile.description)})")
    urdf = _urdf_names(profile, report)
    if urdf is None:
        return _end(report)
    _names(profile, urdf, report)
    if report.problems:
        report.note("the models are not built while the profile names what the URDF lacks")
        return _end(report)
    robot = _pinocchio(profile, report)
    if robot is not None:
        _mujoco(profile, robot, report)
        _cameras(profile, robot, args.out, report)
    return _end(report)


def _end(report: _Report) -> int:
    if report.problems:
        print(f"{report.problems} problem{'s' if report.problems > 1 else ''} found")
        return 1
    print("no problem found")
    return 0


def _urdf_names(profile: RobotProfile, report: _Report) -> dict[str, set[str]] | None:
    """The URDF's link and joint names (and which joints move), or None if it cannot be read."""
    import xml.etree.ElementTree as ET

    path = profile.model.urdf_path()
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        report.bad(f"URDF {path}: {exc}")
        return None
    except Exception as exc:  # a package that is not installed
        report.bad(f"URDF of {profile.name}: {exc}")
        return None
    srdf = profile.model.srdf_path()
    if srdf is not None and not srdf.is_file():
        report.bad(f"SRDF {srdf}: no such file")
    links = {e.get("name", "") for e in root.findall("link")}  # not a transmission's joints
    joints = {e.get("name", ""): e.get("type", "fixed") for e in root.findall("joint")}
    report.ok(f"URDF {path.name}: {len(links)} links, {len(joints)} joints")
    moving = {j for j, kind in joints.items() if kind != "fixed"}
    return {"link": links | set(joints), "joint": moving, "all_joints": set(joints)}


def _names(profile: RobotProfile, urdf: dict[str, set[str]], report: _Report) -> None:
    """Every name the profile gives, looked up in the URDF."""
    wanted: list[tuple[str, str, str]] = [("link", "model.base", profile.model.base)]
    for group, joints in profile.joint_groups.items():
        wanted += [("joint", f"joint group {group}", j) for j in joints]
    wanted += [("link", f"frame {f.name}'s parent", f.parent) for f in profile.frames.values()]
    wanted += [("link", f"camera {c.name}'s parent", c.parent) for c in profile.cameras.values()]
    wanted += [
        ("joint", f"gripper {g.name}'s joint", j)
        for g in profile.grippers.values()
        for j in g.joint_names
    ]
    if not isinstance(profile.model.posture, str):
        wanted += [("joint", "model.posture", j) for j in profile.model.posture]
    places: dict[tuple[str, str], list[str]] = {}
    for kind, where, name in wanted:
        if name not in urdf[kind]:
            places.setdefault((kind, name), []).append(where)
    missing = len(places)
    for (kind, name), found in places.items():
        first = found[0] + (f" (and {', '.join(found[1:])})" if len(found) > 1 else "")
        if kind == "joint" and name in urdf["all_joints"]:
            report.bad(f"{first}: {name!r} is a fixed joint of the URDF; it cannot move")
        else:
            report.bad(f"{first}: {name!r} is not in the URDF{_did_you_mean(name, urdf[kind])}")
    for foot in profile.feet.values():
        if foot.frame not in profile.frames:
            missing += 1
            report.bad(f"foot {foot.side}: frame {foot.frame!r} is not one of the profile's")
    if not missing:
        counts = (
            _count(len(profile.joint_groups), "joint group"),
            _count(len(profile.frames), "frame"),
            _count(len(profile.cameras), "camera"),
            _count(len(profile.grippers), "gripper"),
        )
        report.ok(f"every name is in the URDF: {', '.join(counts)}")


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _did_you_mean(name: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, sorted(choices), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""


def _pinocchio(profile: RobotProfile, report: _Report) -> Any:
    from runtime.robots.model import build_robot

    try:
        robot = build_robot(profile)
    except Exception as exc:  # every failure of the model is the profile's to report
        report.bad(f"Pinocchio model: {type(exc).__name__}: {exc}")
        return None
    m = robot.model
    posture = profile.model.posture
    start = (
        f"posture {posture!r} from the SRDF"
        if isinstance(posture, str)
        else f"the profile's posture ({len(posture)} joints given)"
    )
    report.ok(
        f"Pinocchio model: nq {m.nq}, nv {m.nv}, {m.njoints - 1} joints, {start}, "
        f"{len(profile.frames) + len(profile.cameras)} frames added"
    )
    return robot


def _mujoco(profile: RobotProfile, robot: Any, report: _Report) -> None:
    import numpy as np

    from runtime.robots.mujoco_model import load_mujoco_spec

    try:
        model = load_mujoco_spec(profile).compile()
    except Exception as exc:  # MuJoCo's compiler names the element it could not take
        report.bad(f"MuJoCo model: {type(exc).__name__}: {exc}")
        return
    pm = robot.model
    pin_joints = {pm.names[j]: j for j in range(2, pm.njoints)}  # 0 universe, 1 the free flyer
    mj_joints = {model.joint(j).name: j for j in range(model.njnt)}
    only_pin = sorted(set(pin_joints) - set(mj_joints))
    only_mj = sorted(set(mj_joints) - set(pin_joints) - {"root_joint"})
    if only_pin or only_mj:
        report.bad(
            f"joints differ: only in Pinocchio {only_pin or 'none'}, only in MuJoCo "
            f"{only_mj or 'none'}"
        )
    limits = []
    for name, j in pin_joints.items():
        if name not in mj_joints or pm.joints[j].nq != 1:
            continue
        k = mj_joints[name]
        lo, hi = (
            pm.lowerPositionLimit[pm.joints[j].idx_q],
            pm.upperPositionLimit[pm.joints[j].idx_q],
        )
        mlo, mhi = model.jnt_range[k]
        if model.jnt_limited[k] and (abs(lo - mlo) > 1e-6 or abs(hi - mhi) > 1e-6):
            limits.append(f"{name} [{lo:.4g}, {hi:.4g}] vs [{mlo:.4g}, {mhi:.4g}]")
    if limits:
        report.bad(f"joint limits differ (Pinocchio vs MuJoCo): {'; '.join(limits)}")
    pin_mass = float(sum(i.mass for i in pm.inertias))
    mj_mass = float(np.sum(model.body_mass))
    same_mass = abs(pin_mass - mj_mass) <= 0.01 * max(pin_mass, 1e-9)  # within 1 %
    if not same_mass:
        report.bad(f"total mass differs: Pinocchio {pin_mass:.3f} kg, MuJoCo {mj_mass:.3f} kg")
    if not (only_pin or only_mj or limits) and same_mass:
        report.ok(
            f"MuJoCo model: the same {len(pin_joints)} joints and limits, "
            f"mass {mj_mass:.2f} kg (Pinocchio {pin_mass:.2f} kg)"
        )


def _cameras(profile: RobotProfile, robot: Any, out: Path | None, report: _Report) -> None:
    """Each camera rendered at the initial posture: how much of its image is sky or floor."""
    if not profile.cameras:
        report.note("no cameras: missions cannot use center(...) or visible(...)")
        return
    if len(profile.cameras) < 2:
        report.note("one camera: the camera perception needs two (E705); use perception oracle")
    try:
        from runtime.sim.camera_check import render_cameras

        images = render_cameras(robot)
    except Exception as exc:  # no OpenGL here, or the scene could not be built
        report.bad(f"cameras not rendered: {type(exc).__name__}: {exc}")
        return
    for name, (image, seen) in images.items():
        saved = ""
        if out is not None:
            import cv2

            out.mkdir(parents=True, exist_ok=True)
            target = out / f"{profile.name}_{name}.png"
            cv2.imwrite(str(target), image[:, :, ::-1])
            saved = f", written to {target}"
        c = profile.cameras[name]
        text = (
            f"camera {name}: {c.width}x{c.height} px, {seen['robot']:.0%} of the image is "
            f"the robot, {seen['floor']:.0%} floor, {seen['sky']:.0%} sky{saved}"
        )
        if seen["robot"] > 0.5:
            report.bad(text + " (mounted backwards?)")
        else:
            report.ok(text)
