"""hqp_solve: equals eq. (1) when bounds are slack, never violates them, keeps strict priority."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from runtime.run_options import RunOptions
from runtime.solvers import (
    DEFAULT_QP_SOLVER,
    SolverError,
    available_qp_solvers,
    hqp_solve,
    nullspace_solve,
)
from runtime.solvers.level_qp import DAQP_PRIMAL_TOL
from runtime.stack.controller import ControllerConfig


def random_stack(seed, n, dims):
    rng = np.random.default_rng(seed)
    return [(rng.normal(size=(m, n)), rng.normal(size=m)) for m in dims]


stacks = st.tuples(
    st.integers(0, 2**32 - 1),
    st.integers(4, 16),
    st.lists(st.integers(1, 5), min_size=1, max_size=4),
)


@settings(max_examples=40, deadline=None)
@given(stacks)
def test_equals_nullspace_when_bounds_are_slack(stack):
    """Slack for every level's step (eq. (1) on the levels down to it): no QP is solved, and
    the answer is eq. (1)'s to the last bits."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    ref = nullspace_solve(levels)
    steps = [np.abs(nullspace_solve(levels[: k + 1])) for k in range(len(levels))]
    margin = np.max(steps, axis=0) + 1.0
    np.testing.assert_allclose(hqp_solve(levels, -margin, margin), ref, atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(stacks)
@example((240, 5, [4, 1]))  # OSQP alone: 5.6 off (its tolerance on an ill-conditioned level)
def test_equals_nullspace_when_bounds_are_slack_at_the_end_only(stack):
    """Slack for the answer but not for a level's own step: a QP moves that level within the
    bounds, and the levels below still reach eq. (1)'s answer (to the QP solvers' accuracy)."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    ref = nullspace_solve(levels)
    margin = np.abs(ref) + 1.0
    scale = max(1.0, float(np.abs(ref).max()))
    np.testing.assert_allclose(hqp_solve(levels, -margin, margin), ref, atol=1e-5 * scale)


@settings(max_examples=25, deadline=None)
@given(stacks, st.floats(0.05, 0.5), st.floats(-0.05, 0.3))
def test_never_violates_bounds(stack, width, offset):
    """Also bounds that exclude q̇ = 0 (a joint pushed back inside its limits)."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    lower = np.full(n, offset - width)
    upper = np.full(n, offset + width)
    lower[0] = 0.01  # the first joint must move up
    upper[0] = max(upper[0], 0.02)
    x = hqp_solve(levels, lower, upper)
    assert np.all(x >= lower) and np.all(x <= upper)


@settings(max_examples=25, deadline=None)
@given(stacks)
@example((23411, 15, [5, 1, 5, 2]))  # OSQP needs ~4x its usual iterations on level 3: retried
def test_strict_priority_when_bounds_bind(stack):
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    bound = 0.5 * np.abs(nullspace_solve(levels)).max() + 1e-3  # binds
    lower, upper = np.full(n, -bound), np.full(n, bound)
    x = hqp_solve(levels, lower, upper)
    J1, v1 = levels[0]
    best = lsq_linear(J1, v1, bounds=(lower, upper), method="bvls", tol=1e-14).x
    assert np.linalg.norm(J1 @ x - v1) == pytest.approx(np.linalg.norm(J1 @ best - v1), abs=1e-7)
    for i in range(1, len(levels)):
        prefix = hqp_solve(levels[:i], lower, upper)
        for J, v in levels[:i]:
            assert np.linalg.norm(J @ x - v) == pytest.approx(
                np.linalg.norm(J @ prefix - v), abs=1e-6
            )


@settings(max_examples=40, deadline=None)
@given(stacks)
@example((815248551, 8, [4, 4, 2]))  # OSQP refined by DAQP at ε = 1e-12: 1.5e-8 above
@example((1040473358, 16, [5, 4]))  # 2.3e-9 above
@example((4869, 6, [2, 2, 1, 1]))  # 5.1e-11 above, |v1| = 4: within DAQP's primal tolerance
def test_the_first_level_is_exact_when_bounds_bind(stack):
    """Its residual is the bounded least squares' (BVLS) to DAQP's primal tolerance: each QP
    is solved exactly, with no regularisation (an iterative solver within its tolerance, or ε
    on the Hessian, left it up to 1.5e-8 above); what remains is the feasibility DAQP is asked
    for (``primal_tol``, 1e-10), which a feasible first level may miss by that much."""
    seed, n, dims = stack
    levels = random_stack(seed, n, dims)
    bound = 0.5 * np.abs(nullspace_solve(levels)).max() + 1e-3
    lower, upper = np.full(n, -bound), np.full(n, bound)
    J1, v1 = levels[0]
    best = lsq_linear(J1, v1, bounds=(lower, upper), method="bvls", tol=1e-14).x
    excess = np.linalg.norm(J1 @ hqp_solve(levels, lower, upper) - v1) - np.linalg.norm(
        J1 @ best - v1
    )
    assert excess <= DAQP_PRIMAL_TOL * max(1.0, np.linalg.norm(v1))


def test_the_measured_backend_is_the_default_everywhere():
    """DAQP (exact, and the fastest in benchmarks/bench_solvers.py) unless one is named."""
    assert DEFAULT_QP_SOLVER == "daqp"
    assert ControllerConfig().qp_solver == DEFAULT_QP_SOLVER
    assert RunOptions(out="x").qp_solver == DEFAULT_QP_SOLVER


def test_a_bound_makes_the_next_level_give_way():
    """Two joints, level 1 wants x0 + x1 = 2 with x0 ≤ 0.5; level 2 wants x0 = x1."""
    levels = [(np.array([[1.0, 1.0]]), np.array([2.0])), (np.array([[1.0, -1.0]]), np.zeros(1))]
    x = hqp_solve(levels, np.array([-1.0, -5.0]), np.array([0.5, 5.0]))
    np.testing.assert_allclose(x, [0.5, 1.5], atol=1e-7)  # level 1 met, level 2 gives way


@pytest.mark.skipif("osqp" not in available_qp_solvers(), reason="osqp not installed")
def test_another_backend_by_name():
    levels = random_stack(3, 10, [3, 2, 4])
    bounds = (np.full(10, -0.2), np.full(10, 0.2))
    np.testing.assert_allclose(
        hqp_solve(levels, *bounds, solver="osqp"), hqp_solve(levels, *bounds), atol=1e-6
    )


def test_unknown_solver_lists_the_installed_ones():
    with pytest.raises(SolverError, match=r"installed: .*osqp"):
        hqp_solve([(np.eye(2), np.zeros(2))], solver="gurobi")


def test_empty_bounds_are_refused():
    with pytest.raises(SolverError, match=r"lower 1\.0 > upper 0\.0"):
        hqp_solve([(np.eye(2), np.zeros(2))], np.array([0.0, 1.0]), np.array([1.0, 0.0]))


def test_a_solve_does_not_depend_on_the_one_before():
    """The buffers kept between solves carry nothing over."""
    first, second = random_stack(1, 10, [3, 2, 4]), random_stack(2, 10, [5, 5])
    bounds = (np.full(10, -0.2), np.full(10, 0.2))
    alone = hqp_solve(first, *bounds)
    hqp_solve(second, *bounds)
    np.testing.assert_array_equal(hqp_solve(first, *bounds), alone)
