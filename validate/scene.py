"""MuJoCo scenes: the arm with its obstacles as prisms.

Each obstacle's convex pieces are extruded along z across the arm's plane into prisms, built
as triangle meshes by trimesh (the convex hull of the piece's vertices at z = -h/2 and
z = +h/2; a convex piece's prism is exactly that hull) and placed as static mesh geoms. Links
collide with obstacles and not with each other (see :mod:`validate.mjcf`). MuJoCo collides
meshes through their convex hulls, which is why pieces, not whole non-convex polygons, become
geoms.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray

from planner import PlanarArm
from planner.world.obstacles import Obstacle

from .mjcf import arm_mjcf

__all__ = ["Scene", "prism_height", "prism_mesh", "scene_mjcf"]


def prism_height(arm: PlanarArm) -> float:
    """Height [m] of the obstacle prisms: 2 (reach + 2 r). The links lie in z = 0, so the
    half-height exceeds any in-plane penetration a link can reach, and MuJoCo's penetration
    depth (the least 3-D translation) is the planner's in-plane one, not an escape along z."""
    return 2.0 * (arm.reach + 2.0 * arm.link_radius)


def prism_mesh(
    vertices: NDArray[np.float64], height: float
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """(vertices (V, 3), faces (F, 3)) of the convex polygon ``vertices`` (K, 2) [m] extruded
    to z in [-height/2, height/2], outward-facing triangles."""
    v = np.asarray(vertices, dtype=float)
    h = 0.5 * height
    pts = np.vstack([np.c_[v, np.full(len(v), -h)], np.c_[v, np.full(len(v), h)]])
    mesh = trimesh.convex.convex_hull(pts)
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", text).strip("_") or "obstacle"


def _piece_names(obstacles: Sequence[Obstacle]) -> list[tuple[str, int]]:
    """(geom name, obstacle index) of every convex piece, unique names."""
    out, used = [], set()
    for i, o in enumerate(obstacles):
        for j in range(len(o.pieces)):
            base = f"{_slug(o.name)}_{j}" if len(o.pieces) > 1 else _slug(o.name)
            name, k = base, 1
            while name in used:
                k += 1
                name = f"{base}_{k}"
            used.add(name)
            out.append((name, i))
    return out


def scene_mjcf(
    arm: PlanarArm,
    obstacles: Sequence[Obstacle],
    model_name: str = "scene",
    comment: str | None = None,
) -> str:
    """The MJCF text of the arm and its obstacle prisms (meshes written inline)."""
    height = prism_height(arm)
    meshes = []
    pieces = [p for o in obstacles for p in o.pieces]
    for (name, _), piece in zip(_piece_names(obstacles), pieces, strict=True):
        verts, faces = prism_mesh(piece, height)
        meshes.append((name, verts, faces))
    return arm_mjcf(arm, model_name=model_name, obstacles=meshes, comment=comment)


@dataclass
class Scene:
    """A compiled scene with the bookkeeping to read contacts and distances per link and
    obstacle.

    Attributes:
        model, data: MuJoCo's. link_geoms: (n,) geom id of each link's capsule.
        piece_geoms: geom id of each convex piece; piece_obstacle: its obstacle index.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    link_geoms: NDArray[np.int64]
    piece_geoms: NDArray[np.int64]
    piece_obstacle: NDArray[np.int64]

    @classmethod
    def build(cls, arm: PlanarArm, obstacles: Sequence[Obstacle]) -> Scene:
        spec = mujoco.MjSpec.from_string(scene_mjcf(arm, obstacles))
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
        # Tight convex-collision tolerances: the distances are compared with the planner's.
        spec.option.ccd_tolerance = 1e-12
        spec.option.ccd_iterations = 200
        model = spec.compile()
        data = mujoco.MjData(model)
        links = np.array([model.geom(f"link{i + 1}").id for i in range(arm.n)])
        names = _piece_names(obstacles)
        pieces = np.array([model.geom(name).id for name, _ in names], dtype=np.int64)
        owner = np.array([i for _, i in names], dtype=np.int64)
        return cls(model, data, links, pieces, owner)
