"""The constant-velocity Kalman filter in the world frame."""

import numpy as np
import pytest

from runtime.perception import kalman
from runtime.perception.errors import PerceptionError
from runtime.perception.kalman import ConstantVelocityModel, GaussianState

MODEL = ConstantVelocityModel(0.05)


def _state(t=0.0):
    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 6))
    return GaussianState(t, rng.normal(size=6), A @ A.T + 0.1 * np.eye(6))


def test_prediction_composes_exactly():
    """F(a)F(b) = F(a+b) and F(b)Q(a)F(b)ᵀ + Q(b) = Q(a+b): 200 Hz steps equal one jump."""
    s = _state()
    stepped = s
    for _ in range(7):
        stepped = MODEL.predict(stepped, 0.005)
    jumped = MODEL.predict(s, 0.035)
    assert stepped.t == pytest.approx(0.035)
    assert stepped.x == pytest.approx(jumped.x, abs=1e-12)
    assert pytest.approx(jumped.P, abs=1e-12) == stepped.P


def test_process_noise_is_the_white_acceleration_integral():
    dt, q = 0.1, 0.05
    Q = MODEL.process_noise(dt)
    assert Q[0, 0] == pytest.approx(q * dt**3 / 3)
    assert Q[0, 3] == pytest.approx(q * dt**2 / 2)
    assert Q[3, 3] == pytest.approx(q * dt)
    assert Q[0, 1] == 0.0
    assert np.all(np.linalg.eigvalsh(Q) > -1e-15)


def test_update_fuses_like_the_information_form():
    s = _state()
    z, R = np.array([0.3, -0.1, 1.2]), np.diag([1e-3, 2e-3, 5e-3])
    post = MODEL.update(s, z, R)
    H = np.hstack([np.eye(3), np.zeros((3, 3))])
    info = np.linalg.inv(s.P) + H.T @ np.linalg.inv(R) @ H
    P = np.linalg.inv(info)
    x = P @ (np.linalg.solve(s.P, s.x) + H.T @ np.linalg.solve(R, z))
    assert pytest.approx(P, abs=1e-10) == post.P
    assert post.x == pytest.approx(x, abs=1e-9)
    assert np.all(np.linalg.eigvalsh(post.P) > 0.0)


def test_innovation_distance():
    s = GaussianState(0.0, np.zeros(6), np.eye(6) * 0.01)
    d2 = MODEL.gated_update(s, np.array([0.3, 0.0, 0.0]), np.eye(3) * 0.08, 0.0)[0]
    assert d2 == pytest.approx(0.09 / 0.09)


def test_tracks_a_constant_velocity_point():
    """With little process noise the filter becomes a least-squares line fit."""
    model = ConstantVelocityModel(1e-3)
    rng = np.random.default_rng(2)
    v = np.array([0.1, -0.05, 0.02])
    R = np.eye(3) * 1e-4
    s = model.initial(0.0, rng.normal(0, 0.01, 3), R, 0.3)
    for k in range(1, 120):
        s = model.predict_to(s, k / 30)
        s = model.update(s, v * k / 30 + rng.normal(0, 0.01, 3), R)
    assert s.velocity == pytest.approx(v, abs=0.02)
    assert s.position == pytest.approx(v * 119 / 30, abs=0.01)


def test_rejects_bad_parameters():
    with pytest.raises(PerceptionError, match="accel_density must be > 0"):
        ConstantVelocityModel(0.0)
    with pytest.raises(PerceptionError, match="backwards"):
        MODEL.predict(_state(1.0), -0.01)


def test_ornstein_uhlenbeck_velocity_is_exact_and_settles_when_coasting():
    """With τ, predicting in 200 Hz steps equals one jump; a coasting estimate moves τ·v₀ at
    most and stops; as τ grows the model tends to constant velocity."""
    ou = ConstantVelocityModel(0.01, velocity_time_constant=0.3)
    s0 = GaussianState(0.0, np.array([1.0, 0.0, 1.0, 0.1, 0.0, 0.0]), np.eye(6) * 1e-4)
    stepped = s0
    for _ in range(200):
        stepped = ou.predict(stepped, 0.005)
    jump = ou.predict(s0, 1.0)
    np.testing.assert_allclose(stepped.x, jump.x, atol=1e-12)
    np.testing.assert_allclose(stepped.P, jump.P, atol=1e-12)
    far = ou.predict(s0, 10.0)
    assert far.x[0] == pytest.approx(1.0 + 0.3 * 0.1, abs=1e-6)  # p₀ + τ·v₀, then it stays
    assert abs(far.x[3]) < 1e-12
    slow = ConstantVelocityModel(0.01, velocity_time_constant=1e6)
    cv = ConstantVelocityModel(0.01)
    np.testing.assert_allclose(slow.transition(0.1), cv.transition(0.1), atol=1e-6)
    np.testing.assert_allclose(slow.process_noise(0.1), cv.process_noise(0.1), rtol=1e-4)
    with pytest.raises(PerceptionError, match="velocity_time_constant"):
        ConstantVelocityModel(0.01, velocity_time_constant=0.0)


@pytest.mark.parametrize("tau", [None, 2.0])
def test_model_matrices_are_the_numpy_block_products_bit_for_bit(tau):
    """F and Q entry by entry as ``s * np.eye(3)`` blocks give them (signed zeros included)."""
    model = ConstantVelocityModel(0.05, tau)
    eye = np.eye(3)
    for dt in (1e-9, 0.005, 0.03, 0.7, 40.0):
        F = np.eye(6)
        if tau is None:
            F[:3, 3:] = dt * eye
        else:
            u = -np.expm1(-dt / tau)
            F[:3, 3:] = tau * u * eye
            F[3:, 3:] = (1.0 - u) * eye
        assert model.transition(dt).tobytes() == F.tobytes()
        Q = model.process_noise(dt)
        assert Q.shape == (6, 6) and np.array_equal(Q, Q.T)
        assert Q[0, 1] == 0.0 and Q[0, 4] == 0.0 and Q[3, 4] == 0.0
    for a, b, c, d in [(-1.0, 2.0, -0.0, 0.0), (1e-300, -3.0, 5.0, -7.5)]:
        blocks = np.block([[a * eye, b * eye], [c * eye, d * eye]])
        assert kalman._blocks(a, b, c, d).tobytes() == blocks.tobytes()


@pytest.mark.parametrize("tau", [None, 0.3])
def test_predict_keeps_its_matrices_per_dt_and_gives_the_same_bits(tau):
    """A repeated dt reuses F(dt), Q(dt) (read-only), with the result of fresh matrices."""
    model = ConstantVelocityModel(0.01, tau)
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6))
    s = GaussianState(0.0, rng.normal(size=6), A @ A.T)
    for dt in (0.005, 0.01, 0.005, 0.035, 0.01):
        F, Q = model.transition(dt), model.process_noise(dt)
        fresh = GaussianState(dt, F @ s.x, F @ s.P @ F.T + Q)
        got = model.predict(s, dt)
        assert got.x.tobytes() == fresh.x.tobytes() and got.P.tobytes() == fresh.P.tobytes()
    assert sorted(model._matrices) == [0.005, 0.01, 0.035]
    F, Q = model._matrices[0.005][:2]
    assert not F.flags.writeable and not Q.flags.writeable
    assert model == ConstantVelocityModel(0.01, tau)  # the memo is not part of the value


def test_a_prediction_computes_its_covariance_when_first_read():
    """predict() leaves P⁻ = F P Fᵀ + Q for its first read (the same bits, then kept)."""
    model = ConstantVelocityModel(0.01, 0.3)
    s = GaussianState(0.0, np.arange(6.0), np.eye(6))
    got = model.predict(s, 0.02)
    assert "P" not in vars(got)  # not computed yet
    F, Q = model.transition(0.02), model.process_noise(0.02)
    assert got.P.tobytes() == (F @ s.P @ F.T + Q).tobytes()
    assert got.P is got.P and "P" in vars(got)


def test_gated_update_is_the_update_below_the_gate_and_none_above():
    """gated_update gives d² = νᵀS⁻¹ν and, below the gate, update()'s posterior."""
    rng = np.random.default_rng(11)
    A = rng.normal(size=(6, 6))
    s = GaussianState(0.0, rng.normal(size=6), A @ A.T + np.eye(6))
    z, R = rng.normal(size=3), np.diag([0.01, 0.02, 0.03])
    nu = z - s.x[:3]
    d2 = float(nu @ np.linalg.solve(s.P[:3, :3] + R, nu))  # νᵀS⁻¹ν
    plain = MODEL.update(s, z, R)
    got, post = MODEL.gated_update(s, z, R, d2 * 1.01)
    assert got == pytest.approx(d2, rel=1e-12) and post is not None
    assert post.x.tobytes() == plain.x.tobytes() and post.P.tobytes() == plain.P.tobytes()
    assert MODEL.gated_update(s, z, R, d2 * 0.99) == (pytest.approx(d2, rel=1e-12), None)
