"""The hierarchy of QPs' compiled kernels equal the plain formulas they stand for."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.solvers import nullspace_solve
from runtime.solvers.hqp_kernel import Workspace, advance, level_problem, settle
from runtime.solvers.nullspace import RCOND

stacks = st.tuples(
    st.integers(0, 2**32 - 1),
    st.integers(4, 16),
    st.lists(st.integers(1, 5), min_size=1, max_size=5),
)


def random_stack(seed, n, dims):
    rng = np.random.default_rng(seed)
    return [(rng.normal(size=(m, n)), rng.normal(size=m)) for m in dims]


def stacked(levels):
    offsets = np.cumsum([0] + [J.shape[0] for J, _ in levels]).astype(np.int64)
    return np.concatenate([J for J, _ in levels]), np.concatenate([v for _, v in levels]), offsets


def start(n):
    ws = Workspace(n)
    Workspace.matrix(ws.Z, n, n)[:] = np.eye(n)
    return ws


def advance_from_top(levels, n, lower, upper):
    ws = start(n)
    J_all, v_all, offsets = stacked(levels)
    out = advance(
        J_all, v_all, offsets, 0, n, True, lower, upper, RCOND, ws.x, ws.Z, ws.W, ws.s, ws.c
    )
    return ws, out


@settings(max_examples=40, deadline=None)
@given(stacks)
def test_advance_without_bounds_is_eq1(stack):
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    inf = np.full(n, np.inf)
    ws, (i, k, _) = advance_from_top(levels, n, -inf, inf)
    assert i == len(levels)
    np.testing.assert_allclose(ws.x, nullspace_solve(levels), rtol=1e-12, atol=1e-12)
    Z = Workspace.matrix(ws.Z, n, k)  # what eq. (1) leaves: orthonormal, in every J's kernel
    np.testing.assert_allclose(Z.T @ Z, np.eye(k), atol=1e-12)
    for J, _ in levels:
        np.testing.assert_allclose(J @ Z, 0.0, atol=1e-10)


def _level_problem(ws, k, r, lower, upper):
    """The level's QP built into ``ws`` (no weight on the unused directions, a joint whose row
    of W is within 1e-12 of 0 does not move); its number of rows."""
    return level_problem(
        k, r, ws.x, lower, upper, 0.0, 1e-12,
        ws.W, ws.s, ws.c, ws.h, ws.f, ws.G, ws.lo, ws.hi, ws.rows,
    )  # fmt: skip


@settings(max_examples=40, deadline=None)
@given(stacks)
def test_the_level_qp_is_the_levels_least_squares(stack):
    """½yᵀdiag(h)y + fᵀy = ½‖J W y − b‖² − ½‖b‖² (b = v − J x) on the level that stops, and
    its rows are W's for the bounded joints it moves, with y = 0 feasible."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    bound = 0.5 * np.abs(nullspace_solve(levels[:1])).max()
    lower, upper = np.full(n, -bound), np.full(n, bound)
    ws, (i, k, r) = advance_from_top(levels, n, lower, upper)
    assert i == 0  # the first level's step leaves the bounds
    p = _level_problem(ws, k, r, lower, upper)
    J, v = levels[0]
    W = Workspace.matrix(ws.W, n, k)
    b = v - J @ ws.x
    y = np.random.default_rng(seed).normal(size=k)
    quadratic = 0.5 * y @ (ws.h[:k] * y) + ws.f[:k] @ y
    expected = 0.5 * np.sum((J @ W @ y - b) ** 2) - 0.5 * b @ b
    np.testing.assert_allclose(quadratic, expected, rtol=1e-10, atol=1e-10)
    np.testing.assert_array_equal(Workspace.matrix(ws.G, p, k), W[ws.rows[:p]])
    assert np.all(ws.lo[:p] <= 0) and np.all(ws.hi[:p] >= 0)


def test_settle_keeps_the_level_and_its_active_bounds():
    rng = np.random.default_rng(4)
    n = 8
    levels = [(rng.normal(size=(2, n)), 10 * rng.normal(size=2))]
    lower, upper = np.full(n, -0.5), np.full(n, 0.5)
    ws, (_, k, r) = advance_from_top(levels, n, lower, upper)
    p = _level_problem(ws, k, r, lower, upper)
    y = np.zeros(k)
    lam = np.zeros(p)
    lam[[1, 4]] = [1.0, -1.0]  # two rows active, at their upper and lower bounds
    G = Workspace.matrix(ws.G, p, k)
    ws.hi[1], ws.lo[4] = G[1] @ y, G[4] @ y
    k2 = settle(k, r, p, y, lam, 1e-7, RCOND, ws.W, ws.f, ws.G, ws.lo, ws.hi, ws.rows, ws.x, ws.Z)
    Z = Workspace.matrix(ws.Z, n, k2)
    assert k2 == n - 2 - 2
    np.testing.assert_allclose(Z.T @ Z, np.eye(k2), atol=1e-12)
    np.testing.assert_allclose(levels[0][0] @ Z, 0.0, atol=1e-12)
    np.testing.assert_allclose(Z[ws.rows[[1, 4]]], 0.0, atol=1e-12)
