"""Planar arms read from MJCF: a chain of hinge joints about one common axis, compiled by
MuJoCo (so defaults, classes, ``fromto``, ``quat``/``euler``/``axisangle`` orientations and
``ref`` are all honoured) and measured in its reference configuration ``qpos0``.

**The chain.** Its links are found by :mod:`validate.mjcf_chain` (from ``body``, default the
one body under the world whose subtree has joints; a link is a jointed body and the bodies
welded to it). Refused, naming the body or joint: a non-hinge joint (free, ball, slide), two
joints in one body, a branch, what the planner's dynamics do not model (damping, armature,
friction loss, springs, gravity compensation), and here: hinge axes not parallel, a joint or
the tip off the plane through joint 1 perpendicular to its axis, a link of no length, a
centre of mass off its link's line or beyond its ends, a massless link.

**The plane.** Its normal ``a`` is joint 1's axis. Its y axis is ``-g`` projected on the
plane, so gravity acts along -y with magnitude ``|g - (g . a) a|`` (a gravity component
along the axis produces no hinge torque); with no gravity in the plane, y is world y (or z)
projected. x = y x a, so angles count counter-clockwise about ``a``. ``base`` is joint 1's
anchor in these (x, y) coordinates, from the world origin.

**Lengths.** Link i < n: the distance from joint i's anchor to joint i+1's (in the plane, as
the two are). Link n: to the site named ``tip`` on the last link if there is one (it must lie
in the plane), else to the far end of the segment of the last link's capsule that reaches
farthest from joint n (that segment must lie on a line through joint n). The link's line is
the one through joint i and that point. Lengths, centres of mass and inertias are measured
in the link's body frame from the file's local placements (:mod:`validate.mjcf_link`), so a
file's round numbers stay round.

**Mass properties.** ``masses``: the link's bodies' masses; ``com_fractions``: their joint
centre of mass along the line, over the length; ``inertias``: about the axis through it,
``sum_b (a' R_b I_b R_b' a + m_b rho_b^2)`` (``rho_b`` the distance of body b's centre of mass
from that axis). Only the inertia about the axis enters planar motion.

**Angles.** The planner's angle of joint i is ``q_i = s_i (qpos_i - qpos0_i) + delta_i``:
``s_i`` is +1 when the joint's axis is ``a`` and -1 when it is ``-a``; ``delta_i`` the link's
angle relative to the previous one (link 1: to x) at ``qpos0``. :class:`MjcfChain` carries
both. ``q_min``/``q_max`` are the joints' ranges mapped so, only for limited joints (the
others get -inf, inf); ``tau_max`` the least of the joint's ``actuatorfrcrange`` and the sum
over its joint actuators of ``|gear| min(|forcerange|)``, where limited (inf elsewhere).
``link_radius``: the largest radius of the links' capsules.

Tolerances: 1e-9 relative (lengths to the reach, directions absolutely), the validation's
torque tolerance, since the read arm's torques must match MuJoCo's on the file to that. At the
end the read arm's torques are checked against ``mj_inverse`` on the file itself (contacts and
constraints off) at 16 seeded random states: a disagreement above 1e-9 relative is refused.
"""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from planner import PlanarArm, ScenarioError, inverse_dynamics

from .mjcf_chain import Fail, Link, chain_links, joint_limits, name_of
from .mjcf_link import TOLERANCE, link_end, mass_properties, tip_end

__all__ = ["TOLERANCE", "MjcfChain", "read_arm", "read_chain"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class MjcfChain:
    """A planar chain read from MJCF (module docstring).

    Attributes:
        keys: the scenario's ``[arm]`` keys (plain floats and lists; ``limits`` a table).
        bodies, joints: (n,) names of each link's jointed body and of its joint.
        qpos, dofs: (n,) qpos and dof addresses of the joints. signs: (n,) s_i.
            offsets: (n,) [rad]: the planner's angles are ``signs * qpos + offsets``, its
            speeds and accelerations ``signs * qvel``, ``signs * qacc``, its torques
            ``signs * qfrc``.
        axis, x, y: (3,) the plane's normal and in-plane axes in the world frame.
    """

    keys: dict[str, Any]
    bodies: tuple[str, ...]
    joints: tuple[str, ...]
    qpos: NDArray[np.int64]
    dofs: NDArray[np.int64]
    signs: Array
    offsets: Array
    axis: Array
    x: Array
    y: Array

    def planner_angles(self, qpos: Array) -> Array:
        """(..., n) planner angles [rad] of MuJoCo joint positions (..., n) of the chain."""
        return self.signs * np.asarray(qpos, dtype=float) + self.offsets


def read_arm(path: str | os.PathLike[str], body: str | None = None) -> dict[str, Any]:
    """The ``[arm]`` keys of the planar chain in the MJCF file ``path`` (module docstring);
    raises :class:`planner.ScenarioError` naming the body or joint it refuses."""
    return read_chain(path, body).keys


def read_chain(path: str | os.PathLike[str], body: str | None = None) -> MjcfChain:
    """The chain of :func:`read_arm` with its joint mapping and plane."""
    where = f"arm.mjcf {os.fspath(path)}"

    def fail(text: str) -> ScenarioError:
        return ScenarioError(f"{where}: {text}")

    if not os.path.isfile(path):
        raise fail("no such file")
    try:
        model = mujoco.MjModel.from_xml_path(os.fspath(path))
    except Exception as exc:  # MuJoCo reports XML and compile errors as ValueError
        raise fail(f"MuJoCo cannot load it: {' '.join(str(exc).split())}") from None
    links = chain_links(model, body, fail)
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_kinematics(model, data)
    chain = _measure(model, data, links, fail)
    _agree_with_mujoco(model, chain, fail)
    return chain


def _unit(v: Array) -> Array:
    return v / np.linalg.norm(v)


def _plane(model: mujoco.MjModel, axis: Array) -> tuple[Array, Array, float]:
    """(x, y, gravity): y along gravity's in-plane part reversed, x = y x axis."""
    off = bool(model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    g = np.zeros(3) if off else np.array(model.opt.gravity, dtype=float)
    g_plane = g - np.dot(g, axis) * axis
    gravity = float(np.linalg.norm(g_plane))
    if gravity > TOLERANCE * max(1.0, float(np.linalg.norm(g))):
        y = -g_plane / gravity
    else:
        gravity = 0.0
        ref = np.array([0.0, 1.0, 0.0]) if abs(axis[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
        y = _unit(ref - np.dot(ref, axis) * axis)
    return np.cross(y, axis), y, gravity


def _signs(model, data, links: list[Link], fail: Fail) -> tuple[Array, Array]:
    """(axis, signs): joint 1's axis, and +-1 per joint as its axis is +-axis."""
    axes = np.array([_unit(np.array(data.xaxis[link.joint])) for link in links])
    axis = axes[0]
    signs = np.ones(len(links))
    for i, link in enumerate(links[1:], start=1):
        if np.linalg.norm(np.cross(axes[i], axis)) > TOLERANCE:
            raise fail(
                f"body {name_of(model, 'body', link.bodies[0])}: joint "
                f"{name_of(model, 'joint', link.joint)} turns about "
                f"{np.round(axes[i], 9).tolist()}, not parallel to joint "
                f"{name_of(model, 'joint', links[0].joint)}'s axis "
                f"{np.round(axis, 9).tolist()}; the chain is not planar"
            )
        signs[i] = 1.0 if np.dot(axes[i], axis) > 0 else -1.0
    return axis, signs


def _measure(
    model: mujoco.MjModel, data: mujoco.MjData, links: list[Link], fail: Fail
) -> MjcfChain:
    """The chain of ``links`` as MuJoCo places it at qpos0 (``data`` after
    ``mj_kinematics``): its plane, joint mapping and ``[arm]`` keys; raises ``fail`` when a
    link has no length or the chain is not planar."""
    axis, signs = _signs(model, data, links, fail)
    x, y, gravity = _plane(model, axis)
    v, tip_local = _link_vectors(model, links, fail)
    lengths = np.linalg.norm(v, axis=1)
    reach = float(np.sum(lengths))
    _check_lengths(model, links, lengths, reach, fail)
    rot = [np.array(data.xmat[link.bodies[0]]).reshape(3, 3) for link in links]
    points = _chain_points(data, links, rot, tip_local)
    _check_planar(model, links, points, axis, reach, fail)
    joints = [link.joint for link in links]
    qpos = np.asarray(model.jnt_qposadr[joints], dtype=np.int64)
    offsets = _angle_offsets(model, rot, v, lengths, x, y, signs, qpos)
    keys: dict[str, Any] = {
        "lengths": lengths.tolist(),
        **_mass_keys(model, links, v, reach, fail),
        "gravity": gravity,
        "base": [float(np.dot(points[0], x)), float(np.dot(points[0], y))],
    }
    radius = _link_radius(model, links)
    if radius is not None:
        keys["link_radius"] = radius
    limits = joint_limits(model, links, signs, offsets)
    if limits:
        keys["limits"] = limits
    return MjcfChain(
        keys,
        tuple(name_of(model, "body", link.bodies[0]).strip("'") for link in links),
        tuple(name_of(model, "joint", j).strip("'") for j in joints),
        qpos,
        np.asarray(model.jnt_dofadr[joints], dtype=np.int64),
        signs,
        offsets,
        axis,
        x,
        y,
    )


def _link_vectors(model: mujoco.MjModel, links: list[Link], fail: Fail) -> tuple[Array, Array]:
    """(v, tip): (n, 3) each link's vector from its joint to the next joint (or the tip),
    and (3,) the tip, each in its link's jointed body's frame [m]."""
    ends = [link_end(model, a, b) for a, b in itertools.pairwise(links)]
    ends.append(tip_end(model, links[-1], fail))
    v = np.array([e - model.jnt_pos[link.joint] for e, link in zip(ends, links, strict=True)])
    return v, ends[-1]


def _check_lengths(
    model: mujoco.MjModel, links: list[Link], lengths: Array, reach: float, fail: Fail
) -> None:
    """Refuse a link whose length (of ``lengths``, (n,) [m]) is not above ``TOLERANCE``
    times the chain's ``reach`` [m]."""
    for i, link in enumerate(links):
        if not lengths[i] > TOLERANCE * reach:
            raise fail(
                f"body {name_of(model, 'body', link.bodies[0])}: the link has no length (the "
                "next joint or the tip is on its joint)"
            )


def _chain_points(data: mujoco.MjData, links: list[Link], rot: list[Array], tip: Array) -> Array:
    """(n + 1, 3) the joints' anchors and the tip in the world frame [m]; ``rot`` holds the
    (3, 3) world orientation of each link's jointed body, ``tip`` is in the last one's frame."""
    world_tip = np.array(data.xpos[links[-1].bodies[0]]) + rot[-1] @ tip
    return np.vstack([[data.xanchor[link.joint] for link in links], world_tip])


def _check_planar(
    model: mujoco.MjModel,
    links: list[Link],
    points: Array,
    axis: Array,
    reach: float,
    fail: Fail,
) -> None:
    """Refuse a chain whose ``points`` ((n + 1, 3) joints and tip [m]) are not all on the
    plane through joint 1 perpendicular to ``axis``, within ``TOLERANCE`` times ``reach``."""
    n = len(links)
    level = float(np.dot(points[0], axis))
    for i, p in enumerate(points):
        off = float(np.dot(p, axis)) - level
        if abs(off) > TOLERANCE * reach:
            what = f"joint {name_of(model, 'joint', links[i].joint)}" if i < n else "its tip"
            first = name_of(model, "joint", links[0].joint)
            raise fail(
                f"body {name_of(model, 'body', links[min(i, n - 1)].bodies[0])}: {what} is "
                f"{off:.3g} m off the plane through joint {first} perpendicular to its axis; "
                "the chain is not planar"
            )


def _angle_offsets(
    model: mujoco.MjModel,
    rot: list[Array],
    v: Array,
    lengths: Array,
    x: Array,
    y: Array,
    signs: Array,
    qpos: NDArray[np.int64],
) -> Array:
    """(n,) offsets [rad] such that the planner's relative angles are ``signs * qpos +
    offsets``: the relative link angles in the plane (x, y) at qpos0, less ``signs`` times
    qpos0. ``v`` (n, 3) are the link vectors in their bodies' frames, ``rot`` those bodies'
    (3, 3) world orientations, ``qpos`` the joints' qpos addresses."""
    u = np.array([R @ vi for R, vi in zip(rot, v, strict=True)]) / lengths[:, None]
    phi = np.arctan2(u @ y, u @ x)  # absolute link angles at qpos0
    delta = (np.diff(np.concatenate([[0.0], phi])) + np.pi) % (2 * np.pi) - np.pi
    return delta - signs * model.qpos0[qpos]


def _mass_keys(
    model: mujoco.MjModel, links: list[Link], v: Array, reach: float, fail: Fail
) -> dict[str, list[float]]:
    """The ``masses`` [kg], ``com_fractions`` and ``inertias`` [kg m^2] keys of ``links``,
    whose vectors are ``v`` ((n, 3) [m], in their bodies' frames)."""
    props = [mass_properties(model, link, v[i], reach, fail) for i, link in enumerate(links)]
    return {
        "masses": [float(p[0]) for p in props],
        "com_fractions": [float(p[1]) for p in props],
        "inertias": [float(p[2]) for p in props],
    }


def _link_radius(model: mujoco.MjModel, links: list[Link]) -> float | None:
    """The largest radius [m] of the capsules on the chain's bodies, None without any."""
    members = {b for link in links for b in link.bodies}
    radii = [
        float(model.geom_size[g, 0])
        for g in range(model.ngeom)
        if int(model.geom_bodyid[g]) in members
        and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
    ]
    return max(radii) if radii else None


def _agree_with_mujoco(model: mujoco.MjModel, chain: MjcfChain, fail) -> None:
    """The read arm's torques against ``mj_inverse`` on the file (contacts and constraints
    off: the planner's arm moves freely) at 16 seeded random states; the model is the
    reader's own copy, so its flags may change."""
    try:
        arm = PlanarArm(**{k: v for k, v in chain.keys.items() if k != "limits"})
    except Exception as exc:
        raise fail(str(exc)) from None
    model.opt.disableflags |= (
        mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_CONTACT
    )
    data = mujoco.MjData(model)
    rng = np.random.default_rng(2018)
    shape = (16, arm.n)
    q, qd = rng.uniform(-np.pi, np.pi, shape), rng.uniform(-2.0, 2.0, shape)
    qdd = rng.uniform(-5.0, 5.0, shape)
    tau = inverse_dynamics(arm, chain.planner_angles(q), chain.signs * qd, chain.signs * qdd)
    worst = 0.0
    for k in range(len(q)):
        data.qpos[:] = model.qpos0
        data.qvel[:] = data.qacc[:] = 0.0
        data.qpos[chain.qpos] = q[k]
        data.qvel[chain.dofs] = qd[k]
        data.qacc[chain.dofs] = qdd[k]
        mujoco.mj_inverse(model, data)
        theirs = chain.signs * data.qfrc_inverse[chain.dofs]
        scale = max(1.0, float(np.max(np.abs(tau[k]))))
        worst = max(worst, float(np.max(np.abs(theirs - tau[k]))) / scale)
    if not worst <= TOLERANCE:
        raise fail(
            f"the planar model read from it disagrees with mj_inverse on the file by {worst:.3g} "
            f"relative (tolerance {TOLERANCE:g}): the file has dynamics the planner does not "
            "model (fluid forces, coupled joints, other moving bodies?)"
        )
