"""Rerun recordings of a validated plan: the arm moving among its obstacles, the planned and
simulated tip paths, contact markers, and time-series plots of every joint, with a blueprint
that opens them side by side.

Entities (timeline ``time``, seconds):

* ``world/...`` -- the arm's plane in metres, y up (a transform flips the 2-D view's
  downward y): ``world/obstacles/<name>``, ``world/goal`` or ``world/path`` (static),
  ``world/tip/planned`` and ``world/tip/simulated`` (static paths), ``world/arm/links``,
  ``world/arm/joints``, ``world/arm/tip`` (at every sample), ``world/contacts`` (where
  MuJoCo reports arm-obstacle contacts);
* ``plots/q/joint<i>``, ``plots/qd/...``, ``plots/qdd/...`` [rad, rad/s, rad/s^2];
  ``plots/tau/joint<i>/planned`` and ``.../mujoco`` [N m]; ``plots/power/joint<i>`` and
  ``plots/power/total`` [W]; ``plots/clearance/link<i>`` [m] (with obstacles);
* ``mujoco/view`` -- MuJoCo's own picture of the forward simulation, JPEG frames from
  :func:`validate.render.render_replay` (30 per second of motion), unless rendering is off
  or no OpenGL context could be made (the summary then says why);
* ``summary`` -- the validation report as a Markdown document.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from planner import Check, PlanarArm, joint_positions
from planner.fileio import atomic_path
from planner.spec.task import Task
from planner.world.obstacles import Obstacle

from .render import Rendering, plane_square, render_replay
from .report import PLANNER_RECHECK, ValidationReport

__all__ = ["blueprint", "record", "summary_markdown"]

_JOINT_COLORS = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
]


def _color(i: int) -> tuple[int, int, int]:
    return _JOINT_COLORS[i % len(_JOINT_COLORS)]


def _range(*arrays: np.ndarray) -> tuple[float, float]:
    lo = min(float(np.nanmin(a)) for a in arrays)
    hi = max(float(np.nanmax(a)) for a in arrays)
    pad = 0.08 * (hi - lo) if hi > lo else max(1.0, abs(hi))
    return lo - pad, hi + pad


def blueprint(report: ValidationReport, rendering: Rendering | None = None) -> rrb.Blueprint:
    """The layout: the arm's plane (and MuJoCo's view of it beside it, when ``rendering``
    has frames) with the report under it on the left, the plots in a grid on the right,
    each framed to its data over the whole motion."""
    plots = _plots(report)
    plane: rrb.Container | rrb.View = rrb.Spatial2DView(
        origin="/",
        contents=["/world/**"],
        name="arm (x right, y up) [m]",
        visual_bounds=_plane_bounds(report),
    )
    shares = [2, 3]
    if rendering is not None and rendering.frames:
        view = rrb.Spatial2DView(origin="/mujoco", name="MuJoCo's view: forward simulation")
        plane, shares = rrb.Horizontal(plane, view), [4, 3]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                plane,
                rrb.TextDocumentView(origin="/summary", name="validation"),
                row_shares=[3, 2],
            ),
            rrb.Grid(*plots, grid_columns=2),
            column_shares=shares,
        ),
        rrb.TimePanel(state="collapsed"),
        collapse_panels=True,
    )


def _whole_motion(duration: float) -> rrb.TimeAxis:
    """A time axis showing the motion from 0 to ``duration`` [s]."""
    whole = rrb.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
        end=rrb.TimeRangeBoundary.absolute(seconds=duration),
    )
    return rrb.TimeAxis(view_range=whole)


def _time_series(
    origin: str, name: str, axis_x: rrb.TimeAxis, *data: np.ndarray
) -> rrb.TimeSeriesView:
    """A plot of the entities under ``origin``, its y axis framed to all of ``data``."""
    return rrb.TimeSeriesView(
        origin=origin, name=name, axis_x=axis_x, axis_y=rrb.ScalarAxis(range=_range(*data))
    )


def _plots(report: ValidationReport) -> list[rrb.TimeSeriesView]:
    """The plots of ``plots/...``: q, qd, qdd, torque (planned and MuJoCo's), power per
    joint and total, and clearance per link against the margin when there are obstacles."""
    sc, tr = report.scenario, report.trajectory
    axis_x = _whole_motion(tr.duration)
    power = tr.qd * tr.tau
    plots = [
        _time_series("/plots/q", "q [rad]", axis_x, tr.q),
        _time_series("/plots/qd", "qd [rad/s]", axis_x, tr.qd),
        _time_series("/plots/qdd", "qdd [rad/s^2]", axis_x, tr.qdd),
        _time_series(
            "/plots/tau",
            "torque, planned (thick) and MuJoCo [N m]",
            axis_x,
            tr.tau,
            report.tau_mujoco,
        ),
        _time_series(
            "/plots/power", "power per joint and total [W]", axis_x, power, power.sum(axis=1)
        ),
    ]
    if report.clearance is not None:
        plots.append(
            _time_series(
                "/plots/clearance",
                "clearance per link [m]",
                axis_x,
                report.clearance,
                np.array([sc.options.margin]),
            )
        )
    return plots


def _plane_bounds(report: ValidationReport) -> rrb.VisualBounds2D:
    """The plane's frame: the square MuJoCo's view shows too (:func:`~.render.plane_square`).
    The view's frame is the root's (y down) and the world below it is flipped to y up."""
    c, half = plane_square(report)
    return rrb.VisualBounds2D(
        x_range=(c[0] - half, c[0] + half), y_range=(-(c[1] + half), -(c[1] - half))
    )


def summary_markdown(report: ValidationReport, rendering: Rendering | None = None) -> str:
    """The report as Markdown: the verdict, the plan, one line per check, and what MuJoCo's
    view holds (or why it was skipped)."""
    sc, tr = report.scenario, report.trajectory
    lines = [
        f"# {sc.name}: {report.outcome().verdict}",
        "",
        f"{sc.task.describe()}, {sc.duration:g} s, {sc.arm.n} joints, {tr.basis} basis, "
        f"objective {tr.objective} = {tr.objective_value:.6g}",
        "",
        f"Plan: {'success' if tr.success else 'FAILED'} ({tr.message})",
        "",
        "In MuJoCo:",
        "",
    ]
    ours = [c for c in report.checks if c.name.startswith(PLANNER_RECHECK)]
    lines += [_check_line(c) for c in report.checks if not c.name.startswith(PLANNER_RECHECK)]
    if ours:
        lines += ["", "The planner's own dense re-check, repeated on the file:", ""]
        lines += [_check_line(c) for c in ours]
    e = report.energy
    lines += [
        "",
        f"Work: plan {e['plan_work']:.6g} J, simulation {e['sim_work']:.6g} J "
        f"(absolute {e['plan_abs_work']:.6g} J).",
    ]
    if rendering is not None:
        lines += ["", f"MuJoCo's view: {rendering.describe()}."]
    return "\n".join(lines)


def _check_line(c: Check) -> str:
    text = c.describe()
    return f"- **{text}**" if not c.passed else f"- {text}"


def record(
    report: ValidationReport,
    path: str | os.PathLike[str],
    recording_id: str | None = None,
    *,
    render: bool = True,
    rendering: Rendering | None = None,
) -> Path:
    """Write the recording of ``report`` to ``path`` (.rrd), atomically, with MuJoCo's view
    of it: ``rendering`` if given, else :func:`validate.render.render_replay` unless
    ``render`` is false (then the recording has no view and its summary says so). Its
    recording id is ``recording_id`` (default ``armplan-<file stem>``)."""
    sc = report.scenario
    out = Path(path)
    if rendering is None:
        rendering = render_replay(report) if render else Rendering.skip("rendering turned off")
    with atomic_path(out, suffix=".rrd") as tmp:
        rid = recording_id or f"armplan-{sc.file_stem}"
        rec = rr.RecordingStream("armplan", recording_id=rid)
        rec.save(tmp, default_blueprint=blueprint(report, rendering))
        _log_static(rec, report, rendering)
        _log_motion(rec, report)
        _log_plots(rec, report)
        _log_view(rec, rendering)
        rec.flush()
        rec.disconnect()
    return out


def _marker_radius(arm: PlanarArm) -> float:
    """Size [m] the markers and lines of the arm's plane are drawn to: the link radius, or
    1/500 of the reach for thin links."""
    return max(arm.link_radius, 0.002 * arm.reach)


def _closed(v: np.ndarray) -> np.ndarray:
    return np.vstack([v, v[:1]])


def _log_static(
    rec: rr.RecordingStream, report: ValidationReport, rendering: Rendering | None = None
) -> None:
    """Log what does not move: the plane's y flip, the obstacles, the path or goal, the
    planned and simulated tip paths, and the summary."""
    sc = report.scenario
    r = _marker_radius(sc.arm)
    # Flip y so the plane reads with y up in the 2-D view.
    rec.log("world", rr.Transform3D(mat3x3=[[1, 0, 0], [0, -1, 0], [0, 0, 1]]), static=True)
    _log_obstacles(rec, sc.obstacles, r)
    _log_task(rec, sc.task, r)
    _log_tip_paths(rec, report, r)
    rec.log(
        "summary",
        rr.TextDocument(summary_markdown(report, rendering), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )


def _log_obstacles(rec: rr.RecordingStream, obstacles: tuple[Obstacle, ...], r: float) -> None:
    """Log each obstacle's convex pieces (filled grey) and its outline with its name;
    ``r`` is the marker radius [m]."""
    for o in obstacles:
        rec.log(
            f"world/obstacles/{_entity(o.name)}",
            rr.LineStrips2D(
                [_closed(p) for p in o.pieces],
                colors=[(170, 170, 170)],
                radii=[0.15 * r],
                draw_order=1.0,
            ),
            static=True,
        )
        rec.log(
            f"world/obstacles/{_entity(o.name)}/outline",
            rr.LineStrips2D(
                [_closed(o.vertices)],
                colors=[(90, 90, 90)],
                radii=[0.4 * r],
                labels=[o.name],
                draw_order=2.0,
            ),
            static=True,
        )


def _log_task(rec: rr.RecordingStream, task: Task, r: float) -> None:
    """Log the task's path (400 samples) or goal, whichever it has; ``r`` is the marker
    radius [m]."""
    if getattr(task, "path", None) is not None:
        rec.log(
            "world/path",
            rr.LineStrips2D(
                [task.path.samples(400)], colors=[(0, 160, 0)], radii=[0.5 * r], labels=["path"]
            ),
            static=True,
        )
    elif getattr(task, "goal", None) is not None:
        rec.log(
            "world/goal",
            rr.Points2D([task.goal], colors=[(0, 160, 0)], radii=[2 * r], labels=["goal"]),
            static=True,
        )


def _log_tip_paths(rec: rr.RecordingStream, report: ValidationReport, r: float) -> None:
    """Log the tip's planned path (the trajectory at the report's dense times) and its
    simulated one; ``r`` is the marker radius [m]."""
    q, _, _ = report.trajectory.evaluate(report.dense_t)
    tip = joint_positions(report.scenario.arm, q)[:, -1]
    rec.log(
        "world/tip/planned",
        rr.LineStrips2D([tip], colors=[(30, 90, 200)], radii=[0.35 * r]),
        static=True,
    )
    rec.log(
        "world/tip/simulated",
        rr.LineStrips2D([report.simulation.tip], colors=[(230, 120, 20)], radii=[0.2 * r]),
        static=True,
    )


def _log_motion(rec: rr.RecordingStream, report: ValidationReport) -> None:
    sc, tr = report.scenario, report.trajectory
    r = _marker_radius(sc.arm)
    P = joint_positions(sc.arm, tr.q)  # (N, n + 1, 2)
    link_colors = [_color(i) for i in range(sc.arm.n)]
    for k, t in enumerate(tr.t):
        rec.set_time("time", duration=float(t))
        segments = [P[k, i : i + 2] for i in range(sc.arm.n)]
        rec.log(
            "world/arm/links",
            rr.LineStrips2D(
                segments, colors=link_colors, radii=[sc.arm.link_radius or r], draw_order=10.0
            ),
        )
        rec.log(
            "world/arm/joints",
            rr.Points2D(P[k, :-1], colors=[(20, 20, 20)], radii=[1.2 * r], draw_order=11.0),
        )
        rec.log(
            "world/arm/tip",
            rr.Points2D(P[k, -1:], colors=[(30, 90, 200)], radii=[1.2 * r], draw_order=11.0),
        )
    if report.contacts:
        q, _, _ = tr.evaluate(np.array([c.time for c in report.contacts]))
        Pc = joint_positions(sc.arm, q)
        by_time: dict[float, list[np.ndarray]] = {}
        for c, p in zip(report.contacts, Pc, strict=True):
            by_time.setdefault(c.time, []).append(0.5 * (p[c.link] + p[c.link + 1]))
        for t, pts in sorted(by_time.items()):
            rec.set_time("time", duration=t)
            rec.log(
                "world/contacts",
                rr.Points2D(
                    pts,
                    colors=[(220, 0, 0)],
                    radii=[1.5 * r],
                    labels=["contact"] * len(pts),
                    draw_order=12.0,
                ),
            )


def _log_view(rec: rr.RecordingStream, rendering: Rendering) -> None:
    """MuJoCo's frames, one JPEG per frame time, on the ``time`` timeline."""
    if not rendering.frames:
        return
    rec.send_columns(
        "mujoco/view",
        indexes=[rr.TimeColumn("time", duration=rendering.times)],
        columns=rr.EncodedImage.columns(
            blob=list(rendering.frames), media_type=["image/jpeg"] * len(rendering.frames)
        ),
    )


def _series(
    rec: rr.RecordingStream,
    entity: str,
    t: np.ndarray,
    values: np.ndarray,
    name: str,
    color: tuple[int, int, int],
    width: float = 1.5,
) -> None:
    rec.log(entity, rr.SeriesLines(names=[name], colors=[color], widths=[width]), static=True)
    rec.send_columns(
        entity,
        indexes=[rr.TimeColumn("time", duration=t)],
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
    )


def _log_plots(rec: rr.RecordingStream, report: ValidationReport) -> None:
    sc, tr = report.scenario, report.trajectory
    t = tr.t
    for j in range(sc.arm.n):
        c = _color(j)
        _series(rec, f"plots/q/joint{j + 1}", t, tr.q[:, j], f"q{j + 1}", c)
        _series(rec, f"plots/qd/joint{j + 1}", t, tr.qd[:, j], f"qd{j + 1}", c)
        _series(rec, f"plots/qdd/joint{j + 1}", t, tr.qdd[:, j], f"qdd{j + 1}", c)
        _series(
            rec, f"plots/tau/joint{j + 1}/planned", t, tr.tau[:, j], f"tau{j + 1} planned", c, 3.0
        )
        light = tuple(int(0.5 * x + 127) for x in c)
        _series(
            rec,
            f"plots/tau/joint{j + 1}/mujoco",
            t,
            report.tau_mujoco[:, j],
            f"tau{j + 1} MuJoCo",
            light,
            1.0,
        )  # type: ignore[arg-type]
        _series(rec, f"plots/power/joint{j + 1}", t, tr.qd[:, j] * tr.tau[:, j], f"P{j + 1}", c)
    _series(rec, "plots/power/total", t, np.sum(tr.qd * tr.tau, axis=1), "total", (0, 0, 0), 2.5)
    if report.clearance is not None:
        for i in range(sc.arm.n):
            _series(
                rec,
                f"plots/clearance/link{i + 1}",
                report.dense_t,
                report.clearance[:, i],
                f"link {i + 1}",
                _color(i),
            )
        _series(
            rec,
            "plots/clearance/required",
            report.dense_t,
            np.full(len(report.dense_t), sc.options.margin),
            "required",
            (220, 0, 0),
            1.0,
        )


def _entity(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in name) or "obstacle"
