"""Stack-of-tasks solvers: recursive null-space projection (eq. (1)) and a hierarchy of QPs.

Both take levels ``[(J_i (m_i, n), v_i (m_i,)), ...]``, highest priority first, and return the
joint velocity q̇ (n,) (DESIGN §5.2).
"""

from runtime.solvers.hqp import DEFAULT_QP_SOLVER, available_qp_solvers, hqp_solve
from runtime.solvers.levels import Level, SolverError
from runtime.solvers.nullspace import NullspaceSolution, nullspace_decompose, nullspace_solve

__all__ = [
    "DEFAULT_QP_SOLVER",
    "Level",
    "NullspaceSolution",
    "SolverError",
    "available_qp_solvers",
    "hqp_solve",
    "nullspace_decompose",
    "nullspace_solve",
]
