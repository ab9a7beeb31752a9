"""The compiled gated Joseph update against the numpy formulas it replaced.

The reference is the former numpy code of ``ConstantVelocityModel.innovation`` / ``update`` and
``HeldObject._update``; the kernel must agree with it to 1e-12 (relative) on random problems of
the shapes perception uses: the world track (n = 6, H = [I 0]), a held object's stereo point
(n = 3, H = I) and its image point (n = 3, k = 2).
"""

import numpy as np
import pytest
from stereo_pair import stereo_pair

from runtime.perception.kalman import ConstantVelocityModel
from runtime.perception.kalman_kernel import joseph_update, track_delivery
from runtime.perception.stereo import triangulation_covariance


def ref_update(P, H, R, nu):
    S = H @ P @ H.T + R
    d2 = float(nu @ np.linalg.solve(S, nu))
    K = np.linalg.solve(S, H @ P).T
    IKH = np.eye(P.shape[0]) - K @ H
    P_new = IKH @ P @ IKH.T + K @ R @ K.T
    return d2, K @ nu, 0.5 * (P_new + P_new.T)


def _problem(rng, n, k, H=None):
    A, B = rng.normal(size=(n, n)), rng.normal(size=(k, k))
    P, R = A @ A.T + 0.1 * np.eye(n), 0.01 * (B @ B.T) + 1e-3 * np.eye(k)
    return P, rng.normal(size=(k, n)) if H is None else H, R, rng.normal(size=k)


@pytest.mark.parametrize(
    ("n", "k", "H"), [(6, 3, np.eye(3, 6)), (3, 3, np.eye(3)), (3, 2, None), (6, 3, None)]
)
def test_joseph_update_is_the_numpy_formula(n, k, H):
    rng = np.random.default_rng(n * 10 + k)
    for _ in range(50):
        P, HH, R, nu = _problem(rng, n, k, H)
        d2, Knu, P_post = ref_update(P, HH, R, nu)
        out = joseph_update(P, HH, R, nu, np.inf)
        assert out.shape == (1 + n + n * n,)
        assert out[0] == pytest.approx(d2, rel=1e-12)
        assert out[1 : 1 + n] == pytest.approx(Knu, rel=1e-10, abs=1e-12)
        P_got = out[1 + n :].reshape(n, n)
        assert np.allclose(P_got, P_post, rtol=1e-10, atol=1e-13)
        assert np.array_equal(P_got, P_got.T)  # symmetrised


def test_above_the_gate_only_the_distance():
    P, H, R, nu = _problem(np.random.default_rng(3), 6, 3, np.eye(3, 6))
    d2 = ref_update(P, H, R, nu)[0]
    out = joseph_update(P, H, R, nu, 0.5 * d2)
    assert out[0] == pytest.approx(d2, rel=1e-12)
    assert np.isnan(out[1:]).all()
    assert not np.isnan(joseph_update(P, H, R, nu, 2.0 * d2)).any()


def test_a_singular_innovation_covariance_raises():
    with pytest.raises(np.linalg.LinAlgError):
        joseph_update(np.zeros((3, 3)), np.eye(3), np.zeros((3, 3)), np.ones(3), np.inf)


def test_track_delivery_is_predict_covariance_at_the_prediction_and_update():
    """The fused delivery against its three steps in numpy: F P Fᵀ + Q, σ²(JᵀJ)⁻¹ at the
    predicted position (R when there are no views) and the gated Joseph update (H = [I 0])."""
    model = ConstantVelocityModel(0.01, 0.3)
    views = list(stereo_pair().values())
    packed = np.concatenate([v.packed for v in views])
    rng = np.random.default_rng(5)
    H = np.eye(3, 6)
    for k in range(40):
        A = rng.normal(size=(6, 6))
        P = 1e-3 * (A @ A.T) + 1e-4 * np.eye(6)
        x = np.concatenate(
            [np.array([1.5, 0.0, 1.2]) + rng.normal(0, 0.2, 3), rng.normal(0, 0.1, 3)]
        )
        dt = 0.035 * (k % 3)
        F, Q, FQ = model.matrices(dt)
        z, R = x[:3] + rng.normal(0, 0.01, 3), 1e-4 * np.eye(3)
        geo = packed if k % 2 else np.empty(0)
        out = track_delivery(x, P, FQ, geo, z, R, 0.04, 0.5, np.inf)
        xp, Pp = F @ x, F @ P @ F.T + Q
        Rm = triangulation_covariance(views, xp[:3], 0.04, 0.5) if k % 2 else R
        d2, Knu, P_post = ref_update(Pp, H, Rm, z - xp[:3])
        assert out[0] == pytest.approx(d2, rel=1e-10)
        assert np.allclose(out[1:7], xp, rtol=1e-14, atol=1e-15)
        assert np.allclose(out[7:43].reshape(6, 6), Pp, rtol=1e-12, atol=1e-16)
        assert np.allclose(out[43:49], xp + Knu, rtol=1e-12, atol=1e-14)
        assert np.allclose(out[49:].reshape(6, 6), P_post, rtol=1e-9, atol=1e-15)
        gated = track_delivery(x, P, FQ, geo, z, R, 0.04, 0.5, 0.5 * d2)
        assert np.array_equal(gated[:43], out[:43]) and np.isnan(gated[43:]).all()
