"""The trajectory file: round trip, atomic writes, and clear refusals of malformed files."""

from __future__ import annotations

import io
import json
import re

import numpy as np
import pytest

from planner import (
    PlanarArm,
    PointToPointTask,
    Scenario,
    TrajectoryFileError,
    load_trajectory,
    plan,
)
from planner.motion.trajectory import FORMAT


@pytest.fixture(scope="module")
def traj():
    arm = PlanarArm([0.4, 0.3], [1.0, 1.0])
    return plan(
        Scenario("two", 1.0, arm, PointToPointTask(q_start=[0.2, 0.4], goal=[0.3, 0.4]))
    ).trajectory


def test_round_trip_is_exact(traj, tmp_path):
    traj.save(tmp_path / "t.npz")
    back = load_trajectory(tmp_path / "t.npz")
    for name in ("t", "q", "qd", "qdd", "tau", "tip", "coefficients"):
        np.testing.assert_array_equal(getattr(back, name), getattr(traj, name))
    assert (back.basis, back.duration, back.objective) == (
        traj.basis,
        traj.duration,
        traj.objective,
    )
    assert back.objective_value == traj.objective_value and back.success
    np.testing.assert_allclose(
        np.load(tmp_path / "t.npz")["monomial_coefficients"],
        traj.monomial_coefficients(),
        rtol=0,
        atol=0,
    )


def test_write_is_atomic(traj, tmp_path, monkeypatch):
    """A write that fails half way leaves the old file intact and no temporary file."""
    target = tmp_path / "t.npz"
    traj.save(target)
    before = target.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("planner.fileio.os.replace", boom)
    with pytest.raises(OSError, match="disk full"):
        traj.save(target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.npz"]


def _write(path, **arrays):
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())


def _contents(path):
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("tau"), "missing tau"),
        (
            lambda d: d.update(q=d["q"][:, :1]),
            "q must have shape (101, 2) (101 times of t, 2 joints of the coefficients), "
            "got (101, 1)",
        ),
        (lambda d: d.update(tip=d["tip"][:-1]), "tip must have shape"),
        (
            lambda d: d.update(qdd=np.where(d["qdd"] == d["qdd"][3, 0], np.nan, d["qdd"])),
            "qdd contains NaN or inf",
        ),
        (lambda d: d.update(t=d["t"][::-1].copy()), "t must increase"),
        (lambda d: d.update(header=np.array("{not json")), "unreadable header"),
        (
            lambda d: d.update(header=np.array(json.dumps({"format": "other/1"}))),
            f"not an {FORMAT} file",
        ),
        (lambda d: d.update(coefficients=d["coefficients"][:5]), "bad basis"),
        (lambda d: d.update(q=d["q"].astype(str)), "q must be numeric"),
    ],
)
def test_malformed_files_are_refused(traj, tmp_path, mutate, message):
    traj.save(tmp_path / "good.npz")
    d = _contents(tmp_path / "good.npz")
    mutate(d)
    _write(tmp_path / "bad.npz", **d)
    with pytest.raises(TrajectoryFileError, match=re.escape(message)):
        load_trajectory(tmp_path / "bad.npz")


def test_not_a_file_at_all(tmp_path):
    with pytest.raises(TrajectoryFileError, match="no such file"):
        load_trajectory(tmp_path / "none.npz")
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 not really")
    with pytest.raises(TrajectoryFileError, match="not a trajectory file"):
        load_trajectory(tmp_path / "junk.npz")
