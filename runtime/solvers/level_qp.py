"""One level of the hierarchy of QPs handed to a QP solver: a diagonal Hessian and bounded rows.

    min_y ½ yᵀ diag(h) y + fᵀy   s.t.   lower ≤ G y ≤ upper                  (h ≥ 0, G (p, k))

:func:`~runtime.solvers.hqp.hqp_solve` poses each level so (in the coordinates of the level's
right singular vectors, where AᵀA is diagonal; the rows of G are the bounded joints' rows of the
null-space basis). :func:`solve_level` returns y and the rows' multipliers, from which the
caller reads the bounds every optimal point keeps.

**Backends.** ``daqp`` (the default, :data:`DEFAULT_QP_SOLVER`) is called directly: DAQP is an
exact dual active-set method for small dense QPs, takes the two-sided rows as they are, and
finishes a level of the showcase in a few iterations (one per active bound); ``benchmarks/
bench_solvers.py`` measures it against OSQP. Any other qpsolvers backend (``osqp``, ...) goes
through qpsolvers with one-sided rows; an iterative one (OSQP's ADMM) is given tight
tolerances, retried with more room when it stops at its iteration limit, and its answer is
refined by DAQP when DAQP's is better (an ill-conditioned level turns ADMM's tolerance into a
visible error and noisy multipliers). A level the chosen backend cannot solve goes to the other
(:data:`_FALLBACKS`).
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from collections.abc import Iterator
from typing import Any

import daqp
import numpy as np
import qpsolvers
import scipy.sparse as sp

from runtime.choices import DEFAULT_QP_SOLVER
from runtime.solvers.levels import SolverError

__all__ = ["DAQP_PRIMAL_TOL", "DEFAULT_QP_SOLVER", "available_qp_solvers", "solve_level"]

# DAQP's feasibility tolerance (default 1e-6): a bound may be exceeded by this much, and the
# levels below start from there; tight, so that the next levels' steps see the bound as held.
# A level's Hessian is singular (the directions its objective does not use weigh nothing):
# DAQP then adds a proximal term and iterates; run to convergence (its default stops ~1e-6
# short of the optimum), it returns an exact optimum of the singular QP.
DAQP_PRIMAL_TOL = 1e-10
_DAQP_SETTINGS: dict[str, Any] = {"primal_tol": DAQP_PRIMAL_TOL, "eta_prox": 1e-14}
_SOLVER_OPTIONS: dict[str, dict[str, Any]] = {
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 100_000},
}
# A level OSQP leaves unfinished is solved again from where it stopped, with more room: its
# ADMM needs ~4x its 10^5 iterations on some degenerate levels (many redundant bounds through
# the null-space basis, a rank-1 objective) and never converges on others, found by a test of
# random stacks.
_RETRY: dict[str, dict[str, Any]] = {"osqp": {"max_iter": 1_000_000}}
_FALLBACKS: dict[str, tuple[str, ...]] = {"daqp": ("osqp",)}
_REFINE = "daqp"  # the exact solver that refines an iterative one's answer


def available_qp_solvers() -> tuple[str, ...]:
    """QP solvers qpsolvers can use here (installed backends), sorted."""
    return tuple(sorted(qpsolvers.available_solvers))


def check_solver(solver: str) -> None:
    """Raise :class:`SolverError` naming the installed backends if ``solver`` is not one."""
    if solver not in qpsolvers.available_solvers:
        raise SolverError(
            f"QP solver {solver!r} is not installed; installed: {', '.join(available_qp_solvers())}"
        )


def solve_level(
    h: np.ndarray,
    f: np.ndarray,
    G: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    solver: str,
    what: str = "QP",
) -> tuple[np.ndarray, np.ndarray]:
    """y (k,) = argmin ½yᵀdiag(h)y + fᵀy s.t. lower ≤ G y ≤ upper, and the multipliers (p,) of
    the rows (DAQP's sign: > 0 at the upper bound, < 0 at the lower). ``lower``/``upper`` (p,)
    may hold ±inf. Raises :class:`SolverError` (naming ``what``) if no backend solves it."""
    tried = (solver, *(s for s in _FALLBACKS.get(solver, ("daqp",)) if s != solver))
    for backend in tried:
        if backend != "daqp" and backend not in qpsolvers.available_solvers:
            continue
        if backend == "daqp":
            found = _daqp(h, f, G, lower, upper)
        else:
            found = _qpsolvers(h, f, G, lower, upper, backend)
        if found is not None:
            return found
    others = ", ".join(s for s in available_qp_solvers() if s != solver) or "none"
    raise SolverError(
        f"{what}: QP solver {solver!r} found no solution ({h.size} variables, {lower.size} "
        f"bounded rows); other installed solvers: {others}"
    )


def _daqp(
    h: np.ndarray, f: np.ndarray, G: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """(y, multipliers) from DAQP, or None when it does not report an optimum."""
    y, _, exitflag, info = daqp.solve(np.diag(h), f, G, upper, lower, **_DAQP_SETTINGS)
    if exitflag < 1 or not np.all(np.isfinite(y)):
        return None
    return np.asarray(y, dtype=float), np.asarray(info["lam"], dtype=float)


def _qpsolvers(
    h: np.ndarray,
    f: np.ndarray,
    G: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    solver: str,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(y, multipliers in DAQP's sign convention) from a qpsolvers backend, or None."""
    up, dn = np.isfinite(upper), np.isfinite(lower)
    Gq = np.vstack([G[up], -G[dn]])  # (p', k) one-sided rows
    hq = np.concatenate([upper[up], -lower[dn]])
    P = np.diag(h)
    sparse = solver in qpsolvers.sparse_solvers and solver not in qpsolvers.dense_solvers
    problem = qpsolvers.Problem(
        sp.csc_matrix(P) if sparse else P,
        f,
        (sp.csc_matrix(Gq) if sparse else Gq) if Gq.size else None,
        hq if Gq.size else None,
    )
    sol = _solve(problem, solver, _SOLVER_OPTIONS.get(solver, {}))
    if not _found(sol) and solver in _RETRY:
        options = {**_SOLVER_OPTIONS.get(solver, {}), **_RETRY[solver]}
        start = sol.x if sol.x is not None and np.all(np.isfinite(sol.x)) else None
        sol = _solve(problem, solver, options, start)
    if not _found(sol):
        return None
    y = np.asarray(sol.x, dtype=float)
    if solver != _REFINE:
        exact = _daqp(h, f, G, lower, upper)
        if exact is not None and _objective(h, f, exact[0]) < _objective(h, f, y):
            return exact
    lam = np.zeros(G.shape[0])
    if sol.z is not None and Gq.size:
        z = np.asarray(sol.z, dtype=float)
        lam[up] += z[: int(up.sum())]
        lam[dn] -= z[int(up.sum()) :]
    return y, lam


def _objective(h: np.ndarray, f: np.ndarray, y: np.ndarray) -> float:
    """½ yᵀdiag(h)y + fᵀy, the level QP's objective."""
    return float(0.5 * (h * y) @ y + f @ y)


def _found(sol: qpsolvers.Solution) -> bool:
    return bool(sol.found and sol.x is not None and np.all(np.isfinite(sol.x)))


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C-level stdout: OSQP 1.x prints "Polishing not needed" even when not verbose."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _solve(
    problem: qpsolvers.Problem,
    solver: str,
    options: dict[str, Any],
    start: np.ndarray | None = None,
) -> qpsolvers.Solution:
    with (
        _quiet_stdout() if solver == "osqp" else contextlib.nullcontext(),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore", PendingDeprecationWarning)  # OSQP 1.1 on raise_error
        warnings.simplefilter("ignore", UserWarning)  # "maximum iterations reached": retried
        return qpsolvers.solve_problem(problem, solver=solver, initvals=start, **options)
