"""One link of a planar chain in a compiled MuJoCo model, measured in the frame of its
jointed body from the file's local placements (composed body by body, so a length of 0.3 m
in the file is 0.3 m here, not a difference of two world positions): where the next joint
or the tip is, and the link's mass, centre of mass and inertia about its hinge axis.

Tolerances as in :mod:`validate.mjcf_arm` (``TOLERANCE``, 1e-9 relative).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from .mjcf_chain import Fail, Link, name_of

__all__ = ["TOLERANCE", "link_end", "mass_properties", "tip_end"]

Array = NDArray[np.float64]

#: Relative tolerance of every geometric test (lengths relative to the reach).
TOLERANCE = 1e-9


def _in_body(model, top: int, body: int, pos, quat=(1.0, 0.0, 0.0, 0.0)) -> tuple[Array, Array]:
    """The frame ``(pos, quat)`` given in ``body``'s frame, in the frame of ``top`` (an
    ancestor it is welded to at ``qpos0``), composed from the model's local placements:
    exact where the file's numbers are, unlike differences of world positions."""
    p, q = np.array(pos, dtype=float), np.array(quat, dtype=float)
    while body != top:
        bq = np.array(model.body_quat[body], dtype=float)
        rp, nq = np.empty(3), np.empty(4)
        mujoco.mju_rotVecQuat(rp, p, bq)
        mujoco.mju_mulQuat(nq, bq, q)
        p, q = np.array(model.body_pos[body], dtype=float) + rp, nq
        body = int(model.body_parentid[body])
    return p, q


def _rotate(v: Array, quat: Array) -> Array:
    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, np.asarray(v, dtype=float), np.asarray(quat, dtype=float))
    return out


def tip_end(model, last: Link, fail: Fail) -> Array:
    """The far end of the last link in its jointed body's frame [m]: the site 'tip', else
    the end of its capsules' segments farthest from its joint (on a line through it)."""
    top, joint = last.bodies[0], np.array(model.jnt_pos[last.joint], dtype=float)
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
    bname = name_of(model, "body", top)
    if sid >= 0:
        if int(model.site_bodyid[sid]) not in last.bodies:
            raise fail(
                f"site 'tip' is on body {name_of(model, 'body', int(model.site_bodyid[sid]))}, "
                f"not on the last link (body {bname})"
            )
        return _in_body(model, top, int(model.site_bodyid[sid]), model.site_pos[sid])[0]
    best, near, far = None, None, -1.0
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if b not in last.bodies or model.geom_type[g] != mujoco.mjtGeom.mjGEOM_CAPSULE:
            continue
        c, q = _in_body(model, top, b, model.geom_pos[g], model.geom_quat[g])
        z = float(model.geom_size[g, 1]) * _rotate([0.0, 0.0, 1.0], q)
        for end, other in ((c + z, c - z), (c - z, c + z)):
            if (dist := float(np.linalg.norm(end - joint))) > far:
                best, near, far = end, other, dist
    if best is None or near is None:
        raise fail(
            f"body {bname}: the last link's length needs a site named 'tip' or a capsule "
            "along the link"
        )
    line, v = best - joint, near - joint
    off = float(np.linalg.norm(v - np.dot(v, line) / np.dot(line, line) * line))
    if off > TOLERANCE * far:
        raise fail(
            f"body {bname}: the last link's capsule is {off:.3g} m off the line from its joint "
            "to its far end; give the tip as a site named 'tip'"
        )
    return best


def mass_properties(model, link: Link, v: Array, reach: float, fail: Fail):
    """(mass [kg], COM fraction, inertia about the axis through the COM [kg m^2]) of the
    link whose vector from its joint to the next is ``v`` (in its jointed body's frame)."""
    top, bname = link.bodies[0], name_of(model, "body", link.bodies[0])
    length = float(np.linalg.norm(v))
    u = v / length
    m_b = np.array([float(model.body_mass[b]) for b in link.bodies])
    m = float(m_b.sum())
    if not m > 0:
        raise fail(f"body {bname}: the link has no mass")
    frames = [_in_body(model, top, b, model.body_ipos[b], model.body_iquat[b]) for b in link.bodies]
    if len(frames) == 1:
        com = frames[0][0]
    else:
        com = sum(mb * f[0] for mb, f in zip(m_b, frames, strict=True)) / m
    w = com - model.jnt_pos[link.joint]
    r = float(np.dot(w, u))
    off = float(np.linalg.norm(w - r * u))
    if off > TOLERANCE * reach:
        raise fail(
            f"body {bname}: the link's centre of mass is {off:.3g} m off the link's line "
            "(from its joint to the next joint or the tip); the planar model needs it on it"
        )
    if not -TOLERANCE * reach <= r <= length + TOLERANCE * reach:
        raise fail(
            f"body {bname}: the link's centre of mass is {r:.6g} m along the link, outside "
            f"its length {length:.6g} m"
        )
    axis = np.array(model.jnt_axis[link.joint], dtype=float)
    inertia = 0.0
    for b, mb, (cb, qb) in zip(link.bodies, m_b, frames, strict=True):
        a = _rotate(axis, np.array([qb[0], -qb[1], -qb[2], -qb[3]]))  # into the inertia frame
        rho = cb - com
        rho = rho - np.dot(rho, axis) * axis
        inertia += float(np.dot(a * model.body_inertia[b], a)) + mb * float(np.dot(rho, rho))
    return m, min(max(r / length, 0.0), 1.0), inertia


def link_end(model: mujoco.MjModel, link: Link, next_link: Link) -> Array:
    """The next link's joint anchor in ``link``'s jointed body's frame [m]."""
    return _in_body(model, link.bodies[0], next_link.bodies[0], model.jnt_pos[next_link.joint])[0]
