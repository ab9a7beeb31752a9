"""nullspace_solve is eq. (1), and a lower level never changes a higher level's result."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.solvers import SolverError, nullspace_decompose, nullspace_solve
from runtime.solvers.nullspace import FactorCache


def eq1_reference(levels, damping=0.0):
    """Eq. (1) written literally: n×n projectors and an SVD pseudo-inverse per level."""
    n = levels[0][0].shape[1]
    qdot, P = np.zeros(n), np.eye(n)
    for J, v in levels:
        Jt = J @ P
        if damping:
            U, s, Vt = np.linalg.svd(Jt, full_matrices=False)
            keep = s > 1e-10 * max(1.0, s[0])
            inv = (Vt[keep].T * (s[keep] / (s[keep] ** 2 + damping**2))) @ U[:, keep].T
        else:
            inv = np.linalg.pinv(Jt, rtol=1e-10)
        qdot = qdot + inv @ (v - J @ qdot)
        P = P - np.linalg.pinv(Jt, rtol=1e-10) @ Jt
    return qdot


def random_stack(seed, n, dims, deficient=False):
    rng = np.random.default_rng(seed)
    levels = [(rng.normal(size=(m, n)), rng.normal(size=m)) for m in dims]
    if deficient and len(levels) > 1:
        J0, _ = levels[0]
        J1, v1 = levels[1]
        J1 = J1.copy()
        J1[0] = J0[0] * 0.7 - J0[-1] * 0.2  # a row inside the row space of level 0
        if J1.shape[0] > 1:
            J1[-1] = 2.0 * J1[0]  # two dependent rows within the level
        levels[1] = (J1, v1)
    return levels


stacks = st.tuples(
    st.integers(0, 2**32 - 1),
    st.integers(6, 30),
    st.lists(st.integers(1, 8), min_size=1, max_size=6),
)


@settings(max_examples=60, deadline=None)
@given(stacks, st.sampled_from([0.0, 0.05]))
def test_equals_eq1_on_full_rank_stacks(stack, damping):
    seed, n, dims = stack
    while sum(dims) > n:
        dims = dims[:-1] if len(dims) > 1 else [n]
    levels = random_stack(seed, n, dims)
    np.testing.assert_allclose(
        nullspace_solve(levels, damping), eq1_reference(levels, damping), atol=1e-9
    )


@settings(max_examples=60, deadline=None)
@given(stacks, st.booleans())
def test_a_lower_level_never_changes_a_higher_one(stack, deficient):
    """Also rank-deficient and over-determined stacks (sum of m_i above n)."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims, deficient)
    full = nullspace_solve(levels)
    for i in range(1, len(levels)):
        prefix = nullspace_solve(levels[:i])
        for J, _ in levels[:i]:
            np.testing.assert_allclose(J @ full, J @ prefix, atol=1e-8)


@settings(max_examples=40, deadline=None)
@given(stacks)
def test_each_level_is_a_least_squares_optimum_given_the_ones_above(stack):
    seed, n, dims = stack
    levels = random_stack(seed, n, dims, deficient=True)
    sol = nullspace_decompose(levels)
    np.testing.assert_allclose(sol.parts.sum(axis=0), sol.qdot, atol=1e-12)
    Z = sol.null_basis
    np.testing.assert_allclose(Z.T @ Z, np.eye(Z.shape[1]), atol=1e-10)
    for J, _ in levels:
        np.testing.assert_allclose(J @ Z, 0.0, atol=1e-9)
    assert Z.shape[1] == n - np.linalg.matrix_rank(np.vstack([J for J, _ in levels]), tol=1e-9)
    # level 1 alone: its velocity is the least-squares one, J1 q̇ = J1 J1⁺ v1
    J1, v1 = levels[0]
    np.testing.assert_allclose(J1 @ sol.qdot, J1 @ np.linalg.pinv(J1) @ v1, atol=1e-8)


def test_a_level_with_no_dof_left_gets_nothing_and_stays_finite():
    rng = np.random.default_rng(0)
    n = 8
    v1 = rng.normal(size=n)
    J2, v2 = rng.normal(size=(3, n)), rng.normal(size=3)
    sol = nullspace_decompose([(np.eye(n), v1), (J2, v2)])
    np.testing.assert_allclose(sol.qdot, v1, atol=1e-12)
    assert sol.ranks == (n, 0)
    np.testing.assert_array_equal(sol.parts[1], 0.0)
    assert sol.null_basis.shape == (n, 0)


def test_numerically_absorbed_level_is_truncated_not_inverted():
    """A level equal to the one above up to rounding: plain pinv would invert the noise."""
    rng = np.random.default_rng(1)
    J = rng.normal(size=(3, 10))
    noisy = J + 1e-14 * rng.normal(size=J.shape)
    qdot = nullspace_solve([(J, rng.normal(size=3)), (noisy, rng.normal(size=3))])
    assert np.abs(qdot).max() < 10.0


def test_damping_bounds_a_near_singular_level():
    J = np.array([[1.0, 0.0, 0.0], [1.0, 1e-7, 0.0]])
    v = np.array([0.0, 1.0])
    plain = nullspace_solve([(J, v)])
    damped = nullspace_solve([(J, v)], damping=0.01)
    assert np.abs(plain).max() > 1e6  # the exact pseudo-inverse explodes near the singularity
    assert np.abs(damped).max() < 100.0


def test_paper_eq_11_projector_of_the_walk_task():
    n = 30
    J_walk = np.hstack([np.eye(12), np.zeros((12, 18))])
    sol = nullspace_decompose([(J_walk, np.ones(12))])
    P = sol.null_basis @ sol.null_basis.T
    expected = np.zeros((n, n))
    expected[12:, 12:] = np.eye(18)
    np.testing.assert_allclose(P, expected, atol=1e-12)


@pytest.mark.parametrize(
    ("levels", "message"),
    [
        ([(np.zeros((2, 3)), np.zeros(3))], "expected J"),
        ([(np.zeros((2, 3)), np.zeros(2)), (np.zeros((1, 4)), np.zeros(1))], "n = 3"),
        ([(np.array([[np.nan, 0.0]]), np.zeros(1))], "level 0: J or v has a NaN"),
        ([], "no levels"),
    ],
)
def test_malformed_levels(levels, message):
    with pytest.raises(SolverError, match=message):
        nullspace_solve(levels)


def test_negative_damping_is_refused():
    with pytest.raises(SolverError, match="damping must be"):
        nullspace_solve([(np.eye(2), np.zeros(2))], damping=-1.0)


def test_empty_stack_with_a_size():
    sol = nullspace_decompose([], n=4)
    np.testing.assert_array_equal(sol.qdot, np.zeros(4))
    assert sol.null_basis.shape == (4, 4)


def _bits(sol):
    return (sol.qdot.tobytes(), sol.parts.tobytes(), sol.ranks, sol.null_basis.tobytes())


def test_factor_cache_gives_the_same_solution_bit_for_bit():
    """Constant leading levels (a walk, a posture) reuse their SVDs; changing ones do not, and a
    change of a leading level is noticed at once."""
    rng = np.random.default_rng(3)
    n = 30
    walk = np.zeros((12, n))
    walk[np.arange(12), np.arange(12)] = 1.0
    chest = np.zeros((2, n))
    chest[[0, 1], [12, 13]] = 1.0
    cache = FactorCache()
    for tick in range(12):
        moving = rng.normal(size=(3, n))
        lead = walk if tick < 8 else rng.normal(size=(12, n))  # the top level changes at 8
        levels = [
            (lead, rng.normal(size=12)),
            (chest, rng.normal(size=2)),
            (moving, rng.normal(size=3)),
        ]
        fresh = nullspace_decompose(levels, 1e-3)
        cached = nullspace_decompose(levels, 1e-3, cache=cache)
        assert _bits(cached) == _bits(fresh)
    # a level changed in place is a new matrix, even with the same array object
    J = rng.normal(size=(4, n))
    levels = [(J, np.ones(4)), (rng.normal(size=(2, n)), np.ones(2))]
    nullspace_decompose(levels, cache=cache)
    J[0, 0] += 1.0
    assert _bits(nullspace_decompose(levels, cache=cache)) == _bits(nullspace_decompose(levels))


def test_what_a_solve_returns_shares_nothing_with_the_cache():
    """Writing into a solution (its null basis, its parts) leaves the cached factors intact:
    the next solve is still the fresh one, bit for bit."""
    cache = FactorCache()
    levels = [(np.eye(3)[:1], np.ones(1)), (np.eye(3)[1:2], np.ones(1))]
    for _ in range(3):
        sol = nullspace_decompose(levels, cache=cache)
        sol.null_basis[:] = 7.0
        sol.parts[:] = 7.0
        sol.qdot[:] = 7.0
    assert _bits(nullspace_decompose(levels, cache=cache)) == _bits(nullspace_decompose(levels))


def test_factor_cache_follows_a_change_of_damping_or_rcond():
    """The cached ranks and damped inverses belong to one (rcond, damping): others refactor."""
    rng = np.random.default_rng(5)
    walk = np.hstack([np.eye(12), np.zeros((12, 18))])
    levels = [(walk, rng.normal(size=12)), (rng.normal(size=(3, 30)), rng.normal(size=3))]
    cache = FactorCache()
    for damping, rcond in [(1e-3, 1e-10), (0.5, 1e-10), (0.0, 1e-10), (0.0, 2.0), (1e-3, 1e-10)]:
        cached = nullspace_decompose(levels, damping, rcond=rcond, cache=cache)
        assert _bits(cached) == _bits(nullspace_decompose(levels, damping, rcond=rcond))


@pytest.mark.parametrize("seed", range(5))
def test_trusted_levels_give_the_checked_solution_bit_for_bit(seed):
    levels = random_stack(seed, 30, [12, 2, 2, 2, 3, 7], deficient=seed % 2 == 1)
    checked = nullspace_decompose(levels, 1e-3)
    trusted = nullspace_decompose(levels, 1e-3, n=30, trusted=True)
    assert trusted.qdot.tobytes() == checked.qdot.tobytes()
    assert trusted.parts.tobytes() == checked.parts.tobytes()
    assert trusted.null_basis.tobytes() == checked.null_basis.tobytes()


def test_the_cache_compares_bits_not_values():
    """−0.0 == 0.0 as floats, but a level stored with one is not reused for the other: the
    solve with the cache stays the fresh one bit for bit whatever the signs of zeros."""
    rng = np.random.default_rng(8)
    J = np.hstack([np.eye(3), np.zeros((3, 3))])
    negative = J.copy()
    negative[0, 4] = -0.0
    lower = (rng.normal(size=(2, 6)), rng.normal(size=2))
    cache = FactorCache()
    for top in (J, negative, J, negative):
        levels = [(top, np.ones(3)), lower]
        assert _bits(nullspace_decompose(levels, 1e-3, cache=cache)) == _bits(
            nullspace_decompose(levels, 1e-3)
        )


def test_a_stack_that_grows_and_shrinks_reuses_one_cache():
    """The cache's arrays grow with the stack (more levels, wider levels) and still serve a
    smaller one: each solve equals the fresh one."""
    rng = np.random.default_rng(9)
    cache = FactorCache()
    for sizes in ([2], [2, 3], [6, 1, 1, 4], [2], [12, 2, 2, 7], [1]):
        levels = [(rng.normal(size=(m, 20)), rng.normal(size=m)) for m in sizes]
        assert _bits(nullspace_decompose(levels, 1e-3, cache=cache)) == _bits(
            nullspace_decompose(levels, 1e-3)
        )


def test_trusted_levels_whose_rows_disagree_are_refused():
    """The kernel reads J and v by the same offsets: a v shorter than its J never reaches it."""
    levels = [(np.ones((2, 3)), np.ones(2)), (np.ones((2, 3)), np.ones(1))]
    with pytest.raises(SolverError, match=r"levels stack to J \(4, 3\) and v \(3,\)"):
        nullspace_decompose(levels, n=3, trusted=True)
