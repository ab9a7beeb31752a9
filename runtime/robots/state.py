"""The kinematic state of one control tick, with the support foot fixed to the ground.

Built once per tick from ``(robot, q, support_foot)``: one call to ``pin.computeJointJacobians``
(which also runs the forward kinematics); every task then reads frame placements and Jacobians
from it. A frame's placement oMf = oMi[parent]·placement is computed when it is first read
(``pin.updateFramePlacement``, the product ``updateFramePlacements`` makes for all 132 frames of
Talos, of which a tick reads a handful).

**Support-fixed Jacobians** (paper eq. (17)-(18)). The free-flyer velocity is ``v = (ν_b, q̇_a)``:
the base twist ``ν_b`` (6,) and the actuated joint rates. With the support sole held fixed,
``J_s v = J_sb ν_b + J_sa q̇_a = 0``, so ``ν_b = K q̇_c`` with ``K = −J_sb⁻¹ J_sc`` (6, 30) over the
``controlled`` joints (grippers and other joints are not driven by tasks: their rates count as 0).
Any frame Jacobian ``J = [J_b J_a]`` then becomes ``J_c + J_b K`` (6, 30): the motion of the frame
caused by the controlled joints while the support foot stays on the ground. ``J_sb`` is the
adjoint of the base-to-sole transform, always invertible. This is the paper's
``camJ_sl = camT_rfoot · rfootT_waist · J_rleg`` written for every frame at once.

Reference frames (Pinocchio's names): ``"local"`` gives the frame's twist (v, ω) in the frame's
own axes (used by image, gripper-frame and orientation tasks); ``"world"`` (LOCAL_WORLD_ALIGNED)
gives the velocity of the frame origin and the angular velocity in world axes (used by world
position and the vertical task). The CoM Jacobian is in world axes.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Collection
from typing import Any, Generic, Literal, NamedTuple, TypeVar

import numpy as np
import pinocchio as pin

from runtime.errors import ProfileError
from runtime.robots.model import RobotModel

__all__ = [
    "CONTROLLED_GROUP",
    "JacobianFrame",
    "KinematicState",
    "SupportFoot",
    "controlled_v",
    "frame_index",
    "group_columns",
    "group_q",
    "group_q_selector",
]

CONTROLLED_GROUP = "controlled"
SupportFoot = Literal["left", "right"]
JacobianFrame = Literal["local", "world"]

_PIN_FRAMES = {"local": pin.LOCAL, "world": pin.LOCAL_WORLD_ALIGNED}

_T = TypeVar("_T")
# numpy's float64 descriptor: a native float array's dtype is this very object, found by
# identity (``dtype != np.float64`` converts the type to a descriptor on every call); any other
# (a byte-swapped float64, say) is copied, as a wrong dtype is
_FLOAT64 = np.dtype(np.float64)


class _once(Generic[_T]):  # noqa: N801 (used like functools.cached_property)
    """``functools.cached_property`` without its lock: Python 3.11 takes an RLock on every first
    read, a few µs each, and a state is built (and read) every control tick."""

    def __init__(self, fn: Callable[[Any], _T]) -> None:
        self.fn = fn
        self.name = fn.__name__
        self.__doc__ = fn.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, cls: type | None = None) -> _T:
        if obj is None:
            return self  # type: ignore[return-value]
        value = obj.__dict__[self.name] = self.fn(obj)
        return value


class KinematicState:
    """Frame placements and support-fixed Jacobians at configuration ``q`` (nq,).

    Treat it as an immutable value once built (``q`` is read-only). ``nc`` is the number of
    controlled joints (30 on Talos, paper eq. (13) order).

    ``data``: a ``pin.Data`` of the robot to compute into. Creating one costs ~0.2 ms, so a
    control loop passes the same one every tick; the state then *borrows* it, and building
    another state on the same ``data`` invalidates this one. Without it the state owns a fresh
    Data (safe to keep several states alive, e.g. for finite differences).
    """

    def __init__(
        self,
        robot: RobotModel,
        q: np.ndarray,
        support_foot: SupportFoot,
        data: pin.Data | None = None,
        *,
        copy: bool = True,
    ) -> None:
        facts = _LAST[0] if _LAST else None
        if facts is None or facts.robot() is not robot:
            facts = _facts(robot)
        if support_foot not in facts.feet:
            raise ProfileError(
                f"support foot {support_foot!r} is not a foot of {robot.profile.name!r}; "
                f"feet: {', '.join(facts.feet)}"
            )
        # copy=False: the caller hands over a float array it will not write (made for the state)
        if copy or type(q) is not np.ndarray or q.dtype is not _FLOAT64:
            q = np.array(q, dtype=float)
        if q.shape != facts.shape:
            raise ProfileError(
                f"q has shape {q.shape}; robot {robot.profile.name!r} has nq = {facts.shape[0]}"
            )
        q.setflags(write=False)
        self.robot = robot
        self.q = q  # (nq,)
        self.support_foot: SupportFoot = support_foot
        self.data = robot.create_data() if data is None else data
        pin.computeJointJacobians(robot.model, self.data, q)  # oMf: per frame, in placement()
        self._jac: dict[tuple[str, str], np.ndarray] = {}
        self._placements: dict[str, pin.SE3] = {}  # copies of data.oMf's entries, by name
        self._poses: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # their (R, p) arrays
        self._facts = facts
        self._frame_ids = facts.frame_ids
        self._indices = facts.indices

    # -- indices ---------------------------------------------------------------------------------
    @_once
    def controlled_v(self) -> np.ndarray:
        """Velocity indices (30,) of the controlled joints, in eq. (13) order."""
        return self._facts.controlled

    @property
    def nc(self) -> int:
        return int(self.controlled_v.size)

    def columns(self, group: str) -> np.ndarray:
        """Columns (k,) of a joint group in the controlled Jacobians; ProfileError if not driven."""
        return group_columns(self.robot, group)

    def group_positions(self, group: str) -> np.ndarray:
        """Joint positions (k,) of a group, rad (a read-only view of ``q`` when the group's
        configuration indices are consecutive, as the legs', the torso's and an arm's are)."""
        sel = self._indices.get("qs:" + group)  # group_q_selector's memo, without its look-up
        return self.q[sel if sel is not None else group_q_selector(self.robot, group)]

    # -- placements ------------------------------------------------------------------------------
    def placement(self, frame: str) -> pin.SE3:
        """World pose of a frame (a ``pin.SE3``: rotation (3, 3), translation (3,) in m).

        Computed on the first read (``pin.updateFramePlacement``, which stores it in
        ``data.oMf`` and returns a copy, 0.5 µs) and kept by name: the copy, not ``data.oMf[i]``,
        which builds a container proxy and a wrapper (1.6 µs)."""
        M = self._placements.get(frame)
        if M is None:
            fid = self._frame_ids.get(frame)
            if fid is None:
                fid = frame_index(self.robot, frame)
            M = self._placements[frame] = pin.updateFramePlacement(self.robot.model, self.data, fid)
        return M

    def pose(self, frame: str) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), p (3,) m) of a frame's world placement: read-only arrays kept by name
        (every read of a ``pin.SE3``'s ``rotation`` or ``translation`` converts anew, 0.5 µs)."""
        pose = self._poses.get(frame)
        if pose is None:
            M = self.placement(frame)
            R, p = M.rotation, M.translation
            R.setflags(write=False)
            p.setflags(write=False)
            pose = self._poses[frame] = (R, p)
        return pose

    def position(self, frame: str) -> np.ndarray:
        """World position (3,) of a frame's origin, m."""
        return np.array(self.placement(frame).translation)

    def rotation(self, frame: str) -> np.ndarray:
        """World orientation (3, 3) of a frame (columns: its axes in world coordinates)."""
        return np.array(self.placement(frame).rotation)

    # -- Jacobians -------------------------------------------------------------------------------
    @_once
    def base_map(self) -> np.ndarray:
        """K (6, nc): base twist caused by the controlled joints with the support sole fixed.

        ``K = −J_sb⁻¹ J_sc`` where ``J_sb``, the sole's base block, is the adjoint of the
        base-to-sole transform, so its inverse is the adjoint of the sole-to-base one. A
        read-only view of the first rows of :attr:`_velocity_map`, where it is computed (in
        world axes, where the base-to-sole transform drops out).
        """
        return self._velocity_map[:6]

    @_once
    def _velocity_map(self) -> np.ndarray:
        """T (nv, nc): full velocity v = T q̇_c (base from K, controlled joints, others 0).

        In world axes (Pinocchio's ``WORLD`` Jacobians, spatial twists at the world origin) the
        base block of every frame's Jacobian is the same, Ad(oMb), so the sole's constraint reads
        ``Ad(oMb) ν_b + J^W_sc q̇_c = 0`` and ``K = −Ad(oMb)⁻¹ J^W_sc = −Ad(oMb⁻¹) J^W_sc``: the
        same K as ``−J_sb⁻¹ J_sc`` in the sole's axes, without the base-to-sole placement.
        K is written into T's first rows by the product itself (``out=``: the same BLAS call).
        The base placement oMi[1] is read through the free flyer's JOINT frame, whose placement
        is the identity (oMi[1]·I: the same bits), a copy instead of ``data.oMi``'s proxy."""
        facts = self._facts
        model, data = self.robot.model, self.data
        sole = facts.soles[self.support_foot]
        Js = pin.getFrameJacobian(model, data, sole, pin.WORLD)  # (6, nv)
        base_in_world = pin.updateFramePlacement(model, data, facts.base_frame)
        T = facts.selection.copy()  # (nv, nc)
        np.dot(base_in_world.actionInverse, -Js.take(facts.controlled, axis=1), out=T[:6])
        T.setflags(write=False)
        return T

    def jacobian(self, frame: str, reference: JacobianFrame = "local") -> np.ndarray:
        """Support-fixed Jacobian (6, nc) of a frame: rows (v, ω) in ``reference`` axes."""
        key = (frame, reference)
        J = self._jac.get(key)
        if J is None:
            J = self._full_jacobian(frame, reference).dot(self._velocity_map)  # support_fixed
            J.setflags(write=False)
            self._jac[key] = J
        return J

    def support_fixed(self, J_full: np.ndarray) -> np.ndarray:
        """Eliminate the base from any Jacobian (m, nv) -> (m, nc): ``J_c + J_b K``."""
        return J_full.dot(self._velocity_map)

    @_once
    def _com(self) -> tuple[np.ndarray, np.ndarray]:
        Jc = pin.jacobianCenterOfMass(self.robot.model, self.data, False)  # (3, nv)
        J = self.support_fixed(np.asarray(Jc))
        J.setflags(write=False)
        return np.array(self.data.com[0]), J

    @property
    def com(self) -> np.ndarray:
        """Centre of mass (3,), world frame, m."""
        return self._com[0]

    @property
    def com_jacobian(self) -> np.ndarray:
        """Support-fixed CoM Jacobian (3, nc), world axes."""
        return self._com[1]

    def _full_jacobian(self, frame: str, reference: JacobianFrame) -> np.ndarray:
        try:
            rf = _PIN_FRAMES[reference]
        except KeyError:
            raise ProfileError(
                f"unknown Jacobian reference {reference!r}; choices: {', '.join(_PIN_FRAMES)}"
            ) from None
        fid = self._frame_ids.get(frame)
        if fid is None:
            fid = frame_index(self.robot, frame)
        return pin.getFrameJacobian(self.robot.model, self.data, fid, rf)


_CACHES: weakref.WeakKeyDictionary[RobotModel, dict[str, Any]] = weakref.WeakKeyDictionary()
_FRAMES: weakref.WeakKeyDictionary[RobotModel, dict[str, int]] = weakref.WeakKeyDictionary()


def _cache(robot: RobotModel) -> dict[str, Any]:
    return _CACHES.setdefault(robot, {})


class _Facts(NamedTuple):
    """What every state of one robot reads before computing: its memos, q's shape, its feet,
    the controlled joints and the free flyer's frame."""

    robot: weakref.ref[RobotModel]
    shape: tuple[int]  # (nq,)
    feet: Collection[str]
    frame_ids: dict[str, int]  # _FRAMES[robot]
    indices: dict[str, Any]  # _CACHES[robot]
    controlled: np.ndarray  # (nc,) controlled_v(robot)
    selection: np.ndarray  # (nv, nc) _selection(robot)
    base_frame: int  # the JOINT frame of the free flyer (joint 1): its placement is oMi[1]
    soles: dict[str, int]  # foot -> frame index of its sole


_LAST: list[_Facts] = []  # the facts of the robot last built a state (a loop has one robot)


def _facts(robot: RobotModel) -> _Facts:
    """The robot's :class:`_Facts`, kept as the last robot's (two weak-dictionary look-ups and
    a Pinocchio attribute read per state otherwise)."""
    facts = _Facts(
        weakref.ref(robot),
        (robot.nq,),
        robot.profile.feet,
        _FRAMES.setdefault(robot, {}),
        _cache(robot),
        controlled_v(robot),
        _selection(robot),
        robot.model.getFrameId(robot.model.names[1], pin.JOINT),
        {foot: frame_index(robot, spec.frame) for foot, spec in robot.profile.feet.items()},
    )
    _LAST[:] = [facts]
    return facts


def frame_index(robot: RobotModel, frame: str) -> int:
    """``robot.frame_id(frame)``, memoised (Pinocchio's name lookup costs microseconds)."""
    ids = _FRAMES.setdefault(robot, {})
    fid = ids.get(frame)
    if fid is None:
        fid = ids[frame] = robot.frame_id(frame)
    return fid


def controlled_v(robot: RobotModel) -> np.ndarray:
    """Velocity indices (nc,) of the robot's ``controlled`` group (cached per robot)."""
    cache = _cache(robot)
    out = cache.get(CONTROLLED_GROUP)
    if out is None:
        out = robot.group_v(CONTROLLED_GROUP)
        out.setflags(write=False)
        cache[CONTROLLED_GROUP] = out
    return out


def _selection(robot: RobotModel) -> np.ndarray:
    """S (nv, nc): v = S q̇_c for the controlled joints alone (cached per robot)."""
    cache = _cache(robot)
    out = cache.get("selection")
    if out is None:
        ctrl = controlled_v(robot)
        out = np.zeros((robot.nv, ctrl.size))
        out[ctrl, np.arange(ctrl.size)] = 1.0
        out.setflags(write=False)
        cache["selection"] = out
    return out


def group_q(robot: RobotModel, group: str) -> np.ndarray:
    """``robot.group_q(group)``, memoised: configuration indices (k,) of a joint group."""
    cache = _cache(robot)
    key = "q:" + group
    out = cache.get(key)
    if out is None:
        out = robot.group_q(group)
        out.setflags(write=False)
        cache[key] = out
    return out


def group_q_selector(robot: RobotModel, group: str) -> slice | np.ndarray:
    """What indexes a group's positions in q: a slice when :func:`group_q` is consecutive
    (a view, no gather; the same values), else those indices (memoised)."""
    cache = _cache(robot)
    key = "qs:" + group
    out = cache.get(key)
    if out is None:
        idx = group_q(robot, group)
        consecutive = idx.size > 0 and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size))
        out = cache[key] = slice(int(idx[0]), int(idx[0]) + idx.size) if consecutive else idx
    return out


def group_columns(robot: RobotModel, group: str) -> np.ndarray:
    """Positions (k,) of a group's joints among the controlled joints (columns of task J)."""
    cache = _cache(robot)
    key = "columns:" + group
    out = cache.get(key)
    if out is None:
        ctrl = {int(v): i for i, v in enumerate(controlled_v(robot))}
        idx = robot.group_v(group)
        names = robot.profile.joint_groups[group]
        missing = [n for n, v in zip(names, idx, strict=True) if int(v) not in ctrl]
        if missing:
            raise ProfileError(
                f"joint group {group!r} has joints the stack does not drive: {', '.join(missing)}; "
                f"controlled joints are the group {CONTROLLED_GROUP!r}"
            )
        out = np.array([ctrl[int(v)] for v in idx], dtype=int)
        out.setflags(write=False)
        cache[key] = out
    return out
