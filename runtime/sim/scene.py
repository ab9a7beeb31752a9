"""The MuJoCo world, built with :class:`mujoco.MjSpec` from the same URDF as the Pinocchio model.

What is added to :func:`runtime.robots.mujoco_model.load_mujoco_spec`'s robot:

- a floor plane, a sky and one directional light, none casting shadows (software rendering);
- a contact box under each sole (the profile's ``feet[...].size``, its bottom face on the sole
  frame): the only robot geometry touching the floor. Every other robot collision mesh is off,
  except the grippers' palms and fingers, which touch the objects only (bits of
  :mod:`runtime.sim.props`);
- the finger linkages (:mod:`runtime.sim.grippers`) and position servos (:mod:`runtime.sim.servos`);
- the profile's cameras and the ``external`` video camera (:mod:`runtime.sim.cameras`);
- sites ``frame:<name>`` at the profile's operational frames (grip centres, soles, ...);
- the robot's sensors (:mod:`runtime.sim.sensors`): the IMU, the soles' force/torque sensors,
  the joint encoders and the grippers' efforts;
- the mission's objects and their hands (:mod:`runtime.sim.props`), each hand drawn as a
  person's hand and forearm (:mod:`runtime.sim.person`) in its own geom group, which only the
  external view draws.

Physics: ``implicitfast`` integration, elliptic friction cones, Newton solver, 1 ms steps.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from runtime.robots.mujoco_model import load_mujoco_spec
from runtime.robots.profile import RobotProfile
from runtime.sim.cameras import ExternalView, add_external_camera, add_robot_camera
from runtime.sim.contact import DEFAULT_GRIP_CONTACT, GripContact
from runtime.sim.convex import mesh_pieces, read_stl
from runtime.sim.decimate import cluster_vertices
from runtime.sim.errors import SimulationError
from runtime.sim.grippers import add_finger_joints, read_urdf
from runtime.sim.objects import ObjectSpec
from runtime.sim.person import PERSON_GROUP
from runtime.sim.props import CONTACT_FLOOR, CONTACT_GRIP, PropNames, add_object
from runtime.sim.sensors import add_sensors
from runtime.sim.servos import ServoGains, add_servos

__all__ = [
    "COLLISION_GROUP",
    "HIDDEN_GROUP",
    "PERSON_GROUP",
    "Scene",
    "SceneConfig",
    "build_scene",
]

COLLISION_GROUP = 2  # the URDF's collision meshes: drawn by the fast render style, no contacts
HIDDEN_GROUP = 3  # contact boxes: simulated, never drawn
# PERSON_GROUP (4): the person's drawn hands: drawn by the external view only, never simulated


@dataclass(frozen=True)
class SceneConfig:
    """Physical and visual parameters of the world (SI units)."""

    physics_dt: float = 0.001  # s
    floor_friction: float = 1.0  # rubber sole on a floor
    sole_thickness: float = 0.02  # m, height of the sole contact boxes
    external: ExternalView = field(default_factory=ExternalView)
    grip: GripContact = DEFAULT_GRIP_CONTACT  # fingers and palm <-> objects
    gains: Mapping[str, ServoGains] | None = None  # servo group -> gains; None: the profile's
    person: bool = True  # draw the person's hand holding each object (the physics is the same)


@dataclass(frozen=True)
class Scene:
    """The compiled world and where its parts are."""

    model: mujoco.MjModel
    profile: RobotProfile
    config: SceneConfig
    actuated: tuple[str, ...]  # joints in actuator order: ``controlled``, then the grippers
    objects: tuple[ObjectSpec, ...]
    finger_bodies: Mapping[str, tuple[str, ...]]  # gripper -> bodies its joint moves


def build_scene(
    profile: RobotProfile,
    objects: Sequence[ObjectSpec] = (),
    config: SceneConfig | None = None,
    joints: Sequence[str] = (),
) -> Scene:
    """Build and compile the world; object names must be unique (any name: they have their
    own MJCF namespace, :class:`runtime.sim.props.PropNames`). ``joints``: the robot model's
    actuated joints, in its order (their encoders; none without)."""
    config = config or SceneConfig()
    if not (0.0 < config.physics_dt <= 0.001):
        raise SimulationError(f"physics_dt must be in (0, 0.001] s, got {config.physics_dt!r}")
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        raise SimulationError(f"object names must be unique, got {names}")
    spec = load_mujoco_spec(profile)
    _set_options(spec, config)
    for geom in spec.geoms:  # the URDF's collision meshes: no contacts (grippers: see below)
        if geom.contype or geom.conaffinity:
            geom.contype = geom.conaffinity = 0
            geom.group = COLLISION_GROUP
    _add_environment(spec, config)
    _add_soles(spec, profile, config)
    fingers = add_finger_joints(spec, profile, read_urdf(profile))
    _enable_grip_contacts(spec, profile, fingers, config.grip)  # reads the meshes' files
    if profile.model.render_cell is not None:
        _coarsen_meshes(spec, profile.model.render_cell)
    actuated = add_servos(spec, profile, config.gains)
    _add_frame_sites(spec, profile)
    if profile.sensors is not None:
        add_sensors(spec, profile, joints)
    for camera in profile.cameras.values():
        add_robot_camera(spec, camera)
    add_external_camera(spec, profile.model.base, _com_at_neutral(spec), config.external)
    taken = {b.name for b in spec.bodies} | {g.name for g in spec.geoms}
    for obj in objects:  # objects have their own MJCF namespace (runtime.sim.props.PropNames)
        clash = {PropNames(obj.name).body, PropNames(obj.name).hand} & taken
        if clash:
            raise SimulationError(
                f"object {obj.name!r}: the scene already has a body or geom {clash.pop()!r}"
            )
        add_object(spec, obj, config.grip, config.person)
    widths = [c.width for c in profile.cameras.values()] + [config.external.resolution[0]]
    heights = [c.height for c in profile.cameras.values()] + [config.external.resolution[1]]
    spec.visual.global_.offwidth = max(widths)
    spec.visual.global_.offheight = max(heights)
    model = spec.compile()
    return Scene(model, profile, config, actuated, tuple(objects), fingers)


def _coarsen_meshes(spec: mujoco.MjSpec, cell: float) -> None:
    """The robot's STL meshes replaced by copies simplified to ``cell`` (m), for drawing
    (:mod:`runtime.sim.decimate`; their scale kept, so the grid is ``cell`` in the scaled mesh)."""
    for mesh in spec.meshes:
        if not str(mesh.file).lower().endswith(".stl"):
            continue
        scale = float(np.max(np.abs(mesh.scale))) or 1.0
        vertices, faces = cluster_vertices(read_stl(mesh.file), cell / scale)
        if not len(faces):  # smaller than a cell: kept as it is
            continue
        mesh.file = ""
        mesh.uservert = vertices.ravel().tolist()
        mesh.userface = faces.ravel().tolist()


def _set_options(spec: mujoco.MjSpec, config: SceneConfig) -> None:
    spec.option.timestep = config.physics_dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    spec.option.impratio = config.grip.impratio


def _add_environment(spec: mujoco.MjSpec, config: SceneConfig) -> None:
    sky = spec.add_texture()
    sky.name = "sky"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1 = [0.55, 0.68, 0.85]
    sky.rgb2 = [0.95, 0.95, 0.97]
    sky.width = sky.height = 256
    grid = spec.add_texture()
    grid.name = "floor"
    grid.type = mujoco.mjtTexture.mjTEXTURE_2D
    grid.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
    grid.rgb1 = [0.42, 0.42, 0.42]
    grid.rgb2 = [0.52, 0.52, 0.52]
    grid.width = grid.height = 256
    mat = spec.add_material()
    mat.name = "floor"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    mat.texrepeat = [4.0, 4.0]  # one checker square = 0.25 m with texuniform
    mat.texuniform = True
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [40.0, 40.0, 4.0]  # half sizes (m), and the rendering grid step (m)
    floor.material = "floor"
    floor.friction = [config.floor_friction, 0.005, 0.0001]
    floor.contype = floor.conaffinity = CONTACT_FLOOR
    sun = spec.worldbody.add_light()
    sun.name = "sun"
    sun.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    sun.dir = [0.3, 0.2, -1.0]
    sun.pos = [0.0, 0.0, 5.0]
    sun.diffuse = [0.6, 0.6, 0.6]
    sun.specular = [0.1, 0.1, 0.1]
    sun.castshadow = False
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]


def _add_soles(spec: mujoco.MjSpec, profile: RobotProfile, config: SceneConfig) -> None:
    """A box per foot: size (length, width, sole_thickness), bottom face on the sole frame."""
    half = 0.5 * config.sole_thickness
    for side, foot in profile.feet.items():
        frame = profile.frames[foot.frame]
        R = pin.rpy.rpyToMatrix(*frame.rpy)
        geom = spec.body(frame.parent).add_geom()
        geom.name = f"sole:{side}"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [0.5 * foot.size[0], 0.5 * foot.size[1], half]
        geom.pos = list(np.asarray(frame.xyz) + R[:, 2] * half)
        geom.quat = list(_quat(R))
        geom.friction = [config.floor_friction, 0.005, 0.0001]
        geom.contype = CONTACT_FLOOR
        geom.conaffinity = 0
        geom.group = HIDDEN_GROUP
        geom.rgba = [0.2, 0.2, 0.2, 1.0]
        geom.mass = 0.0
        geom.density = 0.0


def _enable_grip_contacts(
    spec: mujoco.MjSpec,
    profile: RobotProfile,
    fingers: Mapping[str, tuple[str, ...]],
    grip: GripContact,
) -> None:
    """Palm and finger collision meshes touch the objects, through nearly convex pieces.

    MuJoCo collides a mesh through its convex hull; the arched bars of the linkage would then
    fill the inside of the hand. A concave mesh is split (:func:`runtime.sim.convex.mesh_pieces`):
    its geom stays drawn but no longer collides, and each piece is a hidden geom of the same
    body that touches the objects. The pieces carry no mass (the URDF's inertials stand).
    """
    for name, gripper in profile.grippers.items():
        palm = profile.frames[gripper.frame].parent
        for body_name in (palm, *fingers[name]):
            body = spec.body(body_name)
            for geom in list(body.geoms):
                if geom.group != COLLISION_GROUP:
                    continue
                mesh = spec.mesh(geom.meshname) if geom.meshname else None
                pieces = mesh_pieces(mesh.file, tuple(mesh.scale)) if mesh is not None else ()
                if len(pieces) <= 1:
                    _grip_contact(geom, grip)
                    continue
                for i, piece in enumerate(pieces):
                    part = body.add_geom()
                    part.name = f"{body_name}:piece{i}"
                    part.type = mujoco.mjtGeom.mjGEOM_MESH
                    part.meshname = _piece_mesh(spec, geom.meshname, i, piece)
                    part.pos, part.quat = list(geom.pos), list(geom.quat)
                    part.group = HIDDEN_GROUP
                    part.mass = part.density = 0.0
                    _grip_contact(part, grip)
                geom.contype = geom.conaffinity = 0


def _grip_contact(geom: mujoco.MjsGeom, grip: GripContact) -> None:
    geom.contype = CONTACT_GRIP
    geom.conaffinity = 0
    grip.apply(geom)


def _piece_mesh(spec: mujoco.MjSpec, mesh: str, index: int, vertices: np.ndarray) -> str:
    """The name of the mesh asset of piece ``index`` of ``mesh`` (added on first use)."""
    name = f"{mesh}:piece{index}"
    if spec.mesh(name) is None:
        asset = spec.add_mesh()
        asset.name = name
        asset.uservert = np.asarray(vertices, dtype=float).ravel().tolist()
    return name


def _add_frame_sites(spec: mujoco.MjSpec, profile: RobotProfile) -> None:
    for frame in profile.frames.values():
        site = spec.body(frame.parent).add_site()
        site.name = f"frame:{frame.name}"
        site.pos = list(frame.xyz)
        site.quat = list(_quat(pin.rpy.rpyToMatrix(*frame.rpy)))
        site.group = HIDDEN_GROUP + 1


def _com_at_neutral(spec: mujoco.MjSpec) -> np.ndarray:
    """Robot CoM (3,) at qpos0 (base at the origin), from the spec's current bodies."""
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return np.array(data.subtree_com[1])  # body 1: the robot base, first child of the world


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return q
