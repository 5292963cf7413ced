"""Every committed scenario without obstacles plans successfully, and its plan is re-checked
here from scratch, on a grid 10x denser than the samples, with code that shares nothing with
the planner's constraint machinery: the quintic through its paper coefficients (np.polyval)
or the B-spline through scipy, the tip by explicit sums of link vectors, path distances by
shapely, torques by MuJoCo's mj_inverse.

Tolerances: tip goal within 1e-8 of the reach (the feasibility tolerance); boundary states to
1e-9; path deviation within path_tolerance (+1e-12 m); limits exceeded by at most 1e-8 of the
bound (torques: plus 1e-9 N m for the MuJoCo round-off).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from scipy.interpolate import BSpline
from support import ROOT

from planner import ArcPath, PathTask, PointToPointTask, load_scenario, load_trajectory, plan
from validate import mujoco_inverse_dynamics

SCENARIOS = sorted(
    p
    for p in (ROOT / "scenarios").glob("*.toml")
    if "obstacles" not in p.read_text() and "avoidance" not in p.stem
)


def motion(traj, t):
    """q, qd, qdd at t from the trajectory's coefficients, without the planner's basis code."""
    if traj.basis == "quintic":
        mono = traj.monomial_coefficients()
        cols = [
            (
                np.polyval(mono[:, j], t),
                np.polyval(np.polyder(mono[:, j]), t),
                np.polyval(np.polyder(mono[:, j], 2), t),
            )
            for j in range(traj.n)
        ]
        return tuple(np.stack([c[k] for c in cols], axis=1) for k in range(3))
    K, p, T = len(traj.coefficients), 5, traj.duration
    knots = np.r_[np.zeros(p + 1), np.linspace(0, 1, K - p + 1)[1:-1], np.ones(p + 1)] * T
    spl = BSpline(knots, traj.coefficients, p)
    return spl(t), spl.derivative(1)(t), spl.derivative(2)(t)


def tip_of(arm, q):
    phi = np.cumsum(q, axis=1)
    return arm.base + np.stack([np.cos(phi) @ arm.lengths, np.sin(phi) @ arm.lengths], axis=1)


def path_distance(path, pts):
    if isinstance(path, ArcPath):
        ang = np.linspace(path.start_angle, path.end_angle, 20001)
        line = shapely.LineString(
            np.c_[
                path.center[0] + path.radius * np.cos(ang),
                path.center[1] + path.radius * np.sin(ang),
            ]
        )
        # A 20001-point chord approximation is within R (dtheta)^2 / 8 of the arc.
        slack = path.radius * ((path.end_angle - path.start_angle) / 20000) ** 2 / 8
    else:
        line, slack = shapely.LineString(path.points), 0.0
    return shapely.distance(shapely.points(pts), line), slack


@pytest.fixture(scope="module", params=[p.stem for p in SCENARIOS])
def planned(request, tmp_path_factory):
    scenario = load_scenario(ROOT / "scenarios" / f"{request.param}.toml")
    result = plan(scenario)
    out = tmp_path_factory.mktemp("plans") / f"{request.param}.npz"
    result.trajectory.save(out)
    return scenario, result, load_trajectory(out)


def test_plan_succeeds(planned):
    scenario, result, _ = planned
    assert result.success, result.message
    assert result.iterations > 0 and len(result.starts) >= 1
    assert all(v.scaled <= scenario.options.feasibility_tolerance for v in result.residuals)


def test_constraints_hold_on_a_10x_denser_grid(planned):
    scenario, _, traj = planned
    arm, task, opts = scenario.arm, scenario.task, scenario.options
    t = np.linspace(0.0, scenario.duration, 10 * (opts.samples - 1) + 1)
    q, qd, qdd = motion(traj, t)
    tip = tip_of(arm, q)
    np.testing.assert_allclose(traj.q, motion(traj, traj.t)[0], rtol=0, atol=1e-12)
    assert np.abs(qd[[0, -1]]).max() <= 1e-9
    if task.q_start is not None:
        assert np.abs(q[0] - task.q_start).max() <= 1e-9
    if isinstance(task, PointToPointTask):
        assert np.linalg.norm(tip[-1] - task.goal) <= 1e-8 * arm.reach
    else:
        assert isinstance(task, PathTask)
        dist, slack = path_distance(task.path, tip)
        assert dist.max() <= opts.path_tolerance + slack + 1e-12
        assert np.linalg.norm(tip[-1] - task.path.end) <= 1e-8 * arm.reach
        assert np.linalg.norm(tip[0] - task.path.start) <= opts.path_tolerance
    lim = arm.limits
    for values, bound in ((qd, lim.qd_max), (qdd, lim.qdd_max)):
        if bound is not None:
            assert np.all(np.abs(values) <= bound * (1 + 1e-8))
    if lim.q_min is not None:
        assert np.all(q >= lim.q_min - 1e-8 * np.abs(lim.q_min))
        assert np.all(q <= lim.q_max + 1e-8 * np.abs(lim.q_max))
    if lim.tau_max is not None:
        tau = mujoco_inverse_dynamics(arm, q, qd, qdd)
        assert np.all(np.abs(tau) <= lim.tau_max * (1 + 1e-8) + 1e-9)


def test_trajectory_file_round_trips(planned):
    _, result, traj = planned
    for name in ("t", "q", "qd", "qdd", "tau", "tip", "coefficients"):
        np.testing.assert_array_equal(getattr(traj, name), getattr(result.trajectory, name))
    assert traj.objective_value == result.objective
    assert traj.scenario_text == result.trajectory.scenario_text != ""


def test_same_scenario_same_trajectory_bit_for_bit(tmp_path):
    scenario = load_scenario(ROOT / "scenarios" / "paper_point_to_point.toml")
    a, b = plan(scenario).trajectory, plan(scenario).trajectory
    a.save(tmp_path / "a.npz")
    b.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_nan_never_passes_a_check():
    from planner import Check

    assert not Check("x", float("nan"), 1.0, "").passed
    assert not Check("x", float("inf"), 1.0, "").passed
    assert Check("x", 1.0, 1.0, "").passed
