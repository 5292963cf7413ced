"""Preconditioning of the solver's variables.

Before each solve, with H the Gauss-Newton Hessian of the (scaled) objective at the initial
guess, z is replaced by y with ``z = R y`` and ``R' H R ~ I``. Quasi-Newton solvers start
their Hessian model at the identity, so this roughly halves the iterations; it changes
nothing else (the maps are affine and the constraints exact).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..nlp.evaluation import Evaluation
from ..nlp.problem import TrajectoryProblem

__all__ = ["preconditioner"]

Array = NDArray[np.float64]


def preconditioner(problem: TrajectoryProblem, ev: Evaluation, floor: float = 1e-4) -> Array:
    """(nz, nz) R with ``R' H R ~ I`` for H the objective's Gauss-Newton Hessian at ``ev``
    (scaled like the problem's objective); eigenvalues below ``floor`` times the largest are
    raised to it, so flat directions are not stretched without bound."""
    H = problem.gauss_newton(ev) / problem.objective_scale
    if H.size == 0 or not np.all(np.isfinite(H)):
        return np.eye(problem.nz)
    lam, V = np.linalg.eigh(0.5 * (H + H.T))
    top = float(lam[-1]) if len(lam) else 0.0
    if not top > 0:
        return np.eye(problem.nz)
    lam = np.maximum(lam, floor * top)
    return V / np.sqrt(lam)
