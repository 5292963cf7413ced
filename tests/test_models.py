"""The committed MJCF files match the code that writes them and the paper's arm exactly."""

from __future__ import annotations

import mujoco
import numpy as np
from support import ROOT, random_arm

from cli import main
from planner import paper_arm
from validate import arm_mjcf, arm_spec, geom_radius

ARM3R = ROOT / "models" / "arm3r.xml"


def test_committed_arm3r_is_what_the_builder_writes(tmp_path):
    out = tmp_path / "arm3r.xml"
    assert main(["model", "--paper-arm", "-o", str(out)]) == 0
    assert out.read_text() == ARM3R.read_text()


def test_arm3r_matches_the_paper_arm_exactly():
    arm = paper_arm()
    m = mujoco.MjModel.from_xml_path(str(ARM3R))
    assert (m.nbody, m.njnt, m.nv, m.ngeom) == (4, 3, 3, 3)
    np.testing.assert_array_equal(m.body_mass[1:], arm.masses)
    np.testing.assert_array_equal(m.body_ipos[1:], np.c_[arm.com_distances, np.zeros((3, 2))])
    np.testing.assert_array_equal(m.body_iquat[1:], np.tile([1.0, 0, 0, 0], (3, 1)))
    np.testing.assert_array_equal(m.body_inertia[1:, 2], arm.inertias)
    np.testing.assert_array_equal(m.body_pos[1:], [[0, 0, 0], [0.01, 0, 0], [0.01, 0, 0]])
    np.testing.assert_array_equal(m.jnt_type, [mujoco.mjtJoint.mjJNT_HINGE] * 3)
    np.testing.assert_array_equal(m.jnt_axis, np.tile([0.0, 0, 1], (3, 1)))
    np.testing.assert_array_equal(m.jnt_pos, np.zeros((3, 3)))
    np.testing.assert_array_equal(m.dof_damping, 0.0)
    np.testing.assert_array_equal(m.dof_armature, 0.0)
    np.testing.assert_array_equal(m.dof_frictionloss, 0.0)
    np.testing.assert_array_equal(m.geom_type, [mujoco.mjtGeom.mjGEOM_CAPSULE] * 3)
    np.testing.assert_array_equal(m.geom_size[:, :2], np.tile([0.0005, 0.005], (3, 1)))
    np.testing.assert_array_equal(m.opt.gravity, [0.0, -9.81, 0.0])
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    np.testing.assert_array_equal(m.site_pos[0], [0.01, 0.0, 0.0])
    # Links collide with obstacles (affinity 1) but never with each other.
    np.testing.assert_array_equal(m.geom_contype, 1)
    np.testing.assert_array_equal(m.geom_conaffinity, 0)


def test_builder_round_trips_every_number():
    """Floats are written with repr, so a compiled model holds the planner's values exactly."""
    arm = random_arm(np.random.default_rng(11), 6, link_radius=0.0123456789012345)
    m = arm_spec(arm).compile()
    np.testing.assert_array_equal(m.body_mass[1:], arm.masses)
    np.testing.assert_array_equal(m.body_ipos[1:, 0], arm.com_distances)
    np.testing.assert_array_equal(m.body_inertia[1:, 2], np.maximum(arm.inertias, 1e-12))
    np.testing.assert_array_equal(m.body_pos[2:, 0], arm.lengths[:-1])
    np.testing.assert_array_equal(m.body_pos[1, :2], arm.base)
    np.testing.assert_array_equal(m.geom_size[:, 0], geom_radius(arm))
    assert "np.float64" not in arm_mjcf(arm)
