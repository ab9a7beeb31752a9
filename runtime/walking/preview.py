"""Kajita's ZMP preview control on the cart-table model (Kajita et al., ICRA 2003).

The cart-table model with constant CoM height z_c (m) and jerk input u (m/s³), per axis::

    x(k+1) = A x(k) + B u(k),    x = [c, ċ, c̈]
    p(k)   = C x(k),             C = [1, 0, −z_c/g]              (the cart-table ZMP)

    A = [[1, T, T²/2], [0, 1, T], [0, 0, 1]],   B = [T³/6, T²/2, T]

The servo is designed on the integrator-augmented (incremental) state of Katayama et al. (1985)
used by Kajita 2003, X̃(k) = [e(k), Δx(k)] with e = p − p_ref::

    Ã = [[1, CA], [0, A]],   B̃ = [CB, B],   Ĩ = [1, 0, 0, 0],   F̃ = [CA, A]
    P̃ = DARE(Ã, B̃, Q̃ = diag(Q_e, 0, 0, 0), R)                (scipy.linalg.solve_discrete_are)
    K  = (R + B̃ᵀP̃B̃)⁻¹ B̃ᵀ
    G_i = K P̃ Ĩ,   G_x = K P̃ F̃,   Ã_c = Ã − B̃ K P̃ Ã
    G_d(1) = −G_i,   G_d(l) = −K (Ã_cᵀ)^(l−1) P̃ Ĩ   (l = 2..N)

and the control, with Kajita's sign convention (DESIGN.md §5.2)::

    u(k) = −G_i Σ_{i≤k} (p(i) − p_ref(i)) − G_x x(k) − Σ_{j=1..N} G_d(j) p_ref(k+j)

G_d(1) multiplies the reference one step ahead: u(k) first shows in p(k+1). jrl-walkgen publishes
the same table with the opposite sign of G_d. The table of DESIGN.md §6 (Gi = 618.70, ...) is
reproduced with g = 9.81 m/s²; 9.80665 gives Gd(320) = −5.0325, 8.5e-4 away.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg

from runtime.walking.errors import PlanError

__all__ = [
    "GRAVITY",
    "PreviewGains",
    "cart_table",
    "preview_com",
    "preview_gains",
    "preview_states",
]

GRAVITY = 9.81  # m/s², the value that reproduces the gain table of DESIGN.md §6


class PreviewGains(NamedTuple):
    """Preview-servo gains (Kajita's signs); unpacks as ``Gi, Gx, Gd = gains``."""

    Gi: float  # integral gain on Σ(p − p_ref), (m/s³)/m
    Gx: np.ndarray  # (3,) state feedback on [c, ċ, c̈]
    Gd: np.ndarray  # (N,) preview gains; Gd[j-1] multiplies p_ref(k + j)


def cart_table(dt: float, com_height: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cart-table model ``(A (3, 3), B (3,), C (3,))`` for a time step dt (s), z_c (m)."""
    _positive(dt=dt, com_height=com_height)
    A = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    C = np.array([1.0, 0.0, -com_height / GRAVITY])
    return A, B, C


def preview_gains(
    dt: float = 0.005,
    com_height: float = 0.814,
    horizon: float = 1.6,
    qe: float = 1.0,
    r: float = 1e-6,
) -> PreviewGains:
    """Gains of the preview servo from the discrete Riccati equation (see the module docstring).

    ``horizon`` (s) gives N = round(horizon / dt) preview samples; ``qe`` weighs the ZMP error
    (1/m²) and ``r`` the jerk increments.
    """
    _positive(dt=dt, com_height=com_height, horizon=horizon, qe=qe, r=r)
    n = _samples(horizon, dt)
    A, B, C = cart_table(dt, com_height)
    CA, CB = C @ A, float(C @ B)
    At = np.zeros((4, 4))  # (4, 4)
    At[0, 0], At[0, 1:], At[1:, 1:] = 1.0, CA, A
    Bt = np.concatenate(([CB], B))[:, None]  # (4, 1)
    It = np.array([[1.0], [0.0], [0.0], [0.0]])  # (4, 1)
    Ft = np.vstack((CA, A))  # (4, 3)
    Q = np.diag([qe, 0.0, 0.0, 0.0])
    P = scipy.linalg.solve_discrete_are(At, Bt, Q, np.array([[r]]))  # (4, 4)
    K = Bt.T / (r + (Bt.T @ P @ Bt).item())  # (1, 4)
    gi = (K @ P @ It).item()
    gx = (K @ P @ Ft).ravel()  # (3,)
    Ac = At - Bt @ (K @ P @ At)  # (4, 4) closed loop
    gd = np.empty(n)
    X = P @ It  # (4, 1): (Ãcᵀ)^(j−1) P̃ Ĩ
    for j in range(n):
        gd[j] = -(K @ X).item()
        X = Ac.T @ X
    return PreviewGains(gi, gx, gd)


def preview_com(
    zmp_ref: np.ndarray,
    dt: float = 0.005,
    com_height: float = 0.814,
    horizon: float = 1.6,
    *,
    qe: float = 1.0,
    r: float = 1e-6,
    com0: np.ndarray | None = None,
    gains: PreviewGains | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """CoM and cart-table ZMP that track ``zmp_ref`` (T, 2) (m) with the preview servo.

    Returns ``(com (T, 2), zmp (T, 2))``: sample k is time k·dt. The CoM starts at rest at
    ``com0`` (2,) (default: the first reference point). Beyond its end the reference is padded
    with its last value for the preview window. ``gains`` reuses precomputed gains.
    """
    states, zmp = preview_states(
        zmp_ref, dt, com_height, horizon, qe=qe, r=r, com0=com0, gains=gains
    )
    return states[:, 0, :], zmp


def preview_states(
    zmp_ref: np.ndarray,
    dt: float = 0.005,
    com_height: float = 0.814,
    horizon: float = 1.6,
    *,
    qe: float = 1.0,
    r: float = 1e-6,
    com0: np.ndarray | None = None,
    gains: PreviewGains | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`preview_com`, but returns the whole state ``x (T, 3, d)`` = [c, ċ, c̈] per axis
    (m, m/s, m/s²) and the cart-table ZMP ``(T, d)``."""
    ref = np.asarray(zmp_ref, dtype=float)
    if ref.ndim == 1:
        ref = ref[:, None]
    if ref.ndim != 2 or ref.shape[0] == 0 or not np.all(np.isfinite(ref)):
        raise PlanError(
            f"zmp_ref must be finite with shape (T, 2), T > 0; got shape {np.shape(zmp_ref)}"
        )
    g = gains if gains is not None else preview_gains(dt, com_height, horizon, qe, r)
    A, B, C = cart_table(dt, com_height)
    n, (T, d) = g.Gd.size, ref.shape
    padded = np.vstack((ref, np.repeat(ref[-1:], n, axis=0)))  # (T + n, d)
    # ff(k) = Σ_{j=1..N} Gd(j) p_ref(k + j) for every k at once (a correlation).
    ff = np.stack(
        [np.correlate(padded[1:, a], g.Gd, mode="valid")[:T] for a in range(d)], axis=1
    )  # (T, d)
    x = np.zeros((3, d))  # [c, ċ, c̈] per axis
    x[0] = ref[0] if com0 is None else np.asarray(com0, dtype=float)
    err_sum = np.zeros(d)
    states, zmp = np.empty((T, 3, d)), np.empty((T, d))
    gi, gx, b = g.Gi, g.Gx, B[:, None]  # b u = np.outer(B, u), (3, d)
    for k in range(T):  # .dot: the BLAS products of @, without matmul's per-call overhead
        p = C.dot(x)
        states[k], zmp[k] = x, p
        err_sum += p - ref[k]
        u = -gi * err_sum - gx.dot(x) - ff[k]
        x = A.dot(x) + b * u
    return states, zmp


def _samples(horizon: float, dt: float) -> int:
    n = round(horizon / dt)
    if n < 1:
        raise PlanError(f"preview horizon {horizon} s is shorter than one step of {dt} s")
    return int(n)


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not np.isfinite(value) or value <= 0.0:
            raise PlanError(f"{name} must be a positive number, got {value!r}")
