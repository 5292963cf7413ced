"""plan() holds every BLAS to one thread while it solves, and gives the caller's thread count
back afterwards. The backends' own libraries count too: SciPy's BLAS comes with SLSQP's
compiled routine, which is loaded lazily, so this is checked in a fresh process that imports
nothing but the planner.

Each process starts with OPENBLAS_NUM_THREADS=2, so that a BLAS left alone reports 2
threads whatever the machine; the progress callback, called during every solve, records the
largest thread count of any loaded BLAS.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest
from support import ROOT

CODE = """
import sys
import threadpoolctl
import planner
from dataclasses import replace

scenario = planner.load_scenario(sys.argv[1])
scenario = replace(scenario, options=replace(scenario.options, solver=sys.argv[2]))
seen = []

def progress(line):
    blas = [i for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    seen.append(max(i["num_threads"] for i in blas))

result = planner.plan(scenario, progress=progress)
after = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
libraries = sorted(i["filepath"].rsplit("/", 1)[-1] for i in threadpoolctl.threadpool_info())
print(result.success, len(seen), max(seen), min(after), ";".join(libraries))
"""

SOLVERS = ["slsqp"]
if importlib.util.find_spec("casadi") is not None:
    SOLVERS.append("ipopt")


@pytest.mark.parametrize("solver", SOLVERS)
def test_every_blas_is_held_to_one_thread_while_solving(solver):
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "2"}
    env.pop("OMP_NUM_THREADS", None)
    scenario = str(ROOT / "scenarios" / "paper_p2p_obstacles.toml")
    out = subprocess.run(
        [sys.executable, "-c", CODE, scenario, solver],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    success, calls, during, after, libraries = out.stdout.split()
    assert success == "True" and int(calls) > 0
    assert int(during) == 1, f"a BLAS ran on {during} threads while solving: {libraries}"
    assert int(after) == 2, "the caller's thread count was not given back"
