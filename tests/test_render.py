"""MuJoCo's offscreen view in recordings: frames read back from the recording, checked
against the camera's projection computed here from MuJoCo's camera parameters (not from
the renderer's code): the obstacle is where its prism projects, the arm is on its links'
projected segments and moves, MuJoCo's contact markers show exactly while the contact scan
finds contacts; the frame times; the GL backend choice; and a run without an OpenGL context
still writes its recording, says why, and exits as it would have."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import rerun as rr
import shapely
from PIL import Image
from scipy import ndimage
from support import ROOT

from planner import joint_positions, load_scenario, load_trajectory
from validate import offscreen, record, render_replay, validate
from validate.render import frame_times, render_model, simulated_states

CASE = "paper_p2p_no_avoidance"  # the motion passes through the box: contacts to show
BACKGROUND = np.array([236, 237, 231])
OBSTACLE = np.array([193, 193, 203])  # the box's translucent grey over the floor


def _table(path):
    with rr.server.Server(host="127.0.0.1", datasets={"d": [str(path)]}) as srv:
        client = srv.client()
        return client.get_dataset("d").reader(index="time").to_arrow_table()


def _near(img: np.ndarray, color: np.ndarray, tol: int = 14) -> np.ndarray:
    return np.all(np.abs(img - color) <= tol, axis=-1)


def _saturated(img: np.ndarray) -> np.ndarray:
    """The links' blues and greens (and the red markers): far from any grey."""
    return (img.max(axis=-1) - img.min(axis=-1)) > 60


def _red(img: np.ndarray) -> np.ndarray:
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 150) & (g < 90) & (b < 90)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    scenario = load_scenario(ROOT / "scenarios" / f"{CASE}.toml")
    traj = load_trajectory(ROOT / "recordings" / f"{CASE}.npz")
    report = validate(scenario, traj)
    rendering = render_replay(report)
    if rendering.skipped:
        if offscreen._library("EGL") or offscreen._library("OSMesa"):
            pytest.fail(
                f"rendering skipped although a headless GL library is installed: "
                f"{rendering.skipped}"
            )
        pytest.skip(f"no OpenGL context here: {rendering.skipped}")
    path = tmp_path_factory.mktemp("render") / f"{CASE}.rrd"
    record(report, path, rendering=rendering)
    table = _table(path)
    times = [
        t.total_seconds()
        for t, b in zip(
            table.column("time").to_pylist(),
            table.column("/mujoco/view:EncodedImage:blob").to_pylist(),
            strict=True,
        )
        if b is not None
    ]
    blobs = [b for b in table.column("/mujoco/view:EncodedImage:blob").to_pylist() if b]
    frames = [np.asarray(Image.open(io.BytesIO(bytes(b[0]))).convert("RGB"), int) for b in blobs]
    return report, rendering, render_model(report, rendering.camera), np.array(times), frames


def _projector(model):
    """World (x, y) [m] to continuous pixel coordinates (u right, v down) of MuJoCo's
    orthographic camera ``plane``: centre at its (x, y), ``fovy`` metres over the image's
    height, image up along +y."""
    cam = model.camera("plane")
    assert model.cam_projection[cam.id] == 1  # orthographic
    np.testing.assert_array_equal(model.cam_quat[cam.id], [1, 0, 0, 0])
    cx, cy = model.cam_pos[cam.id, :2]
    fovy = float(model.cam_fovy[cam.id])
    size = int(model.vis.global_.offheight)

    def project(xy):
        xy = np.asarray(xy, float)
        return np.c_[
            size / 2 + (xy[:, 0] - cx) * size / fovy, size / 2 - (xy[:, 1] - cy) * size / fovy
        ]

    return project, size / fovy


def _pixel_centres(size: int) -> np.ndarray:
    v, u = np.mgrid[0:size, 0:size]
    return np.c_[u.ravel() + 0.5, v.ravel() + 0.5]


def test_frames_read_back_at_30_per_second(rendered):
    report, rendering, _, times, frames = rendered
    T = report.trajectory.duration
    assert len(frames) == len(rendering.frames) == 301 == len(frame_times(T))
    # Rerun's duration timeline holds whole nanoseconds (truncated).
    np.testing.assert_allclose(times, np.arange(301) / 30.0, rtol=0, atol=1.01e-9)
    assert all(f.shape == (480, 480, 3) for f in frames)
    assert 1e6 < rendering.bytes < 4.5e6  # 301 JPEGs, a few MB


def test_the_obstacle_is_where_its_prism_projects(rendered):
    report, _, model, _, frames = rendered
    project, _ = _projector(model)
    box = shapely.Polygon(project(report.scenario.obstacles[0].vertices))
    centres = _pixel_centres(frames[0].shape[0])
    inside = shapely.contains_xy(box.buffer(-2.0), centres[:, 0], centres[:, 1])
    outside = ~shapely.contains_xy(box.buffer(2.0), centres[:, 0], centres[:, 1])
    assert inside.sum() > 3000  # the box is about 67 px square
    for img in (frames[0], frames[-1]):
        obstacle = _near(img, OBSTACLE).ravel()
        # The links and 3 px around them (their shaded rims and JPEG's ringing).
        arm = ndimage.binary_dilation(_saturated(img), iterations=3).ravel()
        # Inside the projected square: obstacle grey wherever no link is drawn over it.
        assert obstacle[inside & ~arm].mean() > 0.99
        # Outside it and away from the links: no obstacle grey, background almost everywhere.
        assert obstacle[outside & ~arm].sum() == 0
        assert _near(img, BACKGROUND).ravel()[outside & ~arm].mean() > 0.99


def test_the_arm_is_on_its_projected_links_and_moves(rendered):
    report, _, model, _, frames = rendered
    project, px_per_m = _projector(model)
    arm = report.scenario.arm
    radius = arm.link_radius * px_per_m  # about 8 px
    centres = _pixel_centres(frames[0].shape[0])
    masks = []
    for img, q in ((frames[0], report.trajectory.q[0]), (frames[-1], report.trajectory.q[-1])):
        joints = project(joint_positions(arm, q))
        links = shapely.MultiLineString([joints[i : i + 2] for i in range(arm.n)])
        drawn = _saturated(img).ravel()
        dist = shapely.distance(links, shapely.points(centres))
        assert np.all(dist[drawn] <= radius + 2.0), "arm pixels off the projected links"
        core = dist <= 0.6 * radius
        assert drawn[core].mean() > 0.99, "a projected link is not drawn"
        masks.append(drawn)
    first, last = masks
    overlap = (first & last).sum() / (first | last).sum()
    assert first.sum() > 2000 and last.sum() > 2000
    assert overlap < 0.5  # the base link stays put; the rest moved


def test_contact_markers_show_while_mujoco_finds_contacts(rendered):
    """Red markers in exactly the frames whose time lies inside a stretch where the contact
    scan (planned states, dense grid of 0.01 s) finds contacts, more than one grid step from
    its ends."""
    report, rendering, _, times, frames = rendered
    scan = np.array(sorted({c.time for c in report.contacts}))
    dt = report.dense_t[1] - report.dense_t[0]
    assert scan.size and np.all(np.diff(scan) < 1.5 * dt)  # one stretch, 2.51 s to 6.4 s
    red = np.array([_red(f).sum() for f in frames])
    during = (times > scan[0] + dt) & (times < scan[-1] - dt)
    apart = (times < scan[0] - dt) | (times > scan[-1] + dt)
    assert during.sum() > 100 and np.all(red[during] > 30)
    assert np.all(red[apart] == 0)
    assert during.sum() <= rendering.contact_frames <= during.sum() + 2 * (~during & ~apart).sum()


def test_frame_states_are_the_simulation_interpolated(rendered):
    report, *_ = rendered
    sim = report.simulation
    np.testing.assert_allclose(simulated_states(report, sim.t), sim.q, rtol=0, atol=1e-15)
    t = frame_times(report.trajectory.duration)
    q_plan, _, _ = report.trajectory.evaluate(t)
    # The simulation tracks the plan to 1e-10 rad; Hermite interpolation adds O(h^4).
    assert np.max(np.abs(simulated_states(report, t) - q_plan)) < 1e-7


def test_frame_times():
    assert len(frame_times(10.0)) == 301  # 30 per second, both ends
    assert len(frame_times(2.0)) == 61
    assert len(frame_times(100.0)) == 301  # at most 301
    assert len(frame_times(1e-3)) == 2
    np.testing.assert_allclose(np.diff(frame_times(2.5)), 2.5 / 75)


@pytest.mark.parametrize(
    ("environ", "preset", "found", "chosen"),
    [
        ({}, False, {"EGL", "OSMesa"}, "egl"),
        ({}, False, {"OSMesa"}, "osmesa"),
        ({}, False, set(), None),
        ({"PYOPENGL_PLATFORM": "osmesa"}, False, {"EGL", "OSMesa"}, "osmesa"),
        ({"PYOPENGL_PLATFORM": "glx"}, False, {"EGL", "OSMesa"}, None),
        ({"MUJOCO_GL": "glfw"}, False, {"EGL"}, None),
        ({}, True, {"EGL"}, None),
    ],
)
def test_backend_choice(monkeypatch, environ, preset, found, chosen):
    monkeypatch.setattr(offscreen, "_library", lambda name: name in found)
    monkeypatch.setattr(offscreen.platform, "system", lambda: "Linux")
    monkeypatch.setattr(offscreen, "_state", {"chosen": None, "mujoco_first": False})
    if not preset:
        monkeypatch.delitem(sys.modules, "mujoco")
    env = dict(environ)
    assert offscreen.choose_backend(env) == chosen
    assert env.get("MUJOCO_GL") == (chosen or environ.get("MUJOCO_GL"))


def _cli(*args: str, **env: str) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    return subprocess.run(
        [sys.executable, "-m", "cli", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**environ, **env},
        timeout=600,
    )


def test_validate_picks_a_headless_backend_when_unset():
    code = "import validate, mujoco, os; print(os.environ.get('MUJOCO_GL'))"
    environ = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environ, timeout=120
    )
    assert r.returncode == 0, r.stderr
    expect = (
        "egl"
        if offscreen._library("EGL")
        else ("osmesa" if offscreen._library("OSMesa") else "None")
    )
    assert r.stdout.strip() == expect


def test_a_failed_context_is_not_tried_again():
    """GLFW with a display that is not there fails inside mjr_makeContext, and MuJoCo 4.0
    aborts the process if it is called again: the second rendering must skip, not crash."""
    code = (
        "from planner import load_trajectory\n"
        "from validate import load_scenario, render_replay, validate\n"
        "s = load_scenario('scenarios/paper_point_to_point.toml')\n"
        "r = validate(s, load_trajectory('recordings/paper_point_to_point.npz'))\n"
        "a, b = render_replay(r), render_replay(r)\n"
        "print(a.skipped == b.skipped != '', len(a.frames), len(b.frames))\n"
    )
    environ = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    r = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**environ, "MUJOCO_GL": "glfw", "DISPLAY": ":97"},
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["True", "0", "0"]


@pytest.mark.parametrize(
    ("case", "plan", "status", "env", "why"),
    [
        # EGL asked for, but PyOpenGL pinned to GLX: MuJoCo's EGL backend cannot load.
        (
            "paper_point_to_point",
            "paper_point_to_point",
            0,
            {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "glx"},
            "no OpenGL context with MuJoCo's egl",
        ),
        # Rendering disabled outright; a failing validation (a colliding motion checked
        # against the scene that asks for avoidance) keeps its status 1.
        ("paper_p2p_obstacles", "paper_p2p_no_avoidance", 1, {"MUJOCO_GL": "off"}, "MUJOCO_GL=off"),
    ],
)
def test_without_an_opengl_context_the_recording_is_still_written(
    tmp_path, case, plan, status, env, why
):
    rrd, report = tmp_path / "r.rrd", tmp_path / "r.json"
    r = _cli(
        "validate",
        f"scenarios/{case}.toml",
        f"recordings/{plan}.npz",
        "--rrd",
        str(rrd),
        "--report",
        str(report),
        **env,
    )
    assert r.returncode == status, r.stdout + r.stderr
    assert "Traceback" not in r.stderr
    line = next(x for x in r.stdout.splitlines() if "MuJoCo's view" in x)
    assert "skipped" in line and why in line
    data = json.loads(report.read_text())
    assert why in data["rendering"]["skipped"] and data["rendering"]["frames"] == 0
    table = _table(rrd)
    assert "/mujoco/view:EncodedImage:blob" not in table.column_names
    summary = next(v for v in table.column("/summary:TextDocument:text").to_pylist() if v)[0]
    assert "MuJoCo's view: skipped" in summary and why in summary
    assert len([v for v in table.column("/world/arm/links:LineStrips2D:strips").to_pylist() if v])
