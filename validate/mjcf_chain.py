"""The links of a planar chain in a compiled MuJoCo model, and the refusal of anything that
is not one: which bodies make each link, each link's one hinge joint, and what the
planner's rigid-body dynamics cannot represent. :mod:`validate.mjcf_arm` measures them.

A link is a body with exactly one joint, a hinge, together with the bodies welded to it
(descendants without joints, reached without crossing a jointed body); the link's one child
link, if any, is the next. The chain starts at a named body or, by default, at the one body
under the world whose subtree has joints (jointless bodies above its first joint are the
fixed base). Also here: the joints' ranges and torque bounds as the planner's limits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from planner import ScenarioError

__all__ = ["Link", "chain_links", "joint_actuators", "joint_limits", "name_of", "tau_max"]

Fail = Callable[[str], ScenarioError]
Array = NDArray[np.float64]

_KINDS = {
    int(mujoco.mjtJoint.mjJNT_FREE): "a free",
    int(mujoco.mjtJoint.mjJNT_BALL): "a ball",
    int(mujoco.mjtJoint.mjJNT_SLIDE): "a slide",
}


@dataclass(frozen=True)
class Link:
    """A link: its bodies (the jointed one first) and its hinge joint's id."""

    bodies: tuple[int, ...]
    joint: int


def name_of(model: mujoco.MjModel, kind: str, i: int) -> str:
    """``'name'`` of object ``i`` of ``kind`` (body, joint, site, actuator), or ``#i``."""
    name = mujoco.mj_id2name(model, getattr(mujoco.mjtObj, f"mjOBJ_{kind.upper()}"), i)
    return f"'{name}'" if name else f"#{i}"


def _children(model: mujoco.MjModel) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {b: [] for b in range(model.nbody)}
    for b in range(1, model.nbody):
        out[int(model.body_parentid[b])].append(b)
    return out


def _root(model: mujoco.MjModel, body: str | None, has: np.ndarray, children, fail: Fail) -> int:
    if body is not None:
        root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        if root < 0:
            names = ", ".join(name_of(model, "body", b) for b in range(1, model.nbody))
            raise fail(f"no body '{body}'; its bodies are {names}")
    else:
        tops = [b for b in children[0] if has[b]]
        if len(tops) != 1:
            what = ", ".join(name_of(model, "body", b) for b in tops) or "none"
            raise fail(
                f"{len(tops)} bodies under the world carry joints ({what}); name the chain's "
                "root body with arm.body"
            )
        root = tops[0]
    while model.body_jntnum[root] == 0:  # a jointless mount is part of the fixed base
        below = [c for c in children[root] if has[c]]
        if len(below) != 1:
            raise fail(
                f"body {name_of(model, 'body', root)} has no joint and "
                f"{len(below)} jointed subtrees below it; name the chain's root with arm.body"
            )
        root = below[0]
    return root


def chain_links(model: mujoco.MjModel, body: str | None, fail: Fail) -> list[Link]:
    """The chain's links from its root (module docstring); raises ``fail(...)`` naming the
    body or joint of a branch, a non-hinge joint, two joints in a body, or unmodelled
    dynamics."""
    has = model.body_jntnum > 0
    for b in range(model.nbody - 1, 0, -1):  # a child's id is larger than its parent's
        has[model.body_parentid[b]] |= has[b]
    children = _children(model)
    b = _root(model, body, has, children, fail)
    links = []
    while True:
        members, below, queue = [b], [], list(children[b])
        while queue:
            c = queue.pop(0)
            if model.body_jntnum[c] > 0:
                below.append(c)
            else:
                members.append(c)
                queue.extend(children[c])
        links.append(Link(tuple(members), _hinge(model, b, fail)))
        _check_dynamics(model, links[-1], fail)
        if len(below) > 1:
            names = " and ".join(name_of(model, "body", c) for c in below)
            raise fail(
                f"body {name_of(model, 'body', b)}: the chain branches ({names} both carry "
                "joints); a planar chain has one child link per link"
            )
        if not below:
            return links
        b = below[0]


def _hinge(model: mujoco.MjModel, b: int, fail: Fail) -> int:
    count, first = int(model.body_jntnum[b]), int(model.body_jntadr[b])
    if count != 1:
        names = ", ".join(name_of(model, "joint", first + k) for k in range(count))
        raise fail(
            f"body {name_of(model, 'body', b)} has {count} joints ({names}); a planar chain "
            "has one hinge per link"
        )
    kind = int(model.jnt_type[first])
    if kind != mujoco.mjtJoint.mjJNT_HINGE:
        raise fail(
            f"body {name_of(model, 'body', b)}: joint {name_of(model, 'joint', first)} is "
            f"{_KINDS[kind]} joint; only hinge joints about one common axis are supported"
        )
    return first


def joint_actuators(model: mujoco.MjModel, j: int) -> np.ndarray:
    """Ids of the actuators that drive joint ``j`` directly."""
    return np.flatnonzero(
        (model.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT) & (model.actuator_trnid[:, 0] == j)
    )


def _check_dynamics(model: mujoco.MjModel, link: Link, fail: Fail) -> None:
    """Refuse, naming it, what the planner's rigid-body dynamics do not have."""
    j = link.joint
    dof = int(model.jnt_dofadr[j])
    where = f"body {name_of(model, 'body', link.bodies[0])}: joint {name_of(model, 'joint', j)}"
    extras = [
        ("damping", model.dof_damping[dof]),
        ("armature", model.dof_armature[dof]),
        ("frictionloss", model.dof_frictionloss[dof]),
        ("stiffness", model.jnt_stiffness[j]),
    ]
    for a in joint_actuators(model, j):
        act = f"its actuator {name_of(model, 'actuator', int(a))}"
        extras += [
            (f"{act} damping", model.actuator_damping[a]),
            (f"{act} armature", model.actuator_armature[a]),
        ]
    for what, value in extras:
        if float(value) != 0.0:
            raise fail(
                f"{where} has {what} {float(value):.6g}; the planner's dynamics have no "
                "damping, armature, friction loss or springs"
            )
    for b in link.bodies:
        if float(model.body_gravcomp[b]) != 0.0:
            raise fail(
                f"body {name_of(model, 'body', b)} has gravcomp "
                f"{float(model.body_gravcomp[b]):.6g}; the planner's dynamics have no gravity "
                "compensation"
            )


def joint_limits(
    model: mujoco.MjModel, links: list[Link], signs: Array, offsets: Array
) -> dict[str, list[float]]:
    """``q_min``/``q_max`` in the planner's angles ``signs * qpos + offsets`` where a joint
    is limited (-inf, inf for the others; none when no joint is), ``tau_max`` where any
    joint's torque is bounded (:func:`tau_max`)."""
    out: dict[str, list[float]] = {}
    joints = [link.joint for link in links]
    if any(model.jnt_limited[j] for j in joints):
        lo, hi = [], []
        for j, s, o in zip(joints, signs, offsets, strict=True):
            a, b = (
                (s * np.asarray(model.jnt_range[j]) + o)
                if model.jnt_limited[j]
                else (-np.inf, np.inf)
            )
            lo.append(float(min(a, b)))
            hi.append(float(max(a, b)))
        out["q_min"], out["q_max"] = lo, hi
    tau = [tau_max(model, j) for j in joints]
    if any(np.isfinite(tau)):
        out["tau_max"] = tau
    return out


def tau_max(model: mujoco.MjModel, j: int) -> float:
    """The joint's ``actuatorfrcrange`` and its actuators' ``|gear| forcerange`` summed,
    the least of them (symmetric: the smaller side); inf where nothing bounds it."""
    bound = np.inf
    if model.jnt_actfrclimited[j]:
        bound = float(np.min(np.abs(model.jnt_actfrcrange[j])))
    acts = joint_actuators(model, j)
    if acts.size and all(model.actuator_forcelimited[a] for a in acts):
        total = sum(
            abs(float(model.actuator_gear[a, 0]))
            * float(np.min(np.abs(model.actuator_forcerange[a])))
            for a in acts
        )
        bound = min(bound, total)
    return float(bound)
