"""MJCF text of a :class:`planner.PlanarArm` (and, for scenes, its obstacles).

The XML is written here rather than by ``MjSpec.to_xml`` because MuJoCo's writer rounds
floats to six significant digits; every number below is written as ``repr(float(x))`` so
that the file reproduces the planner's parameters bit for bit. :mod:`validate.model` loads
this text into an ``MjSpec`` and compiles it.

Model conventions (shared with the planner): hinge joints about +z at each body's origin,
link i along the body's +x axis, an explicit ``<inertial>`` at the COM with the planner's mass
and inertia, massless capsule geoms of the link radius (``inertiafromgeom="false"``), a
``tip`` site at the end of the last link, gravity ``(0, -g, 0)``, Euler integration, and no
damping, armature or friction loss. Links collide with obstacles, never with each other.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from planner import PlanarArm

__all__ = ["MIN_INERTIA", "arm_mjcf", "geom_radius", "link_names"]

#: Floor for an inertia component [kg m^2]. MuJoCo refuses moving bodies whose principal
#: inertias are below mjMINVAL (1e-15); a link given zero inertia about its COM (a point mass)
#: gets this instead, which changes no torque by more than 1e-12 N m per rad/s^2.
MIN_INERTIA = 1e-12

#: Contact bits: links (type 1, affinity 0) touch obstacles (type 0, affinity 1) only.
LINK_CONTACT = {"contype": "1", "conaffinity": "0"}
OBSTACLE_CONTACT = {"contype": "0", "conaffinity": "1"}


def f(x: float) -> str:
    """A float written so that it parses back to the same double."""
    return repr(float(x))


def v(xs: ArrayLike) -> str:
    """A vector of floats as MJCF expects: space separated, round-trip exact."""
    return " ".join(f(x) for x in np.asarray(xs, dtype=float).reshape(-1))


def geom_radius(arm: PlanarArm) -> float:
    """Radius [m] of the links' capsule geoms: the arm's ``link_radius``, or 1e-3 of the
    shortest link when that is zero (MuJoCo capsules need a positive radius)."""
    return arm.link_radius if arm.link_radius > 0 else 1e-3 * float(np.min(arm.lengths))


def link_names(arm: PlanarArm) -> list[str]:
    """Body, joint and geom name stem of each link: ``link1``, ``link2``, ..."""
    return [f"link{i + 1}" for i in range(arm.n)]


def arm_mjcf(
    arm: PlanarArm,
    *,
    model_name: str = "armplan_arm",
    obstacles: Iterable[tuple[str, np.ndarray, np.ndarray]] = (),
    comment: str | None = None,
) -> str:
    """The MJCF document of ``arm``, with optional obstacle meshes.

    Args:
        arm: the arm.
        model_name: the ``<mujoco model=...>`` name.
        obstacles: ``(name, vertices (V, 3), faces (F, 3))`` triangle meshes [m], each added
            as a mesh asset and a static geom of the same name in the world body.
        comment: text put in an XML comment at the top (where the numbers come from).

    Returns:
        The XML text (UTF-8, indented, ending in a newline).
    """
    root = ET.Element("mujoco", model=model_name)
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    ET.SubElement(root, "option", gravity=v([0.0, -arm.gravity, 0.0]), integrator="Euler")
    default = ET.SubElement(root, "default")
    ET.SubElement(
        default, "joint", type="hinge", axis="0 0 1", damping="0", armature="0", frictionloss="0"
    )
    ET.SubElement(default, "geom", condim="3", **LINK_CONTACT)
    meshes = list(obstacles)
    world = ET.Element("worldbody")
    if meshes:
        _add_obstacles(root, world, meshes)
    root.append(world)
    _add_links(world, arm)
    ET.indent(root, space="  ")
    text = ET.tostring(root, encoding="unicode")
    head = f"<!-- {_escape_comment(comment)} -->\n" if comment else ""
    return head + text + "\n"


def _add_obstacles(
    root: ET.Element, world: ET.Element, meshes: list[tuple[str, np.ndarray, np.ndarray]]
) -> None:
    """Each mesh as an asset and a static geom of the world body."""
    asset = ET.SubElement(root, "asset")
    for name, verts, faces in meshes:
        ET.SubElement(
            asset,
            "mesh",
            name=name,
            vertex=v(verts),
            face=" ".join(str(int(i)) for i in np.asarray(faces).reshape(-1)),
        )
    for name, _, _ in meshes:
        ET.SubElement(
            world,
            "geom",
            name=name,
            type="mesh",
            mesh=name,
            rgba="0.55 0.55 0.6 1",
            **OBSTACLE_CONTACT,
        )


def _add_links(world: ET.Element, arm: PlanarArm) -> None:
    """The chain of link bodies, each with its hinge, inertial and capsule, and the tip site."""
    parent = world
    radius = geom_radius(arm)
    for i, name in enumerate(link_names(arm)):
        pos = [arm.base[0], arm.base[1], 0.0] if i == 0 else [arm.lengths[i - 1], 0.0, 0.0]
        body = ET.SubElement(parent, "body", name=name, pos=v(pos))
        ET.SubElement(body, "joint", name=f"joint{i + 1}")
        inertia = max(float(arm.inertias[i]), MIN_INERTIA)
        ET.SubElement(
            body,
            "inertial",
            pos=v([arm.com_distances[i], 0.0, 0.0]),
            mass=f(arm.masses[i]),
            diaginertia=v([inertia, inertia, inertia]),
        )
        ET.SubElement(
            body,
            "geom",
            name=name,
            type="capsule",
            fromto=v([0.0, 0.0, 0.0, arm.lengths[i], 0.0, 0.0]),
            size=f(radius),
            mass="0",
            rgba=_link_rgba(i, arm.n),
        )
        parent = body
    ET.SubElement(parent, "site", name="tip", pos=v([arm.lengths[-1], 0.0, 0.0]), size=f(radius))


def _link_rgba(i: int, n: int) -> str:
    shade = 0.25 + 0.5 * (i / max(1, n - 1))
    return " ".join(f"{c:.3g}" for c in (0.1, shade, 0.85 - 0.4 * shade, 1.0))


def _escape_comment(text: str) -> str:
    return text.replace("--", "- -")
