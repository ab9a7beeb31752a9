"""Robot profiles: the names and mounting poses a mission can refer to.

A profile is a YAML file ``<name>.yaml`` holding no code (docs/robots.md). The shipped ones sit
next to this module; a user's may sit in folders named by ``--robots DIR`` on the command line or
by the ``SOTLANG_ROBOTS`` environment variable (folders separated by ``os.pathsep``), which are
searched first, so a user's profile may stand in for a shipped one of the same name. A mission
names its robot; it never names a file. Loading a profile needs only PyYAML, so that the language
checker can resolve names without importing Pinocchio or MuJoCo; the kinematic model built from it
lives in :mod:`runtime.robots.model`.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from functools import cache
from pathlib import Path
from typing import Any, TypeVar

import yaml

from runtime.errors import ProfileError

__all__ = [
    "PROFILE_DIR",
    "ROBOTS_ENV",
    "BalanceSpec",
    "CameraSpec",
    "EstimationSpec",
    "FootSpec",
    "FrameSpec",
    "GraspSpec",
    "GripperJoint",
    "GripperSpec",
    "ImuNoiseSpec",
    "ModelSource",
    "RobotProfile",
    "SensorSpec",
    "ServoGains",
    "ServoSpec",
    "WalkingSpec",
    "available_robots",
    "find_profile",
    "load_profile",
    "load_profile_file",
    "profile_dirs",
]

PROFILE_DIR = Path(__file__).resolve().parent
ROBOTS_ENV = "SOTLANG_ROBOTS"  # folders of a user's profiles, searched before PROFILE_DIR


@dataclass(frozen=True)
class FrameSpec:
    """An operational frame rigidly attached to a frame of the URDF.

    ``xyz`` (m) and ``rpy`` (rad, roll-pitch-yaw about the parent's fixed axes) give the pose of
    this frame in ``parent``.
    """

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class CameraSpec:
    """A pinhole camera. Its optical frame has Z forward, X right and Y down (image axes)."""

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    width: int  # pixels
    height: int  # pixels
    fovy_deg: float  # vertical field of view, degrees

    @property
    def focal_px(self) -> float:
        """Focal length in pixels, f = (h/2) / tan(fovy/2); square pixels."""
        import math

        return 0.5 * self.height / math.tan(math.radians(self.fovy_deg) / 2.0)

    def as_frame(self) -> FrameSpec:
        return FrameSpec(self.name, self.parent, self.xyz, self.rpy)


@dataclass(frozen=True)
class GraspSpec:
    """When a gripper's own sensors say it holds something (:mod:`runtime.estimation.grasp`):
    commanded closed, stopped (|q̇| ≤ ``stall_speed``, rad/s) more than ``closed_margin`` (rad)
    short of its closed position, its motor's |effort| ≥ ``effort`` (N·m), all for ``settle``
    (s); the object is the estimate nearest the grip frame, within ``reach`` (m)."""

    stall_speed: float = 0.05
    closed_margin: float = 0.05
    effort: float = 0.5
    settle: float = 0.05
    reach: float = 0.08
    # N: with a wrist force sensor, the most its force (in the world's axes) may differ from the
    # hand's own weight (the hand carrying the object, not pushing on what still holds it)
    max_load: float | None = None


@dataclass(frozen=True)
class GripperJoint:
    """One joint of a gripper: its name and its open and closed positions (rad)."""

    name: str
    open: float
    closed: float

    @property
    def moves(self) -> bool:
        """Whether a close command moves it (a joint whose open and closed positions are the
        same is held where it is: a thumb's rotation that sets where the thumb closes)."""
        return self.closed != self.open


@dataclass(frozen=True)
class GripperSpec:
    """A gripper: its joints (a close command drives each from its open position to its closed
    one, all together), its grip frame, when its sensors say it holds something, and how long
    it takes to close (``closing_time`` s; None: each joint at its velocity limit). In the
    simulation its joints get ``damping`` (N·m·s/rad) and ``friction`` (N·m of dry friction)
    instead of the URDF's (None: the URDF's)."""

    name: str
    joints: tuple[GripperJoint, ...]
    frame: str
    grasp: GraspSpec = GraspSpec()
    closing_time: float | None = None
    damping: float | None = None
    friction: float | None = None

    def __post_init__(self) -> None:
        if not self.joints:
            raise ValueError(f"gripper {self.name!r} has no joint")
        if not any(j.moves for j in self.joints):
            raise ValueError(f"gripper {self.name!r}: no joint moves between open and closed")

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)


@dataclass(frozen=True)
class FootSpec:
    """A foot: its sole frame and its contact rectangle (length along X, width along Y, m)."""

    side: str
    frame: str
    size: tuple[float, float]


@dataclass(frozen=True)
class ModelSource:
    """Where the robot's model files come from.

    With ``package`` (a wheel such as example-robot-data that installs its files under
    ``cmeel.prefix/share``), ``urdf`` and ``srdf`` are relative to that package's folder and the
    URDF's ``package://<package>/`` URIs resolve there. Without one, they are relative to
    ``root``, the profile's own folder (or absolute), and the URDF's relative mesh paths are
    relative to the URDF's folder, as ROS reads them.

    ``posture`` is where a run starts: the name of one of the SRDF's reference configurations,
    or, for a robot that ships no SRDF (``srdf`` None), the joint positions themselves
    (joint -> rad; a joint not given is at 0, or at the nearer limit when 0 is outside them).
    """

    package: str | None
    urdf: str
    srdf: str | None
    posture: str | Mapping[str, float]
    base: str
    root: Path  # the folder of the profile file
    # m: the robot's meshes drawn simplified to this size (runtime.sim.decimate), for a URDF
    # whose meshes are too fine for the software renderer at speed (None: drawn as they are)
    render_cell: float | None = None

    def _folder(self) -> Path:
        if self.package is None:
            return self.root
        from runtime.robots.assets import package_share  # only when the files are read

        return package_share(self.package) / self.package

    def urdf_path(self) -> Path:
        return self._folder() / self.urdf

    def srdf_path(self) -> Path | None:
        return None if self.srdf is None else self._folder() / self.srdf

    def urdf_text(self) -> str:
        """The URDF with its mesh references made absolute paths."""
        path = self.urdf_path()
        text = path.read_text(encoding="utf-8")
        if self.package is None:
            return _absolute_mesh_paths(text, path.parent)
        from runtime.robots.assets import resolve_package_uris

        return resolve_package_uris(text, self.package)


@dataclass(frozen=True)
class ServoGains:
    """Gains of a group of joint position servos in simulation (the law is in
    :mod:`runtime.sim.servos`)."""

    saturation: float  # rad: position error at which kp·error = τ_max
    damping_ratio: float  # ζ of the joint with the rest of the robot held still
    armature: float  # kg·m²: reflected rotor inertia
    integral_rate: float  # 1/s: ki/kp
    integral_limit: float  # fraction of τ_max the integral term may supply
    gravity_compensation: bool = False  # feed forward the gravity torque g(q) (within τ_max)


@dataclass(frozen=True)
class ServoSpec:
    """A group of actuated joints that share servo gains (``servos:`` in the profile)."""

    name: str
    joints: tuple[str, ...]  # joint names, groups expanded
    gains: ServoGains


@dataclass(frozen=True)
class ImuNoiseSpec:
    """The IMU's noise at ``--fault imu_noise=1`` (a datasheet's figures; see the profile).

    ``tilt_rms``/``heading_rms`` (rad): the attitude output's error, a first-order Gauss-Markov
    process of that RMS and ``attitude_correlation`` (s); ``gyro_density`` (rad/s/√Hz) and
    ``accel_density`` (m/s²/√Hz): white noise densities; ``gyro_bias`` (rad/s) and
    ``accel_bias`` (m/s²): the standard deviation of a constant bias drawn per run."""

    tilt_rms: float = 0.0
    heading_rms: float = 0.0
    attitude_correlation: float = 0.5
    gyro_density: float = 0.0
    gyro_bias: float = 0.0
    accel_density: float = 0.0
    accel_bias: float = 0.0


@dataclass(frozen=True)
class SensorSpec:
    """Where the proprioceptive sensors are: the IMU's frame and each foot's 6-axis force/torque
    sensor frame (side -> frame; z up out of the sole), with the IMU's datasheet noise, and the
    grippers' wrist force sensors (gripper -> frame on the body that carries the hand: the
    force between it and its parent)."""

    imu: FrameSpec
    force_torque: Mapping[str, FrameSpec]
    imu_noise: ImuNoiseSpec = ImuNoiseSpec()
    wrists: Mapping[str, FrameSpec] = field(default_factory=dict)


@dataclass(frozen=True)
class EstimationSpec:
    """The base estimator's parameters (:mod:`runtime.estimation.base`): the share of the feet's
    vertical load at which the other foot becomes the anchor, and the cutoff (Hz) of the
    low-pass on the base velocity."""

    anchor_share: float = 0.6
    velocity_cutoff: float = 10.0


@dataclass(frozen=True)
class BalanceSpec:
    """How the robot keeps its balance and when it has fallen (``balance:`` in the profile).

    The stabiliser's gains (:class:`runtime.balance.StabilizerGains`): ``com_p`` (m of pelvis
    shift per m of capture-point error), ``com_i`` (1/s), ``max_shift`` (m) and the cutoff (Hz)
    of its low-pass on the CoM velocity. The robot has fallen when its base is lower than
    ``fall_height`` (m) or tilted more than ``fall_tilt`` (rad) from upright."""

    com_p: float = 0.5
    com_i: float = 8.0
    max_shift: float = 0.05
    velocity_cutoff: float = 10.0
    fall_height: float = 0.6
    fall_tilt: float = math.radians(35.0)


@dataclass(frozen=True)
class WalkingSpec:
    """The walking pattern's robot figures (``walking:`` in the profile): ``step_width`` (m),
    the distance between the feet's centres that plans assume where the robot's stance does not
    tell (a plan's curvature check, the end of a plan a next one chains from, the sideways
    steps of a ``to``); the pattern itself measures the stance it starts from."""

    step_width: float = 0.17


@dataclass(frozen=True)
class RobotProfile:
    """Everything a mission may name on a robot, and how to build its model."""

    name: str
    description: str
    model: ModelSource
    joint_groups: Mapping[str, tuple[str, ...]]  # group -> joint names, groups expanded
    frames: Mapping[str, FrameSpec]
    cameras: Mapping[str, CameraSpec]
    grippers: Mapping[str, GripperSpec]
    feet: Mapping[str, FootSpec]
    servos: Mapping[str, ServoSpec]  # servo group -> joints and gains, in actuator order
    path: Path
    sensors: SensorSpec | None = None  # IMU and foot force/torque sensors (the robot port)
    estimation: EstimationSpec = EstimationSpec()
    #: The joint groups the reports draw in the joint-velocity figure (the paper's Fig. 5:
    #: chest, head, right arm on Talos); default: every controlled joint.
    figure_groups: tuple[str, ...] = ("controlled",)
    balance: BalanceSpec = BalanceSpec()
    walking: WalkingSpec = WalkingSpec()


_RELATIVE_FILENAME = re.compile(r'filename="(?![a-z]+://)(?!/)([^"]+)"')


def _absolute_mesh_paths(urdf: str, folder: Path) -> str:
    """``filename="meshes/x.stl"`` -> ``filename="<folder>/meshes/x.stl"`` (URIs kept)."""
    return _RELATIVE_FILENAME.sub(lambda m: f'filename="{(folder / m.group(1)).resolve()}"', urdf)


def profile_dirs() -> tuple[Path, ...]:
    """The folders searched for ``<name>.yaml``, first match wins: ``SOTLANG_ROBOTS``'s folders
    in their order (``--robots`` prepends to it), then the shipped profiles'."""
    user = [Path(p) for p in os.environ.get(ROBOTS_ENV, "").split(os.pathsep) if p]
    return (*user, PROFILE_DIR)


def available_robots() -> tuple[str, ...]:
    """Names of the robots that have a profile in any searched folder, sorted."""
    names = {p.stem for d in profile_dirs() if d.is_dir() for p in d.glob("*.yaml")}
    return tuple(sorted(names))


def find_profile(name: str) -> Path:
    """The file of robot ``name``'s profile; :class:`ProfileError` lists the known robots."""
    for folder in profile_dirs():
        path = folder / f"{name}.yaml"
        if path.is_file():
            return path
    known = ", ".join(available_robots()) or "none"
    user = [str(d) for d in profile_dirs()[:-1]]
    where = f" (searched {', '.join(user)} and the shipped profiles)" if user else ""
    raise ProfileError(f"unknown robot {name!r}; known robots: {known}{where}")


def load_profile(name: str) -> RobotProfile:
    """Load the profile of robot ``name``; :class:`ProfileError` lists the known robots."""
    return load_profile_file(find_profile(name))


@cache
def load_profile_file(path: Path) -> RobotProfile:
    """Load the profile in file ``path`` (a ``<name>.yaml`` whose ``name`` is its stem)."""
    path = Path(path).resolve()
    if not path.is_file():
        raise ProfileError(f"{path}: no such profile file")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if mark is None:  # no position: yaml's whole message
            raise ProfileError(f"{path}: not valid YAML: {exc}") from exc
        problem = getattr(exc, "problem", None) or "syntax error"
        context = getattr(exc, "context", None)
        raise ProfileError(
            f"{path}:{mark.line + 1}:{mark.column + 1}: not valid YAML: {problem}"
            + (f" ({context})" if context else "")
        ) from exc
    try:
        return _build(raw, path)
    except KeyError as exc:
        raise ProfileError(
            f"{path}: malformed profile: no {exc.args[0]!r} where one is needed "
            "(docs/robots.md lists each section's fields)"
        ) from exc
    except (AttributeError, TypeError, ValueError) as exc:  # a section of a wrong shape
        raise ProfileError(
            f"{path}: malformed profile: a section or value of the wrong shape ({exc})"
        ) from exc


def _build(raw: dict[str, Any], path: Path) -> RobotProfile:
    if not isinstance(raw, dict):
        raise ProfileError(f"{path}: a profile is a mapping of sections (name, model, ...)")
    if raw.get("name") != path.stem:
        raise ProfileError(
            f"{path}: its name is {raw.get('name')!r}; a profile's name is its file's stem "
            f"({path.stem!r}), the name a mission's robot line uses"
        )
    m = raw["model"]
    package, srdf, posture = m.get("package"), m.get("srdf"), m["posture"]
    if isinstance(posture, Mapping):
        posture = {str(j): float(v) for j, v in posture.items()}
    elif srdf is None:
        raise ProfileError(
            f"{path}: model.posture {posture!r} names a posture of the SRDF, but model.srdf is "
            "not given; give the SRDF, or the posture's joint positions (joint: rad)"
        )
    model = ModelSource(
        None if package is None else str(package),
        m["urdf"],
        None if srdf is None else str(srdf),
        posture if isinstance(posture, Mapping) else str(posture),
        m["base"],
        path.parent,
        None if m.get("render_cell") is None else float(m["render_cell"]),
    )
    groups = _expand_groups(raw["joint_groups"], path)
    frames = {
        n: FrameSpec(n, f["parent"], _vec3(f["xyz"]), _vec3(f["rpy"]))
        for n, f in raw["frames"].items()
    }
    cameras = {
        n: CameraSpec(
            n,
            c["parent"],
            _vec3(c["xyz"]),
            _vec3(c["rpy"]),
            int(c["resolution"][0]),
            int(c["resolution"][1]),
            float(c["fovy_deg"]),
        )
        for n, c in raw["cameras"].items()
    }
    grippers = {n: _gripper(n, g, path) for n, g in raw["grippers"].items()}
    feet = {
        s: FootSpec(s, f["frame"], (float(f["size"][0]), float(f["size"][1])))
        for s, f in raw["feet"].items()
    }
    for g in grippers.values():
        if g.frame not in frames:
            raise ProfileError(f"{path}: gripper {g.name!r} names unknown frame {g.frame!r}")
    servos = _servos(raw["servos"], groups, grippers, path)
    sensors = _sensors(raw["sensors"], feet, grippers, path) if "sensors" in raw else None
    estimation = EstimationSpec(**{k: float(v) for k, v in raw.get("estimation", {}).items()})
    balance_raw = {k: float(v) for k, v in raw.get("balance", {}).items()}
    if "fall_tilt_deg" in balance_raw:
        balance_raw["fall_tilt"] = math.radians(balance_raw.pop("fall_tilt_deg"))
    balance = _section(BalanceSpec, balance_raw, "balance", path)
    walking = _section(
        WalkingSpec, {k: float(v) for k, v in raw.get("walking", {}).items()}, "walking", path
    )
    figure = tuple(raw.get("figures", {}).get("joint_velocities", ("controlled",)))
    for g in figure:
        if g not in groups or not set(groups[g]) <= set(groups["controlled"]):
            raise ProfileError(
                f"{path}: figures.joint_velocities names {g!r}, not a joint group of "
                "controlled joints"
            )
    return RobotProfile(
        raw["name"],
        str(raw.get("description", "")).strip(),
        model,
        groups,
        frames,
        cameras,
        grippers,
        feet,
        servos,
        path,
        sensors,
        estimation,
        figure,
        balance,
        walking,
    )


_Section = TypeVar("_Section")


def _section(cls: type[_Section], values: Mapping[str, float], key: str, path: Path) -> _Section:
    """``cls(**values)``, an unknown key named with the known ones."""
    known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(values) - known)
    if unknown:
        raise ProfileError(
            f"{path}: {key}: unknown {', '.join(unknown)}; known: {', '.join(sorted(known))}"
        )
    return cls(**values)


def _gripper(name: str, raw: Mapping[str, Any], path: Path) -> GripperSpec:
    """A ``grippers:`` entry: ``joint``, ``open`` and ``closed`` for a one-joint gripper, or
    ``joints`` (joint -> its ``open`` and ``closed``) for a hand of several."""
    if "joints" in raw:
        if "joint" in raw:
            raise ProfileError(f"{path}: gripper {name!r} gives both joint and joints")
        joints = tuple(
            GripperJoint(j, float(v["open"]), float(v["closed"])) for j, v in raw["joints"].items()
        )
    else:
        joints = (GripperJoint(raw["joint"], float(raw["open"]), float(raw["closed"])),)

    def number(key: str) -> float | None:
        return None if raw.get(key) is None else float(raw[key])

    try:
        return GripperSpec(
            name,
            joints,
            raw["frame"],
            GraspSpec(**{k: float(v) for k, v in raw.get("grasp", {}).items()}),
            number("closing_time"),
            number("damping"),
            number("friction"),
        )
    except ValueError as exc:
        raise ProfileError(f"{path}: {exc}") from None


def _sensors(
    raw: Mapping[str, Any],
    feet: Mapping[str, FootSpec],
    grippers: Mapping[str, GripperSpec],
    path: Path,
) -> SensorSpec:
    """The ``sensors:`` section: the IMU's frame ``sensor:imu``, one force/torque frame
    ``sensor:<side>_force`` per foot and the wrists' ``sensor:<gripper>_wrist`` (frames added to
    the models under these names)."""

    def frame(name: str, f: Mapping[str, Any]) -> FrameSpec:
        return FrameSpec(name, f["parent"], _vec3(f["xyz"]), _vec3(f["rpy"]))

    force = {side: frame(f"sensor:{side}_force", f) for side, f in raw["force_torque"].items()}
    if set(force) != set(feet):
        raise ProfileError(
            f"{path}: sensors.force_torque needs one sensor per foot ({', '.join(feet)}), "
            f"got {', '.join(force) or 'none'}"
        )
    noise = ImuNoiseSpec(**{k: float(v) for k, v in raw.get("imu_noise", {}).items()})
    wrists = {g: frame(f"sensor:{g}_wrist", f) for g, f in raw.get("wrists", {}).items()}
    unknown = sorted(set(wrists) - set(grippers))
    if unknown:
        raise ProfileError(
            f"{path}: sensors.wrists names {', '.join(unknown)}, not a gripper; grippers: "
            f"{', '.join(grippers) or 'none'}"
        )
    return SensorSpec(frame("sensor:imu", raw["imu"]), force, noise, wrists)


def _servos(
    raw: Mapping[str, Mapping[str, Any]],
    groups: Mapping[str, tuple[str, ...]],
    grippers: Mapping[str, GripperSpec],
    path: Path,
) -> dict[str, ServoSpec]:
    """The servo groups, each actuated joint (the ``controlled`` group's, the grippers') in
    exactly one."""
    out: dict[str, ServoSpec] = {}
    for name, s in raw.items():
        joints = tuple(j for item in s["joints"] for j in groups.get(item, (item,)))
        gains = ServoGains(
            float(s["saturation"]),
            float(s["damping_ratio"]),
            float(s["armature"]),
            float(s["integral_rate"]),
            float(s["integral_limit"]),
            bool(s.get("gravity_compensation", False)),
        )
        out[name] = ServoSpec(name, joints, gains)
    actuated = [*groups["controlled"], *(j for g in grippers.values() for j in g.joint_names)]
    listed = [j for spec in out.values() for j in spec.joints]
    missing = [j for j in actuated if j not in listed]
    extra = sorted({j for j in listed if listed.count(j) > 1 or j not in actuated})
    if missing or extra:
        raise ProfileError(
            f"{path}: every actuated joint needs exactly one servo group; "
            f"without one: {', '.join(missing) or 'none'}; "
            f"twice or not actuated: {', '.join(extra) or 'none'}"
        )
    return out


def _expand_groups(raw: Mapping[str, list[str]], path: Path) -> dict[str, tuple[str, ...]]:
    """Expand group references (an entry naming another group) into joint names, in order."""
    out: dict[str, tuple[str, ...]] = {}

    def expand(name: str, seen: tuple[str, ...]) -> tuple[str, ...]:
        if name in seen:
            raise ProfileError(f"{path}: joint group cycle {' -> '.join((*seen, name))}")
        joints: list[str] = []
        for item in raw[name]:
            joints.extend(expand(item, (*seen, name)) if item in raw else (item,))
        return tuple(joints)

    for name in raw:
        out[name] = expand(name, ())
    return out


def _vec3(v: list[float]) -> tuple[float, float, float]:
    if len(v) != 3:
        raise ValueError(f"expected 3 numbers, got {v!r}")
    return (float(v[0]), float(v[1]), float(v[2]))
