"""The solver seam's choice: ``planner.solver`` names a backend or ``auto`` picks one; the
result, the trajectory file and ``armplan plan`` say which backend solved and why."""

from __future__ import annotations

import pytest
from support import ROOT

from cli import main
from planner import ScenarioError, load_scenario, load_trajectory, plan
from planner.solve.backends import BACKENDS, available
from planner.spec.options import SOLVERS, PlannerOptions

SCENARIO = ROOT / "scenarios" / "paper_point_to_point.toml"


def test_the_option_lists_every_backend_and_auto():
    assert SOLVERS == ("auto", *BACKENDS)


def test_an_unknown_solver_is_refused_by_key():
    allowed = r"planner.solver must be one of 'auto', 'slsqp', 'ipopt'"
    with pytest.raises(ScenarioError, match=allowed):
        PlannerOptions(solver="newton")


def test_auto_names_its_choice_and_the_problem_size():
    r = plan(load_scenario(SCENARIO))
    assert r.success, r.message
    assert r.solver in BACKENDS
    assert r.solver_reason.startswith("auto")
    assert "free variables" in r.solver_reason and "constraint rows" in r.solver_reason
    assert r.trajectory.meta["solver"] == r.solver


@pytest.mark.parametrize("name", [n for n in BACKENDS if not available(n)])
def test_a_named_solver_is_used_and_the_reason_says_so(name):
    s = load_scenario(SCENARIO)
    s = type(s)(s.name, s.duration, s.arm, s.task, PlannerOptions(solver=name), s.obstacles)
    r = plan(s)
    assert r.success, r.message
    assert r.solver == name
    assert r.solver_reason.startswith("named by planner.solver")


def test_armplan_plan_prints_the_backend_and_why(tmp_path, capsys):
    out = tmp_path / "p.npz"
    assert main(["plan", str(SCENARIO), "-o", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    row = next(line for line in text.splitlines() if line.strip().startswith("solver"))
    assert row.split()[1:3] == ["slsqp:", "auto,"] and "free variables" in row
    assert load_trajectory(out).meta["solver"] in BACKENDS
