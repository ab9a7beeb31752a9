"""Constant-velocity Kalman filter of a point in the world frame.

State x = (p, v) (6,): position (m) and velocity (m/s) in the **world** frame. The robot's own
motion never enters the model: measurements are expressed in the world with the camera's pose at
capture time, so the estimate stays still when the robot moves and the object does not, and its
expression in a moving camera frame (paper §IV, Fig. 3: "the filter is able to properly filter
the object inner motion by integrating the robot joint velocities") follows the robot's
kinematics between frames at the control rate.

Model (continuous white-noise acceleration of spectral density q, m²/s³; Bar-Shalom, Li and
Kirubarajan, *Estimation with Applications to Tracking and Navigation*, §6.2.2):

    F(dt) = [[I, dt·I], [0, I]],   Q(dt) = q·[[dt³/3·I, dt²/2·I], [dt²/2·I, dt·I]].

This discretisation is exact, so F(a)F(b) = F(a+b) and predicting in 200 Hz steps or in one
jump gives the same result.

With a **velocity time constant** τ the velocity is an Ornstein–Uhlenbeck process instead,
v̇ = −v/τ + w (Singer's manoeuvring-target model; Bar-Shalom et al. §8.2): a hand-held object
does not keep a velocity for long, and a filter coasting through an occlusion then settles where
the object was going instead of extrapolating a velocity, perhaps a biased one, for ever. With
α = e^{−dt/τ}, exactly:

    F = [[I, τ(1−α)·I], [0, α·I]],   Q_vv = qτ/2·(1−α²),   Q_pv = qτ²/2·(1−α)²,
    Q_pp = qτ²·(dt − 2τ(1−α) + τ/2·(1−α²)),

which tends to the constant-velocity model as τ → ∞; its stationary speed is √(qτ/2) per axis.

Measurement z = p + w, w ~ N(0, R) (H = [I 0]), with R the triangulation covariance. Update
in Joseph form, P⁺ = (I − KH)P(I − KH)ᵀ + KRKᵀ, which stays symmetric positive definite,
compiled with its gate (:mod:`runtime.perception.kalman_kernel`). The innovation ν = z − Hx̂ and
its covariance S = HPHᵀ + R give the squared Mahalanobis distance d² = νᵀS⁻¹ν
used for gating (χ² with 3 degrees of freedom).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from runtime.perception.deferred import construct, deferrable, deferred_key
from runtime.perception.errors import PerceptionError
from runtime.perception.kalman_kernel import joseph_update

__all__ = ["ConstantVelocityModel", "GaussianState"]

_I3 = np.eye(3)
_H = np.eye(3, 6)  # (3, 6) H = [I 0]: the position measured (writable: the kernel's signature)
_MEMO_SIZE = 256  # distinct dt whose F(dt), Q(dt) a model keeps


def _blocks(a: float, b: float, c: float, d: float) -> np.ndarray:
    """[[a·I₃, b·I₃], [c·I₃, d·I₃]] (6, 6), every entry as ``s * np.eye(3)`` makes it: s·1 on
    the block diagonals, s·0 off them (so −0 for a negative s, NaN for an infinite one); one
    array from 36 Python floats instead of a dozen numpy calls (the filter predicts every tick).
    """
    a0, b0, c0, d0 = a * 0.0, b * 0.0, c * 0.0, d * 0.0
    return np.array(
        [
            *(a, a0, a0, b, b0, b0),
            *(a0, a, a0, b0, b, b0),
            *(a0, a0, a, b0, b0, b),
            *(c, c0, c0, d, d0, d0),
            *(c0, c, c0, d0, d, d0),
            *(c0, c0, c, d0, d0, d),
        ]
    ).reshape(6, 6)


@dataclass(frozen=True)
class GaussianState:
    """Estimate at time ``t`` (s): mean ``x`` (6,) = (p, v) and covariance ``P`` (6, 6)."""

    t: float
    x: np.ndarray  # (6,) m, m/s
    P: np.ndarray  # (6, 6)

    @property
    def position(self) -> np.ndarray:
        return self.x[:3]

    @property
    def velocity(self) -> np.ndarray:
        return self.x[3:]


deferrable(GaussianState, "P")  # a prediction's P⁻ is computed when first read
_DEFERRED_P = deferred_key("P")


@dataclass(frozen=True)
class ConstantVelocityModel:
    """The filter's model; ``accel_density`` q in m²/s³ (white acceleration noise) and, if
    given, the velocity's time constant τ (s) of the Ornstein–Uhlenbeck variant."""

    accel_density: float
    velocity_time_constant: float | None = None
    # dt (s) -> (F, Q), read-only: a 200 Hz loop predicting from 30 Hz frames asks for a few
    # dozen distinct dt over and over; the same dt gives the same matrices, bit for bit
    _matrices: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        if not self.accel_density > 0.0:
            raise PerceptionError(
                f"Kalman filter: accel_density must be > 0 m²/s³, got {self.accel_density!r}"
            )
        tau = self.velocity_time_constant
        if tau is not None and not tau > 0.0:
            raise PerceptionError(
                f"Kalman filter: velocity_time_constant must be > 0 s or None, got {tau!r}"
            )

    def transition(self, dt: float) -> np.ndarray:
        """F(dt) (6, 6)."""
        tau = self.velocity_time_constant
        if tau is None:
            return _blocks(1.0, dt, 0.0, 1.0)
        u = -math.expm1(-dt / tau)  # 1 − α, without cancellation when dt ≪ τ
        return _blocks(1.0, tau * u, 0.0, 1.0 - u)

    def process_noise(self, dt: float) -> np.ndarray:
        """Q(dt) (6, 6) of the continuous white-noise acceleration model (or its OU variant)."""
        q, tau = self.accel_density, self.velocity_time_constant
        if tau is None:
            pp, pv, vv = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
        else:
            x = dt / tau
            u = -math.expm1(-x)  # 1 − α
            vv = q * tau / 2.0 * u * (2.0 - u)  # 1 − α² = u(2 − u)
            pv = q * tau**2 / 2.0 * u * u
            # dt − 2τ(1−α) + τ/2(1−α²) = τ(x − u − u²/2); its series when it would cancel
            bracket = x - u - 0.5 * u * u if x > 1e-3 else x**3 / 3 - x**4 / 4 + 7 * x**5 / 60
            pp = q * tau**3 * bracket
        return _blocks(pp, pv, pv, vv)

    def initial(
        self, t: float, z: np.ndarray, R: np.ndarray, velocity_sigma: float
    ) -> GaussianState:
        """A state started from one position measurement z (3,), R (3, 3); velocity 0 ± σ_v."""
        P = np.zeros((6, 6))
        P[:3, :3] = R
        P[3:, 3:] = velocity_sigma**2 * _I3
        return GaussianState(t, np.concatenate([z, np.zeros(3)]), P)

    def predict(self, s: GaussianState, dt: float) -> GaussianState:
        """x⁻ = F x, P⁻ = F P Fᵀ + Q, at time t + dt (dt ≥ 0, s); P⁻ is computed when first
        read (the same bits; a control tick reading only the position never needs it)."""
        if dt < 0.0:
            raise PerceptionError(f"Kalman filter: cannot predict backwards (dt = {dt!r} s)")
        if dt == 0.0:
            return s
        F, Q = self.matrices(dt)[:2]
        # ndarray.dot: the same BLAS products as @ (the same bits), without matmul's dispatch;
        # P⁻ when first read (runtime.perception.deferred): s.P, F and Q are never written
        make_P = lambda: F.dot(s.P).dot(F.T) + Q  # noqa: E731
        return construct(GaussianState, {"t": s.t + dt, "x": F.dot(s.x), _DEFERRED_P: make_P})

    def matrices(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F(dt), Q(dt) (6, 6), read-only, and both stacked (2, 6, 6) (a writable copy: the
        compiled delivery's argument, :func:`runtime.perception.kalman_kernel.track_delivery`),
        made once per distinct dt (s)."""
        matrices = self._matrices.get(dt)
        if matrices is None:
            if len(self._matrices) >= _MEMO_SIZE:
                self._matrices.clear()
            F, Q = self.transition(dt), self.process_noise(dt)
            FQ = np.stack((F, Q))
            F.setflags(write=False)
            Q.setflags(write=False)
            matrices = self._matrices[dt] = (F, Q, FQ)
        return matrices

    def predict_to(self, s: GaussianState, t: float) -> GaussianState:
        return self.predict(s, t - s.t)

    @staticmethod
    def update(s: GaussianState, z: np.ndarray, R: np.ndarray) -> GaussianState:
        """Posterior after a position measurement z (3,) with covariance R (3, 3)."""
        post = ConstantVelocityModel.gated_update(s, z, R, math.inf)[1]
        assert post is not None  # no gate: always updated
        return post

    @staticmethod
    def gated_update(
        s: GaussianState, z: np.ndarray, R: np.ndarray, gate: float
    ) -> tuple[float, GaussianState | None]:
        """(d² = νᵀS⁻¹ν of z (3,), R (3, 3) against s, the posterior or None when d² > ``gate``):
        the innovation and the Joseph update in one compiled call
        (:func:`runtime.perception.kalman_kernel.joseph_update`, H = [I 0])."""
        out = joseph_update(s.P, _H, np.ascontiguousarray(R, dtype=float), z - s.x[:3], gate)
        d2 = float(out[0])
        if d2 > gate:
            return d2, None
        return d2, GaussianState(s.t, s.x + out[1:7], out[7:].reshape(6, 6))
