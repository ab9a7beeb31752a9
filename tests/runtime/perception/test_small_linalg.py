"""small_linalg: np.linalg's results bit for bit, and its errors, on perception's small matrices."""

import numpy as np
import pytest

from runtime.perception import small_linalg


def _spd(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.normal(size=(n, n))
    return a @ a.T + 0.1 * np.eye(n)


@pytest.mark.parametrize("seed", range(20))
def test_same_bits_as_numpy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b1, b2 = _spd(rng, 3), rng.normal(size=3), rng.normal(size=(3, 6))
    assert np.array_equal(small_linalg.solve(a, b1), np.linalg.solve(a, b1))
    assert np.array_equal(small_linalg.solve(a, b2), np.linalg.solve(a, b2))
    assert np.array_equal(small_linalg.inv(a), np.linalg.inv(a))
    assert np.array_equal(small_linalg.eigvalsh(a), np.linalg.eigvalsh(a))
    A = rng.normal(size=(4, 4))
    for mine, theirs in zip(small_linalg.svd(A), np.linalg.svd(A), strict=True):
        assert np.array_equal(mine, theirs)


def test_solves_and_inverts() -> None:
    a = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 2.0]])
    x = np.array([1.0, -2.0, 0.5])
    assert np.allclose(small_linalg.solve(a, a @ x), x)
    assert np.allclose(small_linalg.inv(a) @ a, np.eye(3))
    assert np.allclose(
        np.sort(small_linalg.eigvalsh(a)),
        np.linalg.eigvals(a).real[np.argsort(np.linalg.eigvals(a).real)],
    )
    u, s, vh = small_linalg.svd(a)
    assert np.allclose(u @ np.diag(s) @ vh, a)


def test_singular_matrix_raises_like_numpy() -> None:
    a = np.ones((3, 3))
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        small_linalg.solve(a, np.ones(3))
    with pytest.raises(np.linalg.LinAlgError, match="Singular matrix"):
        small_linalg.inv(a)


def test_without_numpys_private_gufuncs_the_public_wrappers_serve(monkeypatch):
    """A numpy that no longer has numpy.linalg._umath_linalg: the module still imports and its
    functions are np.linalg's."""
    import importlib
    import sys

    import runtime.perception.small_linalg as module

    monkeypatch.setitem(sys.modules, "numpy.linalg._umath_linalg", None)
    monkeypatch.delattr(np.linalg, "_umath_linalg", raising=False)
    try:
        fallback = importlib.reload(module)
        assert fallback.solve is np.linalg.solve
        assert fallback.svd is np.linalg.svd
        a = np.array([[2.0, 1.0], [1.0, 3.0]])
        assert np.array_equal(fallback.inv(a), np.linalg.inv(a))
    finally:
        monkeypatch.undo()
        importlib.reload(module)
