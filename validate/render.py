"""MuJoCo's own picture of a validated plan: offscreen frames of the forward simulation.

The scene is the one the contact scan uses (:func:`validate.scene.scene_mjcf`: the arm's
capsules and the obstacles' prisms), compiled with what a picture needs and nothing that
changes the physics: a fixed camera, a light, a floor under the prisms, translucent
obstacles, and MuJoCo's contact-point markers.

* **States.** The forward simulation (:class:`validate.forward.Simulation`) is recorded at
  the plan's samples (every 0.1 s for the paper's 10 s motions); a picture wants 30 frames
  per second. Each frame's state is the cubic Hermite interpolant of the simulated positions
  and velocities, which equals MuJoCo's state at every sample and is off by
  O(h^4 max|q''''|) between them (about 1e-8 rad for the paper's motions, far below a
  pixel). Frames are at ``linspace(0, T, F)`` with ``F = min(ceil(fps T) + 1, max_frames)``,
  30 per second and at most 301 by default.
* **Camera.** Orthographic, looking down -z at the arm's plane with x to the right and y up:
  the plane is drawn to scale (``extent / size`` metres per pixel), with no perspective,
  so the image lines up with the planner's drawing beside it and the prisms show as their
  polygons rather than as towers. It is framed exactly like that drawing: the square
  around the planned motion, the simulated tip path, the obstacles and the goal or path,
  with a margin. The camera sits at z = h (h the prisms' height, twice their top), the
  floor at z = -h.
* **Contacts.** ``mj_forward`` runs MuJoCo's collision detection at every frame; the contacts
  it finds are drawn as red markers (``mjVIS_CONTACTPOINT``) and counted. Obstacles are drawn
  translucent so that a link inside one, and its contacts, stay visible.
* **Images.** 480 x 480 pixels, no multisampling (with Mesa's software rasteriser, 4x
  multisampling costs about five times as much per frame), JPEG quality 80 through Pillow:
  about 10 kB a frame, 3 MB of JPEG for a 10 s motion (1.7 MB more in the .rrd file, which
  compresses them further). Rendering is deterministic: the same report gives the same
  bytes.

Policy: a recording gets these frames by default (``armplan run``, ``validate``, ``demo``
and :func:`validate.record`; ``--no-render`` or ``render=False`` turn them off). When no
OpenGL context can be made (see :mod:`validate.offscreen` for how the backend is chosen;
``MUJOCO_GL=off`` disables it), :func:`render_replay` returns a :class:`Rendering` that is
``skipped`` with the reason; the recording is written without the view and says why, and
no exit status changes. After one failure MuJoCo is not asked again in the same process:
MuJoCo 4.0 aborts the process on a second ``mjr_makeContext`` after a failed one.
"""

from __future__ import annotations

import io
import math
import os
import platform
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray
from PIL import Image
from scipy.interpolate import CubicHermiteSpline

from planner import joint_positions

from .mjcf import geom_radius
from .offscreen import DISABLED, backend
from .report import ValidationReport
from .scene import prism_height, scene_mjcf

__all__ = ["PlaneCamera", "Rendering", "frame_times", "render_model", "render_replay"]

Array = NDArray[np.float64]

#: Defaults: frames per second of motion, most frames, image side [px], JPEG quality.
FPS, MAX_FRAMES, SIZE, QUALITY = 30.0, 301, 480, 80

_OBSTACLE_ALPHA = 0.55
_CONTACT_RGBA = (0.9, 0.05, 0.05, 1.0)


def plane_square(report: ValidationReport) -> tuple[Array, float]:
    """The square both views of the plane show (the recording's drawing and MuJoCo's
    picture): its centre (2,) [m] and half side [m], around every joint at every sample, the
    simulated tip, the obstacles' vertices and the path (100 samples) or the goal, 1.1 times
    their largest extent plus twice the link radius on each side."""
    sc, tr = report.scenario, report.trajectory
    pts = [joint_positions(sc.arm, tr.q).reshape(-1, 2), report.simulation.tip]
    pts += [o.vertices for o in sc.obstacles]
    task = sc.task
    if getattr(task, "path", None) is not None:
        pts.append(task.path.samples(100))
    elif getattr(task, "goal", None) is not None:
        pts.append(np.asarray(task.goal)[None])
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    return 0.5 * (lo + hi), 0.55 * float(np.max(hi - lo)) + 2 * sc.arm.link_radius


@dataclass(frozen=True)
class PlaneCamera:
    """The orthographic camera over the arm's plane.

    Attributes:
        center: (2,) the point of the plane at the image's centre [m].
        extent: side of the square of the plane the image shows [m] (MuJoCo's ``fovy`` of an
            orthographic camera: the view's height in length units).
        height: the camera's z [m]. size: image side [px].
    """

    center: Array
    extent: float
    height: float
    size: int

    @classmethod
    def framing(cls, report: ValidationReport, size: int = SIZE) -> PlaneCamera:
        """Framed like the recording's 2-D view: the square around the planned joint
        positions, the simulated tip, the obstacles and the goal or path, 1.1 times the
        largest side plus twice the link radius on each side."""
        center, half = plane_square(report)
        return cls(center, 2.0 * half, prism_height(report.scenario.arm), int(size))

    def as_dict(self) -> dict[str, Any]:
        return {
            "center": [float(x) for x in self.center],
            "extent": self.extent,
            "height": self.height,
            "size": self.size,
            "projection": "orthographic, looking down -z, x right, y up",
        }


@dataclass(frozen=True)
class Rendering:
    """MuJoCo's frames of the forward simulation, or why there are none.

    Attributes:
        times: (F,) frame times [s]. frames: F JPEG images (``size`` x ``size``).
        camera: the camera (None when skipped). backend: MuJoCo's GL backend, in words.
        contact_frames: frames in which MuJoCo found an arm-obstacle contact.
        quality: JPEG quality. render_time: seconds spent in ``mj_forward``, scene update and
            rendering over all frames; encode_time: in JPEG encoding; wall_time: all of it,
            the GL context included [s].
        skipped: why nothing was rendered ("" when frames were).
    """

    times: Array = field(default_factory=lambda: np.zeros(0))
    frames: tuple[bytes, ...] = ()
    camera: PlaneCamera | None = None
    backend: str = ""
    contact_frames: int = 0
    quality: int = QUALITY
    render_time: float = 0.0
    encode_time: float = 0.0
    wall_time: float = 0.0
    skipped: str = ""

    @classmethod
    def skip(cls, reason: str, gl: str = "") -> Rendering:
        return cls(backend=gl, skipped=reason)

    @property
    def bytes(self) -> int:
        """Size of all frames [bytes]."""
        return sum(len(f) for f in self.frames)

    def describe(self) -> str:
        """One line for people: what was rendered and what it cost, or why not."""
        if self.skipped:
            return f"skipped: {self.skipped}"
        F = len(self.frames)
        T = float(self.times[-1]) if F else 0.0
        rate = f", {(F - 1) / T:.3g} per second" if F > 1 and T > 0 else ""
        size = self.camera.size if self.camera else 0
        return (
            f"{F} frames{rate}, {size}x{size} JPEG, {self.bytes / 1e6:.2g} MB, "
            f"{1e3 * self.render_time / max(F, 1):.2g} ms per frame "
            f"({self.wall_time:.2g} s in all), contacts in {self.contact_frames}, "
            f"{self.backend.split(' ')[0]}"
        )

    def as_dict(self) -> dict[str, Any]:
        F = len(self.frames)
        return {
            "skipped": self.skipped or None,
            "backend": self.backend,
            "frames": F,
            "format": "jpeg",
            "quality": self.quality,
            "bytes": self.bytes,
            "contact_frames": self.contact_frames,
            "render_time_per_frame": self.render_time / F if F else None,
            "encode_time_per_frame": self.encode_time / F if F else None,
            "wall_time": self.wall_time,
            "camera": self.camera.as_dict() if self.camera else None,
        }


def frame_times(duration: float, fps: float = FPS, max_frames: int = MAX_FRAMES) -> Array:
    """(F,) frame times [s]: ``linspace(0, T, F)``, ``F = min(ceil(fps T) + 1, max_frames)``
    (at least 2). ``ceil`` of ``fps T`` less a hair, so 10 s at 30 per second is 301 frames."""
    F = min(math.ceil(fps * duration * (1 - 1e-12)) + 1, int(max_frames))
    return np.linspace(0.0, duration, max(F, 2))


def render_model(report: ValidationReport, camera: PlaneCamera) -> mujoco.MjModel:
    """The scene of ``report`` compiled for pictures: its arm and prisms as in
    :func:`validate.scene.scene_mjcf` (and the contact scan's collision tolerances), plus
    the camera ``plane``, a light, a floor that collides with nothing, translucent
    obstacles, red contact markers sized to the links, and an offscreen buffer of the
    image's size."""
    sc = report.scenario
    arm = sc.arm
    spec = mujoco.MjSpec.from_string(scene_mjcf(arm, sc.obstacles))
    spec.option.ccd_tolerance = 1e-12  # as validate.scene.Scene: the same contacts
    spec.option.ccd_iterations = 200
    h, (cx, cy) = camera.height, camera.center
    spec.worldbody.add_camera(
        name="plane",
        pos=[cx, cy, h],
        quat=[1.0, 0.0, 0.0, 0.0],  # looks down -z, image x along +x, image up along +y
        proj=mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC,
        fovy=camera.extent,
    )
    spec.worldbody.add_light(
        name="sun",
        pos=[cx, cy, h],
        dir=[0.3, -0.4, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.55, 0.55, 0.55],
        specular=[0.2, 0.2, 0.2],
        castshadow=False,
    )
    # Names no obstacle geom can have (obstacle names are slugs of letters, digits and _).
    spec.add_material(name="render-floor", specular=0.0, shininess=0.0, reflectance=0.0)
    spec.worldbody.add_geom(
        name="render-floor",
        material="render-floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        pos=[cx, cy, -h],
        size=[camera.extent, camera.extent, camera.extent],
        rgba=[0.78, 0.78, 0.76, 1.0],
        contype=0,
        conaffinity=0,
    )
    for g in spec.geoms:
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            g.rgba[3] = _OBSTACLE_ALPHA
    vis = spec.visual
    vis.global_.offwidth = vis.global_.offheight = camera.size
    vis.quality.offsamples = 0
    vis.headlight.ambient = [0.35, 0.35, 0.35]
    vis.headlight.diffuse = [0.35, 0.35, 0.35]
    vis.headlight.specular = [0.1, 0.1, 0.1]
    vis.rgba.contactpoint = list(_CONTACT_RGBA)
    # Clipping planes relative to the model's extent, set to the camera's height h: the
    # floor, 2 h below the camera, is well inside [0.01 h, 10 h].
    spec.stat.extent = h
    vis.map.znear, vis.map.zfar = 0.01, 10.0
    # Contact markers: cylinders along the contact normal, which lies in the plane, so from
    # above a square of three link radii.
    spec.stat.meansize = geom_radius(arm)
    vis.scale.contactwidth, vis.scale.contactheight = 1.5, 1.5
    return spec.compile()


def simulated_states(report: ValidationReport, times: Array) -> Array:
    """(F, n) joint angles [rad] of the forward simulation at ``times``: the cubic Hermite
    interpolant of its positions and velocities at the samples (module docstring)."""
    sim = report.simulation
    return np.asarray(CubicHermiteSpline(sim.t, sim.q, sim.qd, axis=0)(times), dtype=float)


#: The first failure to make a context, kept: once ``mjr_makeContext`` has failed, MuJoCo
#: 4.0 aborts the process on the next attempt (a static left half-initialised), so there is
#: no second attempt in this process.
_failure: list[str] = []


def _renderer(model: mujoco.MjModel, size: int) -> tuple[mujoco.Renderer | None, str]:
    """MuJoCo's offscreen renderer, or None and why none could be made."""
    gl = os.environ.get("MUJOCO_GL", "").strip().lower()
    if gl in DISABLED:
        return None, f"MUJOCO_GL={gl} turns MuJoCo's rendering off"
    if _failure:
        return None, _failure[0]
    hint = "; headless, set MUJOCO_GL=egl (libegl1) or osmesa (libosmesa6) before importing mujoco"
    if (
        gl in ("", "glfw", "glx")
        and platform.system() == "Linux"
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    ):
        return None, f"MuJoCo's {backend()} backend needs a display and there is none{hint}"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            return mujoco.Renderer(model, size, size), ""
        except Exception as exc:  # the backends raise ImportError, RuntimeError, FatalError
            said = "; ".join(str(w.message) for w in caught[:1])
            text = " ".join(str(exc).split())[:300]
            _failure.append(
                f"no OpenGL context with MuJoCo's {backend()} backend: "
                f"{type(exc).__name__}: {text}{' (' + said + ')' if said else ''}"
                f"{'' if gl else hint}"
            )
            return None, _failure[0]


def render_replay(
    report: ValidationReport,
    *,
    fps: float = FPS,
    max_frames: int = MAX_FRAMES,
    size: int = SIZE,
    quality: int = QUALITY,
) -> Rendering:
    """MuJoCo's frames of the forward simulation of ``report`` (module docstring), or a
    :class:`Rendering` that says why it was skipped."""
    t0 = time.perf_counter()
    camera = PlaneCamera.framing(report, size)
    model = render_model(report, camera)
    renderer, why = _renderer(model, size)
    if renderer is None:
        return Rendering.skip(why, backend())
    data = mujoco.MjData(model)
    arm_geoms = {model.geom(f"link{i + 1}").id for i in range(report.scenario.arm.n)}
    option = mujoco.MjvOption()
    option.flags[mujoco.mjtVisFlag.mjVIS_CONTACTPOINT] = True
    times = frame_times(report.trajectory.duration, fps, max_frames)
    frames, contact_frames, t_render, t_encode = [], 0, 0.0, 0.0
    try:
        for q in simulated_states(report, times):
            t1 = time.perf_counter()
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera="plane", scene_option=option)
            pixels = renderer.render()
            t2 = time.perf_counter()
            buf = io.BytesIO()
            Image.fromarray(pixels).save(buf, format="JPEG", quality=quality)
            frames.append(buf.getvalue())
            t_encode += time.perf_counter() - t2
            t_render += t2 - t1
            contacts = data.contact[: data.ncon]
            contact_frames += any(
                (int(c.geom1) in arm_geoms) != (int(c.geom2) in arm_geoms) for c in contacts
            )
    finally:
        renderer.close()
    times.setflags(write=False)
    return Rendering(
        times,
        tuple(frames),
        camera,
        backend(),
        contact_frames,
        quality,
        t_render,
        t_encode,
        time.perf_counter() - t0,
    )
