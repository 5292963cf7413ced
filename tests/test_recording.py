"""Recordings read back (rerun-sdk's catalog reader, a server on 127.0.0.1): entities, sample
counts, and torques identical to the trajectory file's; for recordings written now by the
current code and for the committed ones."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
from support import ROOT

from planner import load_scenario, load_trajectory
from validate import run_scenario

RECORDINGS = ROOT / "recordings"
PAPER = sorted(p.stem for p in RECORDINGS.glob("paper_*.rrd"))


def read(path) -> pa.Table:
    with rr.server.Server(host="127.0.0.1", datasets={"d": [str(path)]}) as srv:
        client = srv.client()  # keep it (and the dataset) alive while the query runs
        dataset = client.get_dataset("d")
        return dataset.reader(index="time").to_arrow_table()


def column(table: pa.Table, entity: str, component: str) -> list:
    name = f"{entity}:{component}"
    assert name in table.column_names, f"{name} not in the recording"
    return [v for v in table.column(name).to_pylist() if v is not None]


def test_the_paper_recordings_are_committed():
    assert {
        "paper_point_to_point",
        "paper_continuous_path",
        "paper_p2p_obstacles",
        "paper_p2p_no_avoidance",
    } <= set(PAPER)
    for name in PAPER:
        assert (RECORDINGS / f"{name}.rrd").stat().st_size < 5 * 2**20


FRESH = ["paper_point_to_point", "paper_p2p_no_avoidance"]


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The recordings of two paper cases as the current code writes them."""
    out = tmp_path_factory.mktemp("fresh")
    for name in FRESH:
        run_scenario(load_scenario(ROOT / "scenarios" / f"{name}.toml"), out)
    return out


@pytest.mark.parametrize("name", FRESH)
def test_fresh_recording_contents(name, fresh):
    check_recording(name, fresh / f"{name}.rrd", fresh / f"{name}.npz")


@pytest.mark.parametrize("name", PAPER)
def test_committed_recording_contents(name):
    check_recording(name, RECORDINGS / f"{name}.rrd", RECORDINGS / f"{name}.npz")


def check_recording(name, rrd, npz):
    table = read(rrd)
    traj = load_trajectory(npz)
    n, N = traj.n, traj.samples
    links = column(table, "/world/arm/links", "LineStrips2D:strips")
    assert len(links) == N
    joints = column(table, "/world/arm/joints", "Points2D:positions")
    assert len(joints) == N and len(joints[0]) == n
    t = np.array(
        [
            v
            for v, s in zip(
                table.column("time").to_pylist(),
                table.column("/world/arm/links:LineStrips2D:strips").to_pylist(),
                strict=True,
            )
            if s is not None
        ]
    )
    np.testing.assert_allclose([x.total_seconds() for x in t], traj.t, rtol=0, atol=1e-9)
    for j in range(n):
        planned = np.array(column(table, f"/plots/tau/joint{j + 1}/planned", "Scalars:scalars"))
        np.testing.assert_array_equal(planned[:, 0], traj.tau[:, j])
        mujoco = np.array(column(table, f"/plots/tau/joint{j + 1}/mujoco", "Scalars:scalars"))
        np.testing.assert_allclose(
            mujoco[:, 0], traj.tau[:, j], rtol=0, atol=1e-9 * max(1.0, np.abs(traj.tau).max())
        )
        for kind in ("q", "qd", "qdd", "power"):
            assert len(column(table, f"/plots/{kind}/joint{j + 1}", "Scalars:scalars")) == N
    assert len(column(table, "/plots/power/total", "Scalars:scalars")) == N
    summary = column(table, "/summary", "TextDocument:text")
    assert summary and name in summary[0][0]
    # MuJoCo's view: JPEG frames at 30 per second of motion (tests/test_render.py reads them).
    frames = column(table, "/mujoco/view", "EncodedImage:blob")
    assert len(frames) == min(round(30 * traj.duration) + 1, 301)
    assert f"MuJoCo's view: {len(frames)} frames" in summary[0][0]
    for entity in ("/world/tip/planned", "/world/tip/simulated"):
        assert column(table, entity, "LineStrips2D:strips")
    if "obstacles" in name or "avoidance" in name:
        assert column(table, "/world/obstacles/box/outline", "LineStrips2D:strips")
        clearance = column(table, "/plots/clearance/link1", "Scalars:scalars")
        assert len(clearance) == 10 * (N - 1) + 1
    if "no_avoidance" in name:
        assert column(table, "/world/contacts", "Points2D:positions")
    else:
        assert "/world/contacts:Points2D:positions" not in table.column_names
