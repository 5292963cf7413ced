"""Arms read from MJCF: what ``armplan model`` writes reads back as the same arm; a
hand-written MJCF of the paper's arm in another style (classes, ``fromto`` capsules, ``quat``
orientations, a welded body, the x-z plane, links up at ``qpos0``, a reversed hinge) gives
the paper's parameters; the read arm's torques agree with ``mj_inverse`` on the original
files; refusals name the body or joint; scenarios take their arm from a file."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest
from support import ROOT, random_arm

from cli import main
from planner import PlanarArm, ScenarioError, inverse_dynamics, paper_arm
from validate import arm_mjcf, load_scenario, read_arm, read_chain, scene_mjcf

ROD = [1.0 * 0.01**2 / 12, 2.0 * 0.01**2 / 12, 1.0 * 0.01**2 / 12]  # m l^2 / 12 [kg m^2]

#: The paper's arm, hand-written: x-z plane (hinges about -y, gravity -z), links straight up
#: at qpos0 but the last, which points along -x; link 2's body turned half a turn about z
#: (its hinge axis, from the class, ends up along +y); link 2's 2 kg split into two welded
#: bodies whose joint COM is mid-link; inertias given in rotated principal frames.
PAPER = """
<mujoco model="paper 3R arm, hand-written">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <default class="link">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule" size="0.0005" contype="1" conaffinity="1"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="base" pos="0 0 0.1">
      <geom type="cylinder" size="0.002 0.001" mass="5"/>
      <body name="upper" childclass="link">
        <joint name="shoulder" range="-90 90"/>
        <geom fromto="0 0 0 0 0 0.01"/>
        <inertial pos="0 0 0.005" quat="0.7071067811865476 0.7071067811865476 0 0" mass="1"
                  diaginertia="8.333333333333333e-06 1e-10 8.333333333333333e-06"/>
        <body name="fore" pos="0 0 0.01" quat="0 0 0 1">
          <joint name="elbow" actuatorfrcrange="-0.3 0.3"/>
          <geom fromto="0 0 0 0 0 0.01"/>
          <inertial pos="0 0 0.004" mass="1.5" diaginertia="8e-06 8e-06 1e-10"/>
          <body name="fore_cover" pos="0 0 0.008">
            <inertial pos="0 0 0" mass="0.5"
                      diaginertia="2.6666666666666667e-06 2.6666666666666667e-06 1e-10"/>
          </body>
          <body name="hand" pos="0 0 0.01" quat="0.7071067811865476 0 0.7071067811865476 0">
            <joint name="wrist" axis="0 1 0" range="-45 120"/>
            <geom fromto="0 0 0 0 0 0.01"/>
            <inertial pos="0 0 0.005" mass="1"
                      diaginertia="8.333333333333333e-06 8.333333333333333e-06 1e-10"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="shoulder" gear="2" forcerange="-0.25 0.25"/>
    <motor name="elbow" joint="elbow"/>
  </actuator>
</mujoco>
"""


@pytest.fixture
def paper_file(tmp_path):
    path = tmp_path / "paper.xml"
    path.write_text(PAPER)
    return path


def _arm(keys: dict) -> PlanarArm:
    return PlanarArm(**{k: v for k, v in keys.items() if k != "limits"})


def _same_arm(back: PlanarArm, arm: PlanarArm) -> None:
    """The same arm to round-off. Placements are composed from the file's local numbers, so
    lengths, masses, inertias (MuJoCo's floor of 1e-12 aside), base, radius and gravity come
    back bit for bit; a COM distance r is read as the fraction r / l and used as fraction
    times l, two roundings: 2 x 2^-53 relative."""
    np.testing.assert_array_equal(back.lengths, arm.lengths)
    np.testing.assert_array_equal(back.masses, arm.masses)
    np.testing.assert_array_equal(back.inertias, np.maximum(arm.inertias, 1e-12))
    np.testing.assert_allclose(back.com_distances, arm.com_distances, rtol=2.3e-16, atol=0)
    np.testing.assert_array_equal(back.base, arm.base)
    assert back.gravity == arm.gravity and back.link_radius == arm.link_radius


def test_handwritten_paper_arm_gives_the_papers_parameters(paper_file):
    chain = read_chain(paper_file)
    keys, arm, ref = chain.keys, _arm(chain.keys), paper_arm()
    np.testing.assert_allclose(arm.lengths, ref.lengths, rtol=1e-15)
    np.testing.assert_allclose(arm.masses, ref.masses, rtol=1e-15)
    np.testing.assert_allclose(arm.com_fractions, ref.com_fractions, rtol=1e-13)
    np.testing.assert_allclose(arm.inertias, ROD, rtol=1e-13)
    np.testing.assert_allclose(arm.inertias, ref.inertias, rtol=1e-13)
    assert arm.gravity == 9.81 and arm.link_radius == ref.link_radius == 0.0005
    np.testing.assert_allclose(arm.base, [0.0, 0.1], atol=1e-17)
    # The plane: normal -y (the shoulder's axis), y up (against gravity), x = y x normal.
    np.testing.assert_allclose(chain.axis, [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(chain.y, [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(chain.x, [1, 0, 0], atol=1e-15)
    assert chain.signs.tolist() == [1.0, -1.0, 1.0]
    np.testing.assert_allclose(chain.offsets, [np.pi / 2, 0.0, np.pi / 2], atol=1e-15)
    assert chain.joints == ("shoulder", "elbow", "wrist")
    assert chain.bodies == ("upper", "fore", "hand")
    lim = keys["limits"]
    np.testing.assert_allclose(lim["q_min"][0::2], [0.0, np.pi / 4], atol=1e-15)
    np.testing.assert_allclose(lim["q_max"][0::2], [np.pi, np.pi / 2 + 2 * np.pi / 3], atol=1e-15)
    assert lim["q_min"][1] == -np.inf and lim["q_max"][1] == np.inf  # the elbow is unlimited
    assert lim["tau_max"] == [0.5, 0.3, np.inf]  # gear 2 x 0.25; actuatorfrcrange; none


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
def test_what_armplan_writes_reads_back_as_the_same_arm(tmp_path, n):
    rng = np.random.default_rng(n)
    for k in range(4):
        arm = random_arm(rng, n, link_radius=float(rng.uniform(1e-3, 0.05)))
        path = tmp_path / f"arm{k}.xml"
        path.write_text(arm_mjcf(arm))
        back = _arm(read_arm(path))
        _same_arm(back, arm)


def test_armplan_model_scene_reads_back(tmp_path):
    """The scene file of a scenario with obstacles (``armplan model``) holds its arm."""
    out = tmp_path / "scene.xml"
    assert main(["model", str(ROOT / "scenarios" / "cluttered_reach.toml"), "-o", str(out)]) == 0
    scenario = load_scenario(ROOT / "scenarios" / "cluttered_reach.toml")
    keys = read_arm(out)
    assert "limits" not in keys  # the model file holds no limits
    _same_arm(_arm(keys), scenario.arm)
    # The arm file of the paper (armplan model --paper-arm), committed.
    _same_arm(_arm(read_arm(ROOT / "models" / "arm3r.xml")), paper_arm())
    # A scene written by the builder directly.
    (tmp_path / "s.xml").write_text(scene_mjcf(scenario.arm, scenario.obstacles))
    _same_arm(_arm(read_arm(tmp_path / "s.xml")), scenario.arm)


def _mj_states(model, chain, rng, N):
    n = len(chain.joints)
    return (
        rng.uniform(-np.pi, np.pi, (N, n)),
        rng.uniform(-3.0, 3.0, (N, n)),
        rng.uniform(-10.0, 10.0, (N, n)),
    )


@pytest.mark.parametrize("name", ["paper", "arm4r", "arm3r", "random5"])
def test_torques_of_the_read_arm_agree_with_mj_inverse_on_the_file(tmp_path, paper_file, name):
    if name == "paper":
        path = paper_file
    elif name == "random5":
        path = tmp_path / "r.xml"
        path.write_text(arm_mjcf(random_arm(np.random.default_rng(7), 5, link_radius=0.01)))
    else:
        path = ROOT / "models" / f"{name}.xml"
    chain = read_chain(path)
    arm = _arm(chain.keys)
    model = mujoco.MjModel.from_xml_path(str(path))
    # The planner's arm moves freely: no contacts, no joint-limit constraint forces.
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    data = mujoco.MjData(model)
    q, qd, qdd = _mj_states(model, chain, np.random.default_rng(42), 1000)
    theirs = np.empty_like(q)
    for k in range(len(q)):
        data.qpos[:] = model.qpos0
        data.qpos[chain.qpos] = q[k]
        data.qvel[chain.dofs], data.qacc[chain.dofs] = qd[k], qdd[k]
        mujoco.mj_inverse(model, data)
        theirs[k] = data.qfrc_inverse[chain.dofs]
    s = chain.signs
    ours = s * inverse_dynamics(arm, s * q + chain.offsets, s * qd, s * qdd)
    err = np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs))
    assert err < 1e-9, err


BAD = [
    (
        ('<joint name="elbow"', '<joint name="elbow" type="slide"'),
        "body 'fore': joint 'elbow' is a slide joint; only hinge joints about one common axis "
        "are supported",
    ),
    (
        ('<joint name="wrist" axis="0 1 0" range="-45 120"/>', '<joint name="wrist" type="ball"/>'),
        "body 'hand': joint 'wrist' is a ball joint",
    ),
    (
        (
            '<geom type="cylinder" size="0.002 0.001" mass="5"/>',
            '<freejoint name="f"/><inertial pos="0 0 0" mass="5" diaginertia="1e-6 1e-6 1e-6"/>',
        ),
        "body 'base': joint 'f' is a free joint",
    ),
    (
        ('<joint name="wrist" axis="0 1 0"', '<joint name="wrist" axis="1 0 0"'),
        "body 'hand': joint 'wrist' turns about",
    ),
    (
        ('<body name="hand" pos="0 0 0.01"', '<body name="hand" pos="0 0.001 0.01"'),
        "body 'hand': joint 'wrist' is 0.001 m off the plane through joint 'shoulder'",
    ),
    (
        (
            '<body name="fore_cover"',
            '<body name="thumb" pos="0 0 0.01"><joint name="t"/><inertial pos="0 0 0" '
            'mass="0.1" diaginertia="1e-9 1e-9 1e-9"/></body><body name="fore_cover"',
        ),
        "body 'fore': the chain branches ('thumb' and 'hand' both carry joints)",
    ),
    (
        ('<inertial pos="0 0 0.005" quat=', '<inertial pos="0.001 0 0.005" quat='),
        "body 'upper': the link's centre of mass is 0.001 m off the link's line",
    ),
    (
        ('<joint name="elbow"', '<joint name="elbow" damping="0.1"'),
        "body 'fore': joint 'elbow' has damping 0.1; the planner's dynamics have no damping",
    ),
    (
        ('<joint name="shoulder" range="-90 90"/>', '<joint name="shoulder"/><joint name="x"/>'),
        "body 'upper' has 2 joints ('shoulder', 'x'); a planar chain has one hinge per link",
    ),
    (
        (
            '<body name="upper" childclass="link">',
            '<body name="upper" childclass="link" gravcomp="1">',
        ),
        "body 'upper' has gravcomp 1",
    ),
    (
        (
            '<geom fromto="0 0 0 0 0 0.01"/>\n            <inertial pos="0 0 0.005" mass="1"',
            '<inertial pos="0 0 0.005" mass="1"',
        ),
        "body 'hand': the last link's length needs a site named 'tip' or a capsule",
    ),
]


@pytest.mark.parametrize(("edit", "message"), BAD)
def test_refusals_name_the_body_or_joint(tmp_path, edit, message):
    assert edit[0] in PAPER
    path = tmp_path / "bad.xml"
    path.write_text(PAPER.replace(*edit, 1))
    with pytest.raises(ScenarioError, match=re.escape(f"arm.mjcf {path}: {message}")):
        read_arm(path)


def test_two_arms_need_a_body(tmp_path):
    inner = PAPER[PAPER.index('<body name="base"') : PAPER.index("</worldbody>")]
    two = inner.replace('name="', 'name="b_').replace('pos="0 0 0.1"', 'pos="1 0 0.1"', 1)
    text = PAPER.replace("</worldbody>", two + "</worldbody>").replace(
        '<motor name="shoulder"', '<motor name="b_m" joint="b_shoulder"/><motor name="shoulder"'
    )
    path = tmp_path / "two.xml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=re.escape("2 bodies under the world carry joints")):
        read_arm(path)
    a, b = read_arm(path, "base"), read_arm(path, "b_upper")
    assert a["lengths"] == b["lengths"] and b["base"] == [1.0, 0.1]
    with pytest.raises(ScenarioError, match=re.escape("no body 'nope'; its bodies are")):
        read_arm(path, "nope")


def test_unreadable_files(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        read_arm(tmp_path / "missing.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ScenarioError, match="MuJoCo cannot load it"):
        read_arm(bad)


def test_a_scenario_takes_its_arm_from_mjcf_and_overrides_keys(tmp_path):
    scenario = load_scenario(ROOT / "scenarios" / "arm4r_over_box.toml")
    keys = read_arm(ROOT / "models" / "arm4r.xml")
    arm = scenario.arm
    np.testing.assert_array_equal(arm.lengths, keys["lengths"])
    np.testing.assert_array_equal(arm.inertias, keys["inertias"])
    np.testing.assert_array_equal(arm.limits.tau_max, keys["limits"]["tau_max"])
    assert arm.limits.qdd_max is not None  # given in the scenario, not in the file
    text = (ROOT / "scenarios" / "arm4r_over_box.toml").read_text()
    f = tmp_path / "scenarios" / "s.toml"
    f.parent.mkdir()
    f.write_text(
        text.replace(
            'mjcf = "../models/arm4r.xml"',
            f'mjcf = "{ROOT / "models" / "arm4r.xml"}"\nlink_radius = 0.03',
        )
    )
    assert load_scenario(f).arm.link_radius == 0.03
    from planner import load_scenario as planner_load

    with pytest.raises(ScenarioError, match="needs an MJCF reader"):
        planner_load(ROOT / "scenarios" / "arm4r_over_box.toml")
