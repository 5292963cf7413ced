"""PlanarArm and JointLimits: validation at construction, immutability, derived values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import ArmError, ArmplanError, JointLimits, PlanarArm, paper_arm

GOOD = dict(lengths=[0.4, 0.3, 0.2], masses=[1.0, 2.0, 1.0])


def make(**kw) -> PlanarArm:
    return PlanarArm(**{**GOOD, **kw})


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (dict(lengths=[0.4, math.nan, 0.2]), "arm.lengths[1] must be a finite number, got nan"),
        (dict(lengths=[0.4, math.inf, 0.2]), "arm.lengths[1] must be finite, got inf"),
        (dict(lengths=[0.4, 0.0, 0.2]), "arm.lengths[1] must be > 0, got 0.0"),
        (dict(lengths=[]), "arm.lengths must have at least one entry"),
        (dict(masses=[1.0, -1.0, 1.0]), "arm.masses[1] must be > 0, got -1.0"),
        (dict(masses=[1.0, 0.0, 1.0]), "arm.masses[1] must be > 0, got 0.0"),
        (dict(masses=[1.0, 2.0]), "arm.masses must have 3 entries (one per joint), got 2"),
        (dict(masses=[1.0, -math.inf, 1.0]), "arm.masses[1] must be finite, got -inf"),
        (dict(com_fractions=[0.5, 1.5, 0.5]), "arm.com_fractions[1] must be in [0, 1], got 1.5"),
        (dict(com_fractions=[0.5, -0.1, 0.5]), "arm.com_fractions[1] must be in [0, 1]"),
        (dict(com_fractions=[0.5, 0.5]), "arm.com_fractions must have 3 entries"),
        (dict(inertias=[0.1, -0.01, 0.1]), "arm.inertias[1] must be >= 0, got -0.01"),
        (dict(inertias=[0.1, math.nan, 0.1]), "arm.inertias[1] must be a finite number, got nan"),
        (dict(link_radius=-0.01), "arm.link_radius must be >= 0, got -0.01"),
        (dict(link_radius=math.nan), "arm.link_radius must be a finite number, got nan"),
        (dict(gravity=math.inf), "arm.gravity must be finite, got inf"),
        (dict(gravity=-9.81), "arm.gravity must be >= 0"),
        (dict(base=[0.0]), "arm.base must have 2 entries"),
        (dict(lengths="abc"), "arm.lengths must be a list of numbers, got str"),
        (dict(masses=[1.0, "2", 1.0]), "arm.masses[1] must be a number, got str '2'"),
        (dict(masses=[1.0, True, 1.0]), "arm.masses[1] must be a number, got bool"),
        (dict(limits=JointLimits(qd_max=[1.0, 1.0])), "arm.limits.qd_max must have 3 entries"),
    ],
)
def test_bad_parameters_name_the_field(kw, message):
    with pytest.raises(ArmError) as info:
        make(**kw)
    assert message in str(info.value)
    assert isinstance(info.value, ArmplanError) and isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (
            dict(q_min=[0.0, 1.0, 0.0], q_max=[1.0, 0.5, 1.0]),
            "arm.limits.q_min[1] must be < arm.limits.q_max[1], got 1.0 and 0.5",
        ),
        (dict(q_min=[0.0, 0.0, 0.0], q_max=[1.0, 0.0, 1.0]), "arm.limits.q_min[1] must be <"),
        (dict(qd_max=[1.0, 0.0, 1.0]), "arm.limits.qd_max[1] must be > 0, got 0.0"),
        (dict(qdd_max=[1.0, -3.0, 1.0]), "arm.limits.qdd_max[1] must be > 0, got -3.0"),
        (
            dict(tau_max=[1.0, math.nan, 1.0]),
            "arm.limits.tau_max[1] must be a finite number, got nan",
        ),
        (dict(q_min=[0.0, 0.0], q_max=[1.0, 1.0, 1.0]), "must have the same length"),
    ],
)
def test_bad_limits_name_the_field(kw, message):
    with pytest.raises(ArmError, match=message.replace("[", r"\[").replace("]", r"\]")):
        JointLimits(**kw)


def test_infinite_limits_mean_unbounded():
    lim = JointLimits(q_min=[-math.inf, -1, -1], q_max=[math.inf, 1, 1], tau_max=[math.inf] * 3)
    arm = make(limits=lim)
    assert arm.limits.q_max[0] == math.inf


def test_defaults_and_derived_values():
    arm = make()
    assert arm.n == 3
    np.testing.assert_array_equal(arm.com_fractions, [0.5, 0.5, 0.5])
    np.testing.assert_allclose(
        arm.inertias,
        np.array([1.0, 2.0, 1.0]) * np.array([0.4, 0.3, 0.2]) ** 2 / 12,
        rtol=0,
        atol=0,
    )
    np.testing.assert_array_equal(arm.base, [0.0, 0.0])
    assert arm.reach == pytest.approx(0.9, abs=1e-15)
    assert arm.inner_reach == 0.0
    assert PlanarArm([1.0, 0.2], [1.0, 1.0]).inner_reach == pytest.approx(0.8)
    # w_k = m_k r_k + l_k * (mass outboard of k); W_jk = l_j w_k for j < k.
    np.testing.assert_allclose(
        arm.gravity_weights, [1 * 0.2 + 0.4 * 3, 2 * 0.15 + 0.3 * 1, 1 * 0.1], rtol=1e-15
    )
    W = arm.coupling
    np.testing.assert_allclose(W, W.T, rtol=0, atol=0)
    assert W[0, 2] == pytest.approx(0.4 * 0.1, rel=1e-15)
    assert W[1, 1] == pytest.approx(2 * 0.15**2 + 0.3**2 * 1, rel=1e-15)


def test_arrays_are_read_only_and_copied():
    lengths = np.array([0.4, 0.3, 0.2])
    arm = make(lengths=lengths)
    lengths[0] = 99.0
    assert arm.lengths[0] == 0.4
    with pytest.raises(ValueError):
        arm.lengths[0] = 1.0
    with pytest.raises(AttributeError):
        arm.gravity = 1.0  # type: ignore[misc]


def test_equality_compares_values():
    assert make() == make()
    assert make() != make(gravity=1.0)
    assert make(limits=JointLimits(qdd_max=[3, 3, 3])) == make(
        limits=JointLimits(qdd_max=[3.0, 3.0, 3.0])
    )


def test_paper_arm():
    arm = paper_arm()
    np.testing.assert_array_equal(arm.masses, [1.0, 2.0, 1.0])
    np.testing.assert_array_equal(arm.lengths, [0.01, 0.01, 0.01])
    np.testing.assert_array_equal(arm.inertias, arm.masses * 0.01**2 / 12)
