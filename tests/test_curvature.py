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

from planner.nlp import constraints as constraint_modules
from planner.nlp.constraints.base import Constraint
from planner.nlp.constraints.clearance import Clearance
from planner.nlp.constraints.corridor import SegmentCorridor, SegmentHeading
from planner.nlp.curvature import APPROXIMATE, COVERED, lagrangian_hessian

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


def block_parts(prob, z, block, rng):
    """(sigma, lam_eq, lam_in) with random multipliers on ``block``'s rows only."""
    ne, ni = len(prob.equalities(z)[0]), len(prob.inequalities(z)[0])
    lam_eq, lam_in = np.zeros(ne), np.zeros(ni)
    k = 0
    for c in prob.constraints:
        if c.kind != block.kind or c.linear:
            continue
        r = len(c.rows.node)
        if c is block:
            (lam_eq if c.kind == "eq" else lam_in)[k : k + r] = rng.normal(size=r)
        k += r
    return 0.0, lam_eq, lam_in


@pytest.mark.parametrize("n", [2, 3, 5])
def test_segment_corridor_and_heading_curvature_in_every_regime(n):
    """A polyline's segment-assigned rows (:mod:`planner.nlp.constraints.corridor`), each
    block alone, at a point where the nodes' feet fall inside their segments, before a
    segment's start and past its end (clipped: the foot is the end point), and at the
    corner node (the foot is the corner): the Hessian against central differences of the
    block's exact Jacobian, weighted by the multipliers."""
    rng = np.random.default_rng(zlib.crc32(repr(("segment", n)).encode()))
    prob, z = problem_for(n, "bspline", "power", "polyline", rng)
    corridor = next(c for c in prob.constraints if isinstance(c, SegmentCorridor))
    heading = next(c for c in prob.constraints if isinstance(c, SegmentHeading))
    ev = prob.evaluate(z)
    d = corridor.b - corridor.a
    dd = np.sum(d * d, axis=1)
    u = np.sum((ev.tip - corridor.a) * d, axis=1) / np.where(dd > 0, dd, 1.0)
    free = ~corridor.is_corner
    free[0] = False  # the start is held by q_start (no free variable moves it)
    assert corridor.is_corner.any()
    assert np.any(free & (u > 0) & (u < 1)), u
    assert np.any(free & ((u < 0) | (u > 1))), u
    # Clear of the kinks at u = 0 and 1, where the squared distance is only C1.
    assert np.min(np.abs(np.r_[u[free], u[free] - 1.0])) > 1e-3, u
    hessian = lagrangian_hessian(prob, "exact")
    for block in (corridor, heading):
        sigma, lam_eq, lam_in = block_parts(prob, z, block, rng)
        analytic = hessian(z, sigma, lam_eq, lam_in)
        np.testing.assert_array_equal(analytic, analytic.T)
        assert np.abs(analytic).max() > 0
        numeric = central_jacobian(lagrangian_gradient(prob, sigma, lam_eq, lam_in), z, H)
        assert_close(analytic, numeric, block.name)


def test_every_nonlinear_constraint_is_covered_or_documented():
    """Each nonlinear constraint class of :mod:`planner.nlp.constraints` has its curvature
    in the Lagrangian Hessian or is named as left out (linearised)."""
    import importlib
    import inspect
    import pkgutil

    classes = set()
    for info in pkgutil.iter_modules(constraint_modules.__path__):
        module = importlib.import_module(f"{constraint_modules.__name__}.{info.name}")
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, Constraint) and not inspect.isabstract(cls) and not cls.linear:
                classes.add(cls)
    assert classes == set(COVERED) | set(APPROXIMATE)
    assert set(APPROXIMATE) == {Clearance}
