"""The planar serial arm: immutable, validated parameters shared by every part of armplan.

Conventions (every module relies on them):

* n revolute joints about +z; joint 1 sits at ``base``. Link i has length ``l_i`` [m],
  mass ``m_i`` [kg], its centre of mass at ``r_i = com_fraction_i * l_i`` [m] from joint i
  along the link, and rotational inertia ``I_i`` [kg m^2] about its COM (default: a uniform
  rod, ``m_i l_i^2 / 12``).
* Joint angles q [rad] are relative; link i's absolute angle is
  ``phi_i = q_1 + ... + q_i``, measured from +x.
* Gravity ``g`` [m/s^2] acts along -y (the arm moves in a vertical plane).
* The tip is the far end of link n.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._coerce import (
    each_nonnegative,
    each_positive,
    fmt,
    readonly,
    real_number,
    real_vector,
    require,
)
from ..errors import ArmError
from ..ranges import LIMITS, check_range

__all__ = ["JointLimits", "PlanarArm", "paper_arm"]

_LIMIT_FIELDS = ("q_min", "q_max", "qd_max", "qdd_max", "tau_max")


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Per-joint bounds, each a length-n array or ``None`` (no bound of that kind).

    ``q_min``/``q_max`` [rad] bound q; ``qd_max`` [rad/s], ``qdd_max`` [rad/s^2] and
    ``tau_max`` [N m] bound ``|qd|``, ``|qdd|`` and ``|tau|``. An entry may be infinite
    (that joint is unbounded); NaN is refused. Bounds are enforced at the plan's samples
    and re-checked on a denser grid.
    """

    q_min: NDArray[np.float64] | None = None
    q_max: NDArray[np.float64] | None = None
    qd_max: NDArray[np.float64] | None = None
    qdd_max: NDArray[np.float64] | None = None
    tau_max: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        for name in _LIMIT_FIELDS:
            value = getattr(self, name)
            if value is None:
                continue
            key = f"arm.limits.{name}"
            a = real_vector(value, key, ArmError, allow_inf=True)
            if name.endswith("_max") and name != "q_max":
                each_positive(a, key, ArmError)
            # An infinite entry means "no bound"; finite ones must be sane.
            for i, x in enumerate(a):
                if np.isfinite(x):
                    check_range(f"{key}[]", x, ArmError, f"{key}[{i}]")
            object.__setattr__(self, name, readonly(a))
        if self.q_min is not None and self.q_max is not None:
            require(
                len(self.q_min) == len(self.q_max),
                ArmError,
                f"arm.limits.q_min and arm.limits.q_max must have the same length, "
                f"got {len(self.q_min)} and {len(self.q_max)}",
            )
            for i, (lo, hi) in enumerate(zip(self.q_min, self.q_max, strict=True)):
                require(
                    lo < hi,
                    ArmError,
                    f"arm.limits.q_min[{i}] must be < arm.limits.q_max[{i}], "
                    f"got {fmt(lo)} and {fmt(hi)}",
                )

    def _check_length(self, n: int) -> None:
        for name in _LIMIT_FIELDS:
            a = getattr(self, name)
            require(
                a is None or len(a) == n,
                ArmError,
                f"arm.limits.{name} must have {n} entries (one per joint), "
                f"got {0 if a is None else len(a)}",
            )

    def as_dict(self) -> dict[str, list[float]]:
        """The bounds that are set, as plain lists (for reports and files)."""
        return {
            k: [float(x) for x in getattr(self, k)]
            for k in _LIMIT_FIELDS
            if getattr(self, k) is not None
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, JointLimits):
            return NotImplemented
        return all(_same(getattr(self, k), getattr(other, k)) for k in _LIMIT_FIELDS)

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class PlanarArm:
    """A planar serial arm of n revolute joints (see the module docstring for conventions).

    Arrays are stored as read-only float64 copies; derived quantities (COM distances, the
    coupling matrix of the kinetic energy, ...) are computed once and cached.

    Args:
        lengths: (n,) link lengths [m], finite and > 0.
        masses: (n,) link masses [kg], finite and > 0.
        com_fractions: (n,) COM position along each link as a fraction of its length, in
            [0, 1]; default 0.5 (mid-link).
        inertias: (n,) rotational inertia of each link about its COM [kg m^2], >= 0;
            default the uniform rod ``m l^2 / 12``.
        link_radius: the links' half-thickness [m], >= 0 (links are capsules of this radius
            for clearance and in MuJoCo).
        gravity: magnitude of gravity along -y [m/s^2], >= 0.
        base: (2,) position of joint 1 in the world [m].
        limits: optional joint bounds.
    """

    lengths: NDArray[np.float64]
    masses: NDArray[np.float64]
    com_fractions: NDArray[np.float64] | None = None
    inertias: NDArray[np.float64] | None = None
    link_radius: float = 0.0
    gravity: float = 9.81
    base: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    limits: JointLimits = field(default_factory=JointLimits)

    def __post_init__(self) -> None:
        lengths, masses, com, inertias = self._link_parameters()
        radius = real_number(self.link_radius, "arm.link_radius", ArmError)
        require(radius >= 0, ArmError, f"arm.link_radius must be >= 0, got {fmt(radius)}")
        check_range("arm.link_radius", radius, ArmError)
        gravity = real_number(self.gravity, "arm.gravity", ArmError)
        require(
            gravity >= 0,
            ArmError,
            f"arm.gravity must be >= 0 (it acts along -y), got {fmt(gravity)}",
        )
        check_range("arm.gravity", gravity, ArmError)
        base = real_vector(self.base, "arm.base", ArmError)
        require(len(base) == 2, ArmError, f"arm.base must have 2 entries [x, y], got {len(base)}")
        _in_range(base, "arm.base")
        limits = self.limits
        require(
            isinstance(limits, JointLimits),
            ArmError,
            f"arm.limits must be a JointLimits, got {type(limits).__name__}",
        )
        limits._check_length(len(lengths))
        for name, value in (
            ("lengths", lengths),
            ("masses", masses),
            ("com_fractions", com),
            ("inertias", inertias),
            ("base", base),
        ):
            object.__setattr__(self, name, readonly(value))
        object.__setattr__(self, "link_radius", radius)
        object.__setattr__(self, "gravity", gravity)

    def _link_parameters(self) -> tuple[NDArray[np.float64], ...]:
        """(lengths, masses, com_fractions, inertias), each (n,), checked."""
        lengths = real_vector(self.lengths, "arm.lengths", ArmError)
        n = len(lengths)
        require(n >= 1, ArmError, "arm.lengths must have at least one entry (one per link)")
        most = int(LIMITS["arm.links"].high)
        require(
            n <= most, ArmError, f"arm.lengths must have at most {most} entries (links), got {n}"
        )
        each_positive(lengths, "arm.lengths", ArmError)
        _in_range(lengths, "arm.lengths")
        masses = real_vector(self.masses, "arm.masses", ArmError, length=n)
        each_positive(masses, "arm.masses", ArmError)
        _in_range(masses, "arm.masses")
        if self.com_fractions is None:
            com = np.full(n, 0.5)
        else:
            com = real_vector(self.com_fractions, "arm.com_fractions", ArmError, length=n)
            for i, c in enumerate(com):
                require(
                    0.0 <= c <= 1.0,
                    ArmError,
                    f"arm.com_fractions[{i}] must be in [0, 1], got {fmt(c)}",
                )
        if self.inertias is None:
            inertias = masses * lengths**2 / 12.0
        else:
            inertias = real_vector(self.inertias, "arm.inertias", ArmError, length=n)
            each_nonnegative(inertias, "arm.inertias", ArmError)
            _in_range(inertias, "arm.inertias")
        return lengths, masses, com, inertias

    # -- derived quantities -------------------------------------------------------------

    @property
    def n(self) -> int:
        """Number of joints (= links)."""
        return len(self.lengths)

    @property
    def reach(self) -> float:
        """Largest distance from the base the tip can be [m]: the sum of the lengths."""
        return float(np.sum(self.lengths))

    @cached_property
    def inner_reach(self) -> float:
        """Smallest distance from the base the tip can be, joint limits aside [m]:
        ``max(0, 2 max(l) - sum(l))``."""
        return float(max(0.0, 2.0 * np.max(self.lengths) - np.sum(self.lengths)))

    @cached_property
    def com_distances(self) -> NDArray[np.float64]:
        """(n,) distance r_i of each COM from its joint [m]."""
        return readonly(self.com_fractions * self.lengths)

    @cached_property
    def gravity_weights(self) -> NDArray[np.float64]:
        """(n,) w_k = m_k r_k + l_k * sum_{i>k} m_i [kg m].

        The potential energy is ``V = g * sum_k w_k sin(phi_k)`` (plus a constant), so the
        generalised gravity force on absolute angle phi_k is ``g w_k cos(phi_k)``.
        """
        outboard = np.concatenate([np.cumsum(self.masses[::-1])[::-1][1:], [0.0]])
        return readonly(self.masses * self.com_distances + self.lengths * outboard)

    @cached_property
    def coupling(self) -> NDArray[np.float64]:
        """(n, n) symmetric W with ``K = 1/2 sum_jk (W_jk cos(phi_j - phi_k)
        + delta_jk I_j) phidot_j phidot_k`` [kg m^2].

        ``W_jk = sum_{i >= max(j,k)} m_i a_ij a_ik`` where ``a_ik = l_k`` for k < i and
        ``a_ii = r_i``: for j < k it is ``l_j w_k``; on the diagonal
        ``m_j r_j^2 + l_j^2 sum_{i>j} m_i``.
        """
        n = self.n
        outboard = np.concatenate([np.cumsum(self.masses[::-1])[::-1][1:], [0.0]])
        w = self.gravity_weights
        W = np.empty((n, n))
        for j in range(n):
            for k in range(n):
                lo, hi = min(j, k), max(j, k)
                W[j, k] = (
                    self.lengths[lo] * w[hi]
                    if lo != hi
                    else (
                        self.masses[j] * self.com_distances[j] ** 2
                        + self.lengths[j] ** 2 * outboard[j]
                    )
                )
        return readonly(W)

    def as_dict(self) -> dict[str, Any]:
        """The parameters as plain Python values (for reports and files)."""
        return {
            "lengths": self.lengths.tolist(),
            "masses": self.masses.tolist(),
            "com_fractions": self.com_fractions.tolist(),
            "inertias": self.inertias.tolist(),
            "link_radius": self.link_radius,
            "gravity": self.gravity,
            "base": self.base.tolist(),
            "limits": self.limits.as_dict(),
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PlanarArm):
            return NotImplemented
        return (
            all(
                _same(getattr(self, k), getattr(other, k))
                for k in ("lengths", "masses", "com_fractions", "inertias", "base")
            )
            and self.link_radius == other.link_radius
            and self.gravity == other.gravity
            and self.limits == other.limits
        )

    __hash__ = None  # type: ignore[assignment]


def paper_arm(link_radius: float = 0.0005, gravity: float = 9.81) -> PlanarArm:
    """The 3R arm of the paper (Chembuly & Voruganti 2018, section 4.1): masses (1, 2, 1) kg,
    lengths 0.01 m each, COM at mid-link. The paper gives no inertias: uniform rods,
    ``m l^2 / 12``. Its link thickness is not given either; the default radius is 0.5 mm."""
    return PlanarArm(
        lengths=[0.01, 0.01, 0.01], masses=[1.0, 2.0, 1.0], link_radius=link_radius, gravity=gravity
    )


def _in_range(a: NDArray[np.float64], key: str) -> None:
    for i, x in enumerate(a):
        check_range(f"{key}[]", x, ArmError, f"{key}[{i}]")


def _same(a: ArrayLike | None, b: ArrayLike | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(a, b))
