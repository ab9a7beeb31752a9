"""The compiled gated Joseph update against the numpy formulas it replaced.

The reference is the former numpy code of ``ConstantVelocityModel.innovation`` / ``update`` and
``HeldObject._update``; the kernel must agree with it to 1e-12 (relative) on random problems of
the shapes perception uses: the world track (n = 6, H = [I 0]), a held object's stereo point
(n = 3, H = I) and its image point (n = 3, k = 2).
"""

import numpy as np
import pytest

from runtime.perception.kalman_kernel import joseph_update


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
