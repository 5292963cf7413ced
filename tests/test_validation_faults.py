"""Every MuJoCo check can fail: faults injected into MuJoCo's side of the comparison (a link
1% heavier in its model, obstacle prisms shifted by 10 um) make exactly the checks that
compare against that side fail, each by orders of magnitude beyond its tolerance."""

from __future__ import annotations

import numpy as np
import pytest
from support import ROOT

import validate.forward
import validate.model
import validate.scene
from planner import load_scenario, plan
from validate import validate as run_validation


@pytest.fixture(scope="module")
def p2p():
    scenario = load_scenario(ROOT / "scenarios" / "paper_point_to_point.toml")
    return scenario, plan(scenario).trajectory


@pytest.fixture(scope="module")
def obstacle_case():
    scenario = load_scenario(ROOT / "scenarios" / "paper_p2p_obstacles.toml")
    return scenario, plan(scenario).trajectory


def test_the_unfaulted_plans_pass(p2p, obstacle_case):
    for scenario, trajectory in (p2p, obstacle_case):
        report = run_validation(scenario, trajectory)
        assert report.passed, [c.describe() for c in report.failed]


def test_a_heavier_link_in_mujoco_fails_torques_feedback_and_energy(p2p, monkeypatch):
    build = validate.model.arm_spec

    def heavier(arm, **options):
        spec = build(arm, **options)
        spec.body("link2").mass *= 1.01
        return spec

    monkeypatch.setattr(validate.model, "arm_spec", heavier)
    monkeypatch.setattr(validate.forward, "arm_spec", heavier)
    report = run_validation(*p2p)
    failed = {c.name for c in report.failed}
    assert {"torque.samples", "torque.dense", "forward.feedback", "energy"} <= failed
    # The planner's own re-checks and the file's consistency do not involve MuJoCo.
    assert not any(name.startswith("plan.") for name in failed)
    assert "trajectory.consistency" not in failed
    for name, factor in (("torque.dense", 100), ("forward.feedback", 30), ("energy", 100)):
        c = report.check(name)
        assert c.measured > factor * c.tolerance, c.describe()
    # The feedback supplies the torque the model lacks: its share is the model's RMS torque
    # error against the plan's (0.56% for this link, so 55 times its tolerance).
    tau = p2p[1].tau
    missing = np.sqrt(np.mean((report.tau_mujoco - tau) ** 2) / np.mean(tau**2))
    assert report.check("forward.feedback").measured == pytest.approx(missing, rel=0.1)


def test_shifted_prisms_fail_the_distance_agreement(obstacle_case, monkeypatch):
    mesh = validate.scene.prism_mesh
    shift = 1e-5  # [m], ten times the agreement tolerance

    def shifted(vertices, height):
        verts, faces = mesh(vertices, height)
        return verts + np.array([shift, 0.0, 0.0]), faces

    monkeypatch.setattr(validate.scene, "prism_mesh", shifted)
    report = run_validation(*obstacle_case)
    c = report.check("clearance.agreement")
    assert not c.passed and 0.5 * shift < c.measured <= 1.01 * shift, c.describe()
    assert not any(x.name.startswith("torque") for x in report.failed)
