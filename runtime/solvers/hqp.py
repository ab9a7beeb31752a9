"""Strict priorities with bounds: a hierarchy of QPs (Kanoun et al. 2011; Escande et al. 2014).

Level i (highest first) minimises its residual over the solutions of the levels above, with the
joint-velocity bounds as hard inequalities at every level:

    w_i* = min_x ‖J_i x − v_i‖²   s.t.  J_j x = v_j + w_j*  (j < i),   lower ≤ x ≤ upper

The equalities of the levels above are eliminated exactly rather than passed to the QP solver:
their solution set is ``x = x_{i−1} + Z_{i−1} y`` with Z an orthonormal null-space basis, as in
:mod:`runtime.solvers.nullspace` (the optimal residual of a level is unique, so this set is exact,
not an approximation). Each level is then a small QP in y (k_i variables, DoF left):

    min_y ½‖A y − b‖²   s.t.  lower − x ≤ Z y ≤ upper − x,   A = J_i Z, b = v_i − J_i x

If the unconstrained minimiser ``y = A⁺b`` (the step of eq. (1)) already satisfies the bounds, it
is the solution and no QP is solved: with slack bounds ``hqp_solve`` returns exactly eq. (1).
The levels are walked by a compiled kernel (:mod:`runtime.solvers.hqp_kernel`) until a step
leaves the bounds; that level's QP is posed in the coordinates of A's right singular vectors
(A = U S Vᵀ, y = V c: the Hessian is diag(σ₁², …, σ_r², 0, …), the rows are those of W = Z V for the
joints the level can move and whose bounds are finite) and solved by
:func:`~runtime.solvers.level_qp.solve_level` (DAQP by default, any qpsolvers backend by name).
Its optimal set, the directions that keep A y and every bound active with a non-zero multiplier
(complementary slackness holds for all optimal points of a convex QP), is the next level's null
space. After the last level, if a bound was active, a final QP picks the smallest-norm x among
the optimal ones (what eq. (1) returns when nothing binds), unless the unconstrained
smallest-norm correction keeps the bounds or no freedom is left (the showcase: its last level,
the joint-limit gradient, uses every DoF). x is finally clipped to the bounds, removing the QP
solver's tolerance (≤ 1e-10) so that the bounds hold exactly.

**Backend, by measurement** (``benchmarks/bench_solvers.py`` times the showcase's stack and
bounds; the figures are in the README): DAQP, a dual active-set method, finishes a level of the
showcase in a few iterations (about one per active bound) and exactly, so it is called directly
and is the default; OSQP (ADMM, through qpsolvers) needs tight tolerances and DAQP's refinement
after it, and stays selectable by name. A level is a few rows over at most n variables: the
time goes to the calls around the arithmetic, hence the compiled walk between QPs and one
DAQP call per QP; a warm start from the last tick's active set would save DAQP iterations,
which are not where the time goes.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from itertools import accumulate

import numpy as np

from runtime.solvers.hqp_kernel import Workspace, advance, level_problem, settle
from runtime.solvers.level_qp import (
    DEFAULT_QP_SOLVER,
    available_qp_solvers,
    check_solver,
    solve_level,
)
from runtime.solvers.levels import Level, SolverError, check_levels
from runtime.solvers.nullspace import RCOND

__all__ = ["DEFAULT_QP_SOLVER", "REGULARIZATION", "available_qp_solvers", "hqp_solve"]

# The weight of the directions a level's objective does not use: none (DAQP solves the
# singular QP by proximal steps, run to convergence). A regularisation ε instead biases the
# level: ε = 1e-9 left a level whose step must use its free direction to keep the bounds 5.6
# off eq. (1)'s answer (tests: slack at the end only), ε = 1e-10 had DAQP call 6 of the
# showcase's 2753 ticks infeasible, and below 3.7e-11 DAQP took ε as zero anyway.
REGULARIZATION = 0.0
_SLACK = 1e-12  # how far outside a bound an unconstrained step may be and still count as inside
_ACTIVE = 1e-7  # relative multiplier (and gap) above which a bound counts as active
_KEPT = threading.local()  # each thread's workspaces, by joint count


def hqp_solve(
    levels: Sequence[Level],
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    solver: str = DEFAULT_QP_SOLVER,
    *,
    rcond: float = RCOND,
    n: int | None = None,
) -> np.ndarray:
    """x = q̇ (n,) for levels ``[(J_i (m_i, n), v_i (m_i,)), ...]`` with ``lower ≤ x ≤ upper``.

    ``lower``/``upper`` (n,) may hold ±inf; None means unbounded. ``solver`` names the QP
    backend: ``daqp`` (the default: exact, and the fastest measured) or any other qpsolvers
    backend (``osqp``, ...). Raises :class:`SolverError` for an unknown solver, inconsistent
    bounds or a QP that fails.
    """
    checked, n = check_levels(levels, n, finite=False)
    check_solver(solver)
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    hi = np.full(n, np.inf) if upper is None else np.asarray(upper, dtype=float)
    if lo.shape != (n,) or hi.shape != (n,):
        raise SolverError(f"bounds have shapes {lo.shape}, {hi.shape}; expected ({n},)")
    bad = np.flatnonzero(~(lo <= hi))
    if bad.size:
        i = int(bad[0])
        raise SolverError(f"bounds are empty at joint {i}: lower {lo[i]} > upper {hi[i]}")
    J_all, v_all, offsets = _stacked(checked, n)
    if not (np.isfinite(J_all).all() and np.isfinite(v_all).all()):
        check_levels(checked, n)  # names the level with a NaN or an infinity
    ws = _workspace(n)
    x = ws.x
    x[:] = np.clip(0.0, lo, hi)  # a feasible start
    lo_in, hi_in = lo - _SLACK, hi + _SLACK
    Workspace.matrix(ws.Z, n, n)[:] = np.eye(n)
    k, identity, bound = n, True, False  # Z is still the identity: the kernel skips it
    i, L = 0, len(checked)
    while True:
        buffers = (x, ws.Z, ws.W, ws.s, ws.c)
        i, k, r = advance(J_all, v_all, offsets, i, k, identity, lo_in, hi_in, rcond, *buffers)
        if i >= L:
            break
        identity, bound = False, True
        qp = (ws.h, ws.f, ws.G, ws.lo, ws.hi, ws.rows)
        p = level_problem(k, r, x, lo, hi, REGULARIZATION, _SLACK, ws.W, ws.s, ws.c, *qp)
        G = Workspace.matrix(ws.G, p, k)
        y, lam = solve_level(ws.h[:k], ws.f[:k], G, ws.lo[:p], ws.hi[:p], solver, f"level {i}")
        k = settle(k, r, p, y, lam, _ACTIVE, rcond, ws.W, *qp[1:], x, ws.Z)
        i += 1
    if bound and k:
        Z = Workspace.matrix(ws.Z, n, k)
        step = -Z @ (Z.T @ x)  # the unconstrained smallest-norm correction
        if not _inside(x + step, lo, hi):
            ws.W[: n * k] = ws.Z[: n * k]
            qp = (ws.h, ws.f, ws.G, ws.lo, ws.hi, ws.rows)
            p = level_problem(k, 0, x, lo, hi, 1.0, _SLACK, ws.W, ws.s, ws.c, *qp)
            G = Workspace.matrix(ws.G, p, k)
            try:
                y, _ = solve_level(ws.h[:k], Z.T @ x, G, ws.lo[:p], ws.hi[:p], solver, "norm")
                step = Z @ y
            except SolverError:
                step = np.zeros(n)  # a refinement only: x is already optimal for every level
        x = x + step
    return np.clip(x, lo, hi)


def _workspace(n: int) -> Workspace:
    """This thread's buffers for n joints (kept: a solve allocates nothing of its own)."""
    kept: dict[int, Workspace] = _KEPT.__dict__.setdefault("workspaces", {})
    ws = kept.get(n)
    if ws is None:
        ws = kept[n] = Workspace(n)
    return ws


def _stacked(levels: list[Level], n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """J (M, n), v (M,) and offsets (L + 1,) of the levels, for the kernel."""
    if not levels:
        return np.zeros((0, n)), np.zeros(0), np.zeros(1, np.int64)
    Js, vs = zip(*levels, strict=True)
    offsets = np.array([0, *accumulate(J.shape[0] for J in Js)], np.int64)
    return np.ascontiguousarray(np.concatenate(Js)), np.concatenate(vs), offsets


def _inside(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    return bool(np.all(x >= lo - _SLACK) and np.all(x <= hi + _SLACK))
