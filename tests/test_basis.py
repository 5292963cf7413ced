"""Trajectory bases: Bernstein form of the quintic, exact derivatives, monomial conversion,
B-spline properties, and the convex-hull velocity bound."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from planner import TrajectoryBasis

H = 1e-6  # central-difference step [s]


@pytest.fixture(params=[("quintic", 6), ("bspline", 6), ("bspline", 8), ("bspline", 13)])
def basis(request):
    kind, K = request.param
    return TrajectoryBasis(kind, 2.5, K)


def test_quintic_is_bernstein():
    b = TrajectoryBasis.quintic(3.0)
    t = np.linspace(0, 3.0, 31)
    s = t / 3.0
    expected = np.stack([comb(5, k) * s**k * (1 - s) ** (5 - k) for k in range(6)], axis=1)
    np.testing.assert_allclose(b.matrices(t).B0, expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("T", [0.5, 3.0, 30.0])
@pytest.mark.parametrize("K", [6, 7, 8, 13, 16, 25, 40])
def test_matrices_equal_scipys_bspline_bit_for_bit(K, T):
    """armplan's evaluation against SciPy's BSpline of the same clamped knots and its first
    two derivatives, at 1001 evenly spaced times, both ends and 200 random ones: equal to
    the last bit (the same arithmetic), so plans do not depend on which one ran."""
    from scipy.interpolate import BSpline

    basis = TrajectoryBasis("quintic" if K == 6 else "bspline", T, K)
    rng = np.random.default_rng(K)
    t = np.r_[np.linspace(0, T, 1001), rng.uniform(0, T, 200)]
    spline = BSpline(basis.knots, np.eye(K), 5, extrapolate=True)
    s = t / T
    expected = (spline(s), spline.derivative(1)(s) / T, spline.derivative(2)(s) / T**2)
    for got, want in zip(basis.matrices(t), expected, strict=True):
        assert got.tobytes() == want.tobytes()


def test_derivative_matrices_match_central_differences(basis):
    T = basis.duration
    t = np.linspace(2 * H, T - 2 * H, 41)
    B = basis.matrices(t)
    B0p, B0m = basis.matrices(t + H).B0, basis.matrices(t - H).B0
    B1p, B1m = basis.matrices(t + H).B1, basis.matrices(t - H).B1
    # Truncation ~ H^2 |B'''| / 6 with |B'''| <= ~1e3 / T^3 here; round-off ~ 1e-16 / H.
    np.testing.assert_allclose(B.B1, (B0p - B0m) / (2 * H), rtol=0, atol=1e-8)
    np.testing.assert_allclose(B.B2, (B1p - B1m) / (2 * H), rtol=0, atol=1e-6)


def test_partition_of_unity_and_clamped_ends(basis):
    t = np.linspace(0, basis.duration, 57)
    B = basis.matrices(t)
    np.testing.assert_allclose(B.B0.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(B.B1.sum(axis=1), 0.0, rtol=0, atol=1e-12)
    assert B.B0[0, 0] == pytest.approx(1.0, abs=1e-15)
    assert B.B0[-1, -1] == pytest.approx(1.0, abs=1e-15)


def test_fit_reproduces_any_quintic(basis):
    rng = np.random.default_rng(0)
    T = basis.duration
    poly = rng.normal(size=(6, 2))
    t = np.linspace(0, T, 40)
    q = np.stack([np.polyval(poly[:, j], t) for j in range(2)], axis=1)
    C = basis.fit(t, q)
    tt = np.linspace(0, T, 333)
    qq, qd, _ = basis.evaluate(C, tt)
    exact = np.stack([np.polyval(poly[:, j], tt) for j in range(2)], axis=1)
    exact_d = np.stack([np.polyval(np.polyder(poly[:, j]), tt) for j in range(2)], axis=1)
    np.testing.assert_allclose(qq, exact, rtol=0, atol=1e-9 * np.abs(exact).max())
    np.testing.assert_allclose(qd, exact_d, rtol=0, atol=1e-8 * np.abs(exact_d).max())


def test_monomial_coefficients_are_the_papers_eq5():
    b = TrajectoryBasis.quintic(4.0)
    rng = np.random.default_rng(1)
    C = rng.normal(size=(6, 3))
    mono = b.monomial_coefficients(C)  # (a, b, c, d, e, f) per joint, t in seconds
    t = np.linspace(0, 4.0, 50)
    q, _, _ = b.evaluate(C, t)
    for j in range(3):
        np.testing.assert_allclose(np.polyval(mono[:, j], t), q[:, j], rtol=0, atol=1e-12)
    with pytest.raises(ValueError):
        TrajectoryBasis.bspline(4.0, 8).monomial_coefficients(np.zeros((8, 3)))


def test_velocity_control_points_bound_the_speed(basis):
    rng = np.random.default_rng(2)
    C = rng.normal(size=(basis.K, 3))
    V = basis.velocity_control_points(C)
    _, qd, _ = basis.evaluate(C, np.linspace(0, basis.duration, 4001))
    assert np.all(np.abs(qd).max(axis=0) <= np.abs(V).max(axis=0) * (1 + 1e-12))
    np.testing.assert_allclose(qd[[0, -1]], V[[0, -1]], rtol=1e-12, atol=1e-12)


def test_bad_arguments():
    with pytest.raises(ValueError, match="at least 6"):
        TrajectoryBasis.bspline(1.0, 5)
    with pytest.raises(ValueError, match="exactly 6"):
        TrajectoryBasis("quintic", 1.0, 7)
    with pytest.raises(ValueError, match="times must lie"):
        TrajectoryBasis.quintic(1.0).matrices([1.5])
