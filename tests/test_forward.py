"""The forward simulation gives no false verdicts: correct motions pass every check for links
of 1 cm to 1 m and durations of 0.5 s to 30 s (arms held up against gravity, where a plain PD
is unstable), model errors fail by orders of magnitude, and RK4 converges at fourth order
with an error estimate that matches the measured error."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from planner import (
    PlanarArm,
    PlannerOptions,
    PointToPointTask,
    Scenario,
    Trajectory,
    TrajectoryBasis,
    inverse_dynamics,
    parse_scenario,
    plan,
    tip_position,
)
from validate import DEFAULT_TOLERANCES, simulate, validate
from validate.forward import ACCURACY, ENERGY_ACCURACY, time_scales

LENGTHS = np.array([1.0, 0.8, 1.2, 0.9, 1.1, 0.7])
MASSES = np.array([1.0, 2.0, 1.0, 1.5, 0.5, 1.0])
TRACKING = DEFAULT_TOLERANCES["forward.tracking"]
FEEDBACK = DEFAULT_TOLERANCES["forward.feedback"]
ENERGY = DEFAULT_TOLERANCES["energy"]


def arm_of(scale: float, n: int, gravity: float = 9.81) -> PlanarArm:
    return PlanarArm(lengths=scale * LENGTHS[:n], masses=MASSES[:n], gravity=gravity)


def rest_to_rest(
    arm: PlanarArm, T: float, K: int, seed: int, samples: int = 101
) -> tuple[Scenario, Trajectory]:
    """A motion from rest to rest that starts with the first link above the horizontal
    (gravity pulls it away from the plan), with its exact torques: for the simulation, a
    correct plan. K = 6 is a quintic; K > 6 a B-spline whose interior control points wander
    around the straight joint motion."""
    rng = np.random.default_rng(seed)
    n = arm.n
    q0 = np.r_[rng.uniform(0.3, 2.8), rng.uniform(-1.0, 1.0, n - 1)]
    q1 = q0 + rng.uniform(-0.7, 0.7, n)
    C = q0 + (q1 - q0) * np.r_[0, 0, 0, np.linspace(0, 1, K - 4)[1:-1], 1, 1, 1][:, None]
    C[3:-3] += rng.normal(0.0, 0.3, (K - 6, n))
    basis = TrajectoryBasis("quintic" if K == 6 else "bspline", T, K)
    t = np.linspace(0.0, T, samples)
    q, qd, qdd = basis.evaluate(C, t)
    trajectory = Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tau=inverse_dynamics(arm, q, qd, qdd),
        tip=tip_position(arm, q),
        basis=basis.kind,
        duration=T,
        coefficients=C,
        objective="power",
        objective_value=0.0,
    )
    options = PlannerOptions(basis=basis.kind, control_points=K, samples=samples)
    task = PointToPointTask(q_start=q0, q_goal=q1)
    return Scenario(f"motion{seed}", T, arm, task, options), trajectory


# Every link scale with every duration; the number of links and the basis vary along the
# grid so that each n from 2 to 6 and both bases meet short and long links.
GRID = [
    (scale, T, 2 + k % 5, 6 if k % 2 == 0 else 10)
    for k, (scale, T) in enumerate(
        (s, T) for s in (0.01, 0.03, 0.1, 0.3, 1.0) for T in (0.5, 2.0, 10.0, 30.0)
    )
]


@pytest.mark.parametrize(("scale", "T", "n", "K"), GRID)
def test_correct_motions_pass_every_check(scale, T, n, K):
    scenario, trajectory = rest_to_rest(arm_of(scale, n), T, K, seed=n + K)
    report = validate(scenario, trajectory)
    assert report.passed, [c.describe() for c in report.failed]
    sim = report.simulation
    tracking = report.check("forward.tracking").measured
    # Three orders of magnitude inside the tolerance; the deviation is the integration error,
    # as estimated from the run with twice the step.
    assert tracking <= 1e-3 * TRACKING
    assert sim.integration_error <= ACCURACY
    assert tracking <= 1.5 * sim.integration_error + 1e-13
    assert report.check("forward.feedback").measured <= 1e-3 * FEEDBACK
    assert sim.energy_error <= ENERGY_ACCURACY
    assert report.check("energy").measured <= 0.2 * ENERGY


@pytest.mark.parametrize("scale", [0.01, 0.1, 1.0])
def test_correct_motions_pass_without_gravity(scale):
    scenario, trajectory = rest_to_rest(arm_of(scale, 4, gravity=0.0), 2.0, 10, seed=3)
    report = validate(scenario, trajectory)
    assert report.passed, [c.describe() for c in report.failed]
    assert report.check("forward.tracking").measured <= 1e-3 * TRACKING


def test_the_paper_arm_past_a_triangle_passes():
    """The paper's arm, held up near the vertical at the end of a 10 s motion past a
    triangle: a plain PD at 2 sqrt(g / l) was unstable there (tracking 1.1e-4 rad)."""
    text = """
        name = "triangle"
        duration = 10.0
        [arm]
        lengths = [0.01, 0.01, 0.01]
        masses = [1.0, 2.0, 1.0]
        link_radius = 0.0005
        [task]
        type = "point_to_point"
        q_start = [1.708, 0.574, -0.617]
        goal = [0.0037, 0.0246]
        [[obstacles]]
        name = "triangle"
        vertices = [[0.0026, 0.0289], [0.0012, 0.0339], [-0.0024, 0.0302]]
    """
    scenario = parse_scenario(text, name="triangle")
    result = plan(scenario)
    assert result.success, result.message
    report = validate(scenario, result.trajectory)
    assert report.passed, [c.describe() for c in report.failed]
    assert report.check("forward.tracking").measured <= 1e-3 * TRACKING
    assert report.check("contacts").measured == 0


def test_samples_need_not_divide_the_steps():
    """61 samples: every sample time is a step boundary, the state is compared there."""
    scenario, trajectory = rest_to_rest(arm_of(0.01, 3), 10.0, 6, seed=1, samples=61)
    sim = simulate(scenario.arm, trajectory, 4000)
    assert np.abs(sim.q - trajectory.q).max() <= 1e-3 * TRACKING


def test_the_arm_rate_is_measured_not_guessed():
    """An arm held up has gravity modes faster than its shortest link's pendulum rate: the
    loop follows the measured rate."""
    arm = arm_of(0.01, 6)
    _, trajectory = rest_to_rest(arm, 10.0, 6, seed=0)
    scales = time_scales(arm, trajectory)
    pendulum = np.sqrt(arm.gravity / arm.lengths.min())
    assert scales.arm > 2.5 * pendulum
    assert scales.loop == scales.arm


def _plant(arm: PlanarArm, masses: np.ndarray) -> PlanarArm:
    return dataclasses.replace(arm, masses=masses, inertias=None)


@pytest.mark.parametrize(("scale", "T", "n"), [(0.01, 10.0, 3), (1.0, 0.5, 5), (0.1, 30.0, 2)])
def test_model_errors_fail_by_orders_of_magnitude(scale, T, n):
    """MuJoCo simulating a different arm than the one planned: all masses (and the rods'
    inertias with them) 0.1% lighter, so the feed-forward is 0.1% too large; or link 2 10%
    heavier. The deviation is the model error, not integration error (whose estimate stays
    within its target)."""
    arm = arm_of(scale, n)
    _, trajectory = rest_to_rest(arm, T, 6, seed=n)
    lighter = _plant(arm, arm.masses / 1.001)
    heavier = _plant(arm, arm.masses * np.r_[1.0, 1.1, np.ones(n - 2)])
    # Measured over the grid: the feedback share is the torque error (10x its tolerance for
    # 0.1%, 100x to 1200x for link 2); the deviation is 12x to 1100x the tolerance for 0.1%
    # (least for short motions of long links, where the four-period loop outruns the arm),
    # 1200x to 1e5x for link 2.
    for plant, tracking, feedback in ((lighter, 5, 5), (heavier, 500, 30)):
        sim = simulate(arm, trajectory, plant=plant)
        assert np.abs(sim.q - trajectory.q).max() >= tracking * TRACKING
        assert sim.feedback_fraction >= feedback * FEEDBACK
        assert sim.integration_error <= ACCURACY


@pytest.mark.parametrize(("scale", "T", "n", "K"), [(0.01, 2.0, 3, 6), (1.0, 0.5, 6, 10)])
def test_rk4_error_falls_at_fourth_order(scale, T, n, K):
    arm = arm_of(scale, n)
    _, trajectory = rest_to_rest(arm, T, K, seed=2)
    errors = []
    for steps in (1000, 2000, 4000):
        sim = simulate(arm, trajectory, steps)
        errors.append(np.abs(sim.q - trajectory.q).max())
        # The estimate from the run with twice the step is the measured error.
        assert errors[-1] == pytest.approx(sim.integration_error, rel=0.2)
    for coarse, fine in itertools.pairwise(errors):
        assert 12 < coarse / fine < 20  # 16 for a fourth-order method
