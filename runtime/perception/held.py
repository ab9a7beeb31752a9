"""An object held in a gripper: its estimate rides with the hand, the cameras refine the grip.

Once a gripper holds an object (the fingers closed on it: the robot knows this from its own
gripper, not from the cameras), the object no longer moves in the world on its own: it moves with
the hand. A world-frame filter (:mod:`runtime.perception.track`) cannot follow that (the hand
carries it at walking speed, and the hand often hides it from one camera), so the held object's
state is its position in the gripper frame, p_g (3,), with covariance P_g (3, 3), taken from the
track when the grasp begins:

    p_g = R_gᵀ (p̂ − o_g),   P_g = R_gᵀ P̂_pp R_g,

with (R_g, o_g) the gripper's world pose from the robot's own kinematics. The model is a slow
random walk: P_g ← P_g + s·dt·I, ``slip_density`` s in m²/s (the object may slip, and the hand's
pose comes from the commanded joints, off the real one by the servos' tracking error). The estimate
at time t is p = o_g(t) + R_g(t) p_g, covariance R_g P_g R_gᵀ, velocity the finite difference of
p between control ticks (the hand's own motion; no uncertainty modelled for it).

Measurements captured while held refine p_g with the gripper's pose at their capture time:

- a **stereo point** z (3,) with covariance R: z_g = R_gᵀ(z − o_g), R_g' = R_gᵀ R R_g, a linear
  Kalman update with H = I;
- the **image point** uv (2,) in the one camera that sees it (a hand in front of the other): an
  extended Kalman update with h(p_g) = π(o_g + R_g p_g) (the sphere-centre projection of
  :meth:`CameraView.project`), ∂h/∂p_g = ∂π/∂p · R_g, R = σ²I₂. As the camera moves relative
  to the hand, the depth along its line of sight becomes observable too.

Each is gated (χ²₃, χ²₂ at 99.9 %); a gated one is only counted. Measurements captured before
the grasp began are not used for it (``before_grasp``), nor those with no gripper pose kept for
their capture time (``no_pose``), nor an image point when the held estimate is not in front of
that camera (``behind``). On release the world track restarts from
the held estimate (:meth:`HeldObject.world_state`).
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from runtime.perception.deferred import construct, deferred_key
from runtime.perception.kalman import GaussianState
from runtime.perception.kalman_kernel import joseph_update
from runtime.perception.pinhole import CameraView

__all__ = ["HELD_OUTCOMES", "HeldConfig", "HeldObject", "Pose"]

HELD_OUTCOMES = ("stereo", "monocular", "gated", "before_grasp", "no_pose", "behind")

Pose = tuple[np.ndarray, np.ndarray]  # (rotation (3, 3), position (3,)) of the gripper, world

_EYE3 = np.eye(3)
_EYE3.setflags(write=False)
_H_POINT = np.eye(3)  # H = I of a stereo point (writable: the kernel's one signature)


@dataclass(frozen=True)
class HeldConfig:
    """Parameters of a held object's estimate (SI units)."""

    slip_density: float = 5e-4  # s, m²/s: σ grows by 1.6 cm in 0.5 s without a measurement
    gate_d2_point: float = 16.27  # χ²₃ 99.9 %
    gate_d2_pixel: float = 13.82  # χ²₂ 99.9 %
    history: float = 1.0  # s of gripper poses kept for late measurements (≥ the latency)


@dataclass
class HeldObject:
    """One held object; :meth:`carry` every control tick, :meth:`point` / :meth:`pixel` for
    the measurements the cameras deliver, :meth:`at` for the estimate."""

    gripper: str
    t0: float  # s, when the grasp began
    p_g: np.ndarray  # (3,) m, gripper frame
    P_g: np.ndarray  # (3, 3)
    config: HeldConfig = field(default_factory=HeldConfig)

    def __post_init__(self) -> None:
        self._times: list[float] = []
        self._poses: list[Pose] = []
        self._t = self.t0  # time of p_g, P_g
        self.counts = dict.fromkeys(HELD_OUTCOMES, 0)
        self.last_seen = -np.inf  # capture time of the last measurement used
        # (pose, p_g, o + R p_g) of at()'s last position: the next tick's velocity needs it again
        self._carried: tuple[Pose, np.ndarray, np.ndarray] | None = None

    @classmethod
    def grasped(
        cls, gripper: str, state: GaussianState, pose: Pose, config: HeldConfig | None = None
    ) -> HeldObject:
        """The held object from the world estimate ``state`` at the grasp, gripper at ``pose``."""
        R, o = pose
        held = cls(
            gripper,
            state.t,
            R.T @ (state.x[:3] - o),
            R.T @ state.P[:3, :3] @ R,
            config or HeldConfig(),
        )
        held.carry(state.t, pose)
        return held

    # --- the hand's motion -------------------------------------------------------------------
    def carry(self, t: float, pose: Pose) -> None:
        """The gripper's world pose at control time ``t`` (s); read-only arrays (a
        :meth:`~runtime.robots.state.KinematicState.pose`) are kept as they are, writable ones
        copied."""
        self._times.append(t)
        R, o = pose
        if R.flags.writeable or o.flags.writeable:  # the caller may write them later
            R, o = np.array(R, dtype=float), np.array(o, dtype=float)
        self._poses.append((R, o))
        cut = bisect.bisect_left(self._times, t - self.config.history) - 1
        if cut > 0:
            del self._times[:cut], self._poses[:cut]

    def pose_at(self, t: float) -> Pose | None:
        """The gripper's pose at the latest control tick not after ``t`` (None if none kept)."""
        i = bisect.bisect_right(self._times, t + 1e-9) - 1
        return self._poses[i] if i >= 0 else None

    # --- the estimate ------------------------------------------------------------------------
    def at(self, t: float) -> GaussianState:
        """World estimate at ``t``: position o_g + R_g p_g, its covariance, the hand's velocity
        (:meth:`reading`, the covariance computed when first read). New arrays every call."""
        position, velocity, covariance = self.reading(t)
        x = np.concatenate((position, velocity()))  # (6,)
        return construct(GaussianState, {"t": t, "x": x, deferred_key("P"): covariance})

    def reading(
        self, t: float
    ) -> tuple[np.ndarray, Callable[[], np.ndarray], Callable[[], np.ndarray]]:
        """(position o_g + R_g p_g (3,), a function for the velocity (3,) — the finite
        difference of the position between the last two control ticks, 0 before there are
        two —, a function for the covariance (6, 6)) at ``t``: what an estimate read every tick
        needs, the rest computed if read, from the operands of now (a kept pose, a p_g and P_g
        an update replaces, never writes). The position is kept for the next tick's velocity:
        copy it before handing it out. The products are ``ndarray.dot``, the BLAS products of
        ``@`` in the same order (the same bits), without its dispatch."""
        poses = self._poses
        pose = poses[-1]
        R, o = pose
        p_g = self.p_g
        position = o + R.dot(p_g)  # (3,)
        velocity: Callable[[], np.ndarray] = _no_velocity
        if len(poses) > 1:
            times = self._times
            dt = times[-1] - times[-2]
            if dt > 0.0:
                last, carried = poses[-2], self._carried
                if carried is not None and carried[0] is last and carried[1] is p_g:
                    before = carried[2]  # the same sum of the same arrays, made last tick
                    velocity = lambda: (position - before) / dt  # noqa: E731
                else:
                    velocity = lambda: (position - (last[1] + last[0].dot(p_g))) / dt  # noqa: E731
        self._carried = (pose, p_g, position)
        P_g, t_g, slip = self.P_g, self._t, self.config.slip_density
        return position, velocity, lambda: _world_covariance(R, P_g, t_g, slip, t)

    def world_state(self, t: float, velocity_sigma: float) -> GaussianState:
        """The estimate at ``t`` as a world filter's start (on release): velocity 0 ± σ_v."""
        s = self.at(t)
        P = s.P.copy()
        P[3:, 3:] = velocity_sigma**2 * np.eye(3)
        return GaussianState(t, np.concatenate([s.x[:3], np.zeros(3)]), P)

    def _grown(self, t: float) -> np.ndarray:
        """P_g + s·(t − t_g)·I (3, 3): the covariance grown by the slip since its time."""
        return _grown(self.P_g, self._t, self.config.slip_density, t)

    # --- measurements ------------------------------------------------------------------------
    def point(self, t: float, z: np.ndarray, R: np.ndarray) -> str:
        """A stereo point z (3,) (world, m), covariance R (3, 3), captured at ``t``."""
        pose = self._pose_for(t)
        if isinstance(pose, str):
            return self._count(pose)
        Rg, o = pose
        nu = Rg.T @ (z - o) - self.p_g  # z_g − p_g
        return self._update(t, nu, _H_POINT, Rg.T @ R @ Rg, self.config.gate_d2_point)

    def pixel(self, t: float, view: CameraView, uv: np.ndarray, sigma_px: float, r: float) -> str:
        """The image point uv (2,) (px) of the sphere of radius ``r`` (m) in ``view`` alone."""
        pose = self._pose_for(t)
        if isinstance(pose, str):
            return self._count(pose)
        Rg, o = pose
        p = o + Rg @ self.p_g
        if not view.to_camera(p)[2] > r + 0.01:
            return self._count("behind")  # the held estimate is not in front of that camera
        h, J = view.project_with_jacobian(p, r)  # (2,), (2, 3) with respect to p (world)
        H = J @ Rg  # (2, 3) with respect to p_g
        return self._update(t, uv - h, H, sigma_px**2 * np.eye(2), self.config.gate_d2_pixel)

    def _pose_for(self, t: float) -> Pose | str:
        if t < self.t0:
            return "before_grasp"
        pose = self.pose_at(t)
        return "no_pose" if pose is None else pose

    def _update(self, t: float, nu: np.ndarray, H: np.ndarray, R: np.ndarray, gate: float) -> str:
        """Kalman update of p_g (Joseph form, :func:`~runtime.perception.kalman_kernel.
        joseph_update`) with innovation ν (k,), Jacobian H (k, 3) and noise R (k, k), gated at
        d² = νᵀS⁻¹ν > ``gate``."""
        out = joseph_update(self._grown(t), H, R, nu, gate)  # (d², K ν, P⁺) compiled
        if float(out[0]) > gate:
            return self._count("gated")
        self.p_g = self.p_g + out[1:4]
        self.P_g, self._t = out[4:].reshape(3, 3), max(t, self._t)
        self.last_seen = max(self.last_seen, t)
        return self._count("stereo" if H.shape[0] == 3 else "monocular")

    def _count(self, outcome: str) -> str:
        self.counts[outcome] += 1
        return outcome


def _no_velocity() -> np.ndarray:
    """The velocity (3,) m/s of a held object carried for one control tick only: 0."""
    return np.zeros(3)


def _grown(P_g: np.ndarray, t_g: float, slip: float, t: float) -> np.ndarray:
    """P_g + s·(t − t_g)·I (3, 3): P_g (gripper frame, of time t_g, s) grown by the slip density
    s (m²/s) until t (s)."""
    return P_g + slip * max(t - t_g, 0.0) * _EYE3


def _world_covariance(
    R: np.ndarray, P_g: np.ndarray, t_g: float, slip: float, t: float
) -> np.ndarray:
    """The held estimate's world covariance (6, 6) at t: R P_g(t) Rᵀ on the position block,
    0 elsewhere (the hand's velocity carries no uncertainty), R (3, 3) the gripper's rotation."""
    P = np.zeros((6, 6))
    P[:3, :3] = R.dot(_grown(P_g, t_g, slip, t)).dot(R.T)
    return P
