import numpy as np
import pytest

from runtime.solvers import small


def test_the_same_bits_as_numpy_linalg():
    rng = np.random.default_rng(7)
    for _ in range(200):
        a = rng.normal(size=(3, 3))
        spd = a @ a.T + 1e-3 * np.eye(3)
        b, B, A = rng.normal(size=3), rng.normal(size=(3, 6)), rng.normal(size=(4, 4))
        assert small.solve(a, b).tobytes() == np.linalg.solve(a, b).tobytes()
        assert small.solve(a, B).tobytes() == np.linalg.solve(a, B).tobytes()
        assert small.inv(a).tobytes() == np.linalg.inv(a).tobytes()
        assert small.eigvalsh(spd).tobytes() == np.linalg.eigvalsh(spd).tobytes()
        for mine, theirs in zip(small.svd(A), np.linalg.svd(A), strict=True):
            assert mine.tobytes() == theirs.tobytes()


def test_solves_what_they_claim():
    rng = np.random.default_rng(8)
    a, b = rng.normal(size=(3, 3)), rng.normal(size=3)
    assert np.allclose(a @ small.solve(a, b), b)
    assert np.allclose(small.inv(a) @ a, np.eye(3))
    u, s, vt = small.svd(rng.normal(size=(4, 3)))
    assert u.shape == (4, 4) and s.shape == (3,) and vt.shape == (3, 3)


def test_a_singular_matrix_raises_like_numpy():
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        small.solve(np.zeros((3, 3)), np.ones(3))
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        small.inv(np.ones((3, 3)))
