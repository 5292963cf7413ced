"""Analytic dynamics: physics identities over random arms and states (hypothesis), and the
exact derivatives against central differences.

Tolerances. Central differences of step H = 1e-6 carry truncation error ~ H^2 |f'''| / 6
(~1e-12 of the torque scale here) and round-off ~ 2e-16 |f| / H (~2e-10 of it), so
FD_REL = 1e-8 of the scale leaves a margin of about 50. Identities that need no differences
hold to round-off: EXACT_REL = 1e-12 of the scale.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from support import arms_and_states, directional_difference, random_arm

from planner import (
    christoffel,
    coriolis_centrifugal,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_derivatives,
    kinetic_energy,
    mass_matrix,
    potential_energy,
    velocity_pairs,
)

H = 1e-6
FD_REL = 1e-8
EXACT_REL = 1e-12


def scale(*arrays) -> float:
    return max(1.0, *(float(np.abs(a).max()) for a in arrays))


def central(f, x, dx):
    return directional_difference(f, x, dx, H)


def unit(n, a):
    e = np.zeros(n)
    e[a] = 1.0
    return e


@given(arms_and_states(1, 8, N=6))
def test_mass_matrix_symmetric_positive_definite(case):
    arm, q, _, _ = case
    M = mass_matrix(arm, q)
    np.testing.assert_allclose(M, np.swapaxes(M, -1, -2), rtol=0, atol=EXACT_REL * scale(M))
    assert np.all(np.linalg.eigvalsh(M) > 0)


@given(arms_and_states(1, 8, N=6))
def test_eq4_decomposition_reproduces_inverse_dynamics(case):
    """tau = M qdd + C qd^2 + H [qd_a qd_b]_{a<b} + G, the paper's eq. 4."""
    arm, q, qd, qdd = case
    tau = inverse_dynamics(arm, q, qd, qdd)
    C, Hm = coriolis_centrifugal(arm, q)
    rebuilt = (
        np.einsum("...ij,...j->...i", mass_matrix(arm, q), qdd)
        + np.einsum("...ij,...j->...i", C, qd**2)
        + np.einsum("...ij,...j->...i", Hm, velocity_pairs(qd))
        + gravity_torque(arm, q)
    )
    np.testing.assert_allclose(rebuilt, tau, rtol=0, atol=EXACT_REL * scale(tau))
    assert Hm.shape[-1] == arm.n * (arm.n - 1) // 2


@given(arms_and_states(1, 7, N=3))
def test_christoffel_symbols_from_mass_matrix_derivatives(case):
    """Gamma_iab = 1/2 (dM_ia/dq_b + dM_ib/dq_a - dM_ab/dq_i), and C, H come from them."""
    arm, q, _, _ = case
    n = arm.n
    dM = np.stack(
        [central(lambda x: mass_matrix(arm, x), q, unit(n, k)) for k in range(n)], axis=-1
    )  # (..., i, j, k) = dM_ij / dq_k
    expected = 0.5 * (dM + np.swapaxes(dM, -1, -2) - np.moveaxis(dM, -1, -3))
    G = christoffel(arm, q)
    np.testing.assert_allclose(G, expected, rtol=0, atol=FD_REL * scale(mass_matrix(arm, q)))
    C, Hm = coriolis_centrifugal(arm, q)
    a, b = np.triu_indices(n, k=1)
    np.testing.assert_array_equal(C, np.diagonal(G, axis1=-2, axis2=-1))
    np.testing.assert_array_equal(Hm, 2 * G[..., :, a, b])


@given(arms_and_states(1, 7, N=4))
def test_mdot_minus_2n_is_skew_symmetric(case):
    """With N_ij = sum_k Gamma_ijk qd_k, dM/dt - 2N is skew-symmetric."""
    arm, q, qd, _ = case
    Mdot = central(lambda x: mass_matrix(arm, x), q, qd)
    N = np.einsum("...ijk,...k->...ij", christoffel(arm, q), qd)
    S = Mdot - 2 * N
    np.testing.assert_allclose(
        S, -np.swapaxes(S, -1, -2), rtol=0, atol=FD_REL * scale(mass_matrix(arm, q)) * scale(qd)
    )


@given(arms_and_states(1, 8, N=4))
def test_gravity_torque_is_gradient_of_potential(case):
    arm, q, _, _ = case
    G = gravity_torque(arm, q)
    fd = np.stack(
        [central(lambda x: potential_energy(arm, x), q, unit(arm.n, a)) for a in range(arm.n)],
        axis=-1,
    )
    np.testing.assert_allclose(G, fd, rtol=0, atol=FD_REL * scale(G))
    np.testing.assert_allclose(
        inverse_dynamics(arm, q, 0 * q, 0 * q), G, rtol=0, atol=EXACT_REL * scale(G)
    )


@given(arms_and_states(1, 8, N=1))
def test_power_balance_along_smooth_trajectory(case):
    """E(T) - E(0) = integral of qd . tau dt along q(t) = q0 + sum_k a_k sin(w_k t + p_k).

    Composite Simpson on 4001 points over 1 s: error ~ h^4/180 max|f''''| with w <= 3 rad/s,
    below 1e-14 of the scale; tolerance 1e-9 of the integral of |qd . tau|.
    """
    arm, q0, _, _ = case
    rng = np.random.default_rng(int(abs(q0[0, 0]) * 1e6))
    n = arm.n
    amp, w, ph = rng.uniform(-1, 1, (3, n)), rng.uniform(0.5, 3, (3, n)), rng.uniform(0, 6, (3, n))
    t = np.linspace(0.0, 1.0, 4001)[:, None, None]
    arg = w * t + ph
    q = q0[0] + np.sum(amp * np.sin(arg), axis=1)
    qd = np.sum(amp * w * np.cos(arg), axis=1)
    qdd = -np.sum(amp * w**2 * np.sin(arg), axis=1)
    p = np.sum(qd * inverse_dynamics(arm, q, qd, qdd), axis=-1)
    h = 1.0 / 4000
    work = h / 3 * (p[0] + p[-1] + 4 * p[1:-1:2].sum() + 2 * p[2:-1:2].sum())
    E = kinetic_energy(arm, q, qd) + potential_energy(arm, q)
    assert abs((E[-1] - E[0]) - work) <= 1e-9 * max(1.0, h * np.abs(p).sum())


@given(arms_and_states(1, 8, N=5))
def test_derivatives_match_central_differences(case):
    arm, q, qd, qdd = case
    d = inverse_dynamics_derivatives(arm, q, qd, qdd)
    np.testing.assert_allclose(
        d.tau, inverse_dynamics(arm, q, qd, qdd), rtol=0, atol=EXACT_REL * scale(d.tau)
    )
    np.testing.assert_allclose(d.mass, mass_matrix(arm, q), rtol=0, atol=EXACT_REL * scale(d.mass))
    tol = FD_REL * scale(d.tau, d.dtau_dq, d.dtau_dqd)
    for a in range(arm.n):
        e = unit(arm.n, a)
        np.testing.assert_allclose(
            d.dtau_dq[..., a],
            central(lambda x: inverse_dynamics(arm, x, qd, qdd), q, e),
            rtol=0,
            atol=tol,
        )
        np.testing.assert_allclose(
            d.dtau_dqd[..., a],
            central(lambda x: inverse_dynamics(arm, q, x, qdd), qd, e),
            rtol=0,
            atol=tol,
        )
        np.testing.assert_allclose(
            d.mass[..., a],
            central(lambda x: inverse_dynamics(arm, q, qd, x), qdd, e),
            rtol=0,
            atol=tol,
        )


def test_single_link_closed_form():
    """One link: tau = (I + m r^2) qdd + m g r cos(q); its kinetic energy 1/2 (I + m r^2) qd^2."""
    rng = np.random.default_rng(3)
    arm = random_arm(rng, 1)
    q, qd, qdd = rng.normal(size=(3, 50, 1))
    m, r, inertia = arm.masses[0], arm.com_distances[0], arm.inertias[0]
    J = inertia + m * r**2
    expected = J * qdd + m * arm.gravity * r * np.cos(q)
    np.testing.assert_allclose(inverse_dynamics(arm, q, qd, qdd), expected, rtol=1e-14, atol=0)
    np.testing.assert_allclose(kinetic_energy(arm, q, qd), 0.5 * J * qd[:, 0] ** 2, rtol=1e-14)


def test_nan_propagates():
    arm = random_arm(np.random.default_rng(4), 3)
    q = np.array([[0.1, np.nan, 0.3]])
    assert np.isnan(inverse_dynamics(arm, q, 0 * q, 0 * q)).all()
