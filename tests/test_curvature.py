"""The Lagrangian Hessian (:mod:`planner.nlp.curvature`) against central differences of the
Lagrangian's exact gradient, in the solver's variables z, for the tasks and arms of
:mod:`test_gradients` (fixed seeds that keep clear of the corridor's corners and ends, where
the squared distance is only C1).

Step H = 1e-6 of the gradient: truncation ~ H^2 |L''''|, round-off ~ 1e-16 |grad L| / H;
the tolerance is that of the gradient checks, REL = 1e-6 of max(1, a row's largest entry)
(measured: at most 6e-7, for the energy objective and the corridor, whose curvature is
sharpest; 3e-8 elsewhere).
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from support import central_jacobian
from test_gradients import CASES, assert_close, problem_for

from planner.nlp.curvature import lagrangian_hessian

H = 1e-6


def lagrangian_gradient(prob, sigma, lam_eq, lam_in):
    def grad(z):
        return (
            sigma * prob.objective(z)[1]
            + prob.equalities(z)[1].T @ lam_eq
            + prob.inequalities(z)[1].T @ lam_in
        )

    return grad


def parts(prob, z, rng):
    """(label, sigma, lam_eq, lam_in): the objective alone, then each nonlinear block alone
    with random multipliers, so a wrong block cannot hide behind a right one."""
    ne, ni = len(prob.equalities(z)[0]), len(prob.inequalities(z)[0])
    out = [("objective", 1.0, np.zeros(ne), np.zeros(ni))]
    for kind, size in (("eq", ne), ("ineq", ni)):
        k = 0
        for c in prob.constraints:
            if c.kind != kind or c.linear:
                continue
            r = len(c.rows.node)
            lam = np.zeros(size)
            lam[k : k + r] = rng.normal(size=r)
            k += r
            zero = np.zeros(ne if kind == "ineq" else ni)
            out.append((c.name, 0.0, *((lam, zero) if kind == "eq" else (zero, lam))))
    return out


@pytest.mark.parametrize(("n", "basis", "objective", "task"), CASES)
def test_exact_lagrangian_hessian_matches_central_differences(n, basis, objective, task):
    rng = np.random.default_rng(zlib.crc32(repr((n, basis, objective, task)).encode()))
    prob, z = problem_for(n, basis, objective, task, rng)
    prob.objective_scale = 2.5
    hessian = lagrangian_hessian(prob, "exact")
    for label, sigma, lam_eq, lam_in in parts(prob, z, rng):
        analytic = hessian(z, sigma, lam_eq, lam_in)
        np.testing.assert_array_equal(analytic, analytic.T)
        numeric = central_jacobian(lagrangian_gradient(prob, sigma, lam_eq, lam_in), z, H)
        assert_close(analytic, numeric, label)


def test_gauss_newton_differs_only_in_the_objective():
    rng = np.random.default_rng(11)
    prob, z = problem_for(4, "bspline", "power", "arc", rng)
    exact, gn = lagrangian_hessian(prob, "exact"), lagrangian_hessian(prob, "gauss-newton")
    for label, sigma, lam_eq, lam_in in parts(prob, z, rng):
        a, b = exact(z, sigma, lam_eq, lam_in), gn(z, sigma, lam_eq, lam_in)
        if label == "objective":
            np.testing.assert_allclose(b, prob.gauss_newton(prob.evaluate(z)), rtol=1e-12)
            assert np.linalg.eigvalsh(b).min() >= -1e-9 * np.abs(b).max()
            assert not np.allclose(a, b)
        else:
            np.testing.assert_array_equal(a, b)


def test_unknown_objective_mode_is_refused():
    prob, _ = problem_for(3, "quintic", "power", "tip", np.random.default_rng(0))
    with pytest.raises(ValueError, match="gauss-newton"):
        lagrangian_hessian(prob, "newton")
