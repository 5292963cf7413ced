"""Obstacles in MuJoCo: prism meshes from trimesh, the planner's clearance against
``mj_geomDistance``, contact detection against the planner's, and the scene files.

Tolerance: the planner's clearance and MuJoCo's distance agree within CLEARANCE_TOL =
1e-6 m (the issue's bound) on random configurations; measured: about 3e-8 m, MuJoCo's
convex-distance round-off. Both see the same (time, link, obstacle) contacts.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from support import ROOT

from cli import main
from planner import load_scenario
from validate.contacts import contact_scan, geom_distances
from validate.scene import Scene, prism_mesh, scene_mjcf

CLEARANCE_TOL = 1e-6
OBSTACLE_SCENARIOS = ["paper_p2p_obstacles", "shelf_pocket", "cluttered_reach"]


def test_prism_mesh_is_the_extruded_piece():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]])
    V, F = prism_mesh(square, 0.5)
    assert V.shape == (8, 3) and F.shape == (12, 3)
    np.testing.assert_array_equal(np.unique(V[:, 2]), [-0.25, 0.25])
    # Outward faces: the signed volume is the prism's.
    vol = np.sum(np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]]))) / 6
    assert vol == pytest.approx(2.0 * 0.5, rel=1e-12)


@pytest.mark.parametrize("name", OBSTACLE_SCENARIOS)
def test_clearance_matches_mj_geom_distance(name):
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    scene = Scene.build(scenario.arm, scenario.obstacles)
    rng = np.random.default_rng(5)
    q = rng.uniform(-np.pi, np.pi, (200, scenario.arm.n))
    ours = scenario.obstacle_set.clearance(scenario.arm, q)
    theirs = geom_distances(scene, q, scenario.arm.link_radius)
    assert (ours < 0).any() and (ours > 0).any()  # both regimes exercised
    err = float(np.abs(ours - theirs).max())
    assert err <= CLEARANCE_TOL, f"max |planner - mj_geomDistance| = {err:.3e} m"
    found = {(int(c.time), c.link, c.obstacle) for c in contact_scan(scene, q, np.arange(200))}
    assert found == {tuple(int(x) for x in idx) for idx in np.argwhere(ours < 0)}


@pytest.mark.parametrize("name", OBSTACLE_SCENARIOS)
def test_committed_scene_files_match_the_builder(name, tmp_path):
    out = tmp_path / f"{name}.xml"
    assert main(["model", str(ROOT / "scenarios" / f"{name}.toml"), "-o", str(out)]) == 0
    committed = ROOT / "models" / f"{name}.xml"
    # The comment names the scenario path as given; compare the models themselves.
    assert out.read_text().split("\n", 1)[1] == committed.read_text().split("\n", 1)[1]
    m = mujoco.MjModel.from_xml_path(str(committed))
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    pieces = sum(len(o.pieces) for o in scenario.obstacles)
    assert m.nmesh == pieces and m.ngeom == scenario.arm.n + pieces
    assert m.nv == scenario.arm.n


def test_scene_text_round_trips_through_mjspec():
    scenario = load_scenario(ROOT / "scenarios" / "shelf_pocket.toml")
    spec = mujoco.MjSpec.from_string(scene_mjcf(scenario.arm, scenario.obstacles))
    m = spec.compile()
    assert m.nmesh == len(scenario.obstacles[0].pieces) >= 2
