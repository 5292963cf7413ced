"""A planned joint trajectory, and writing it to its file format (.npz); reading it back is
:mod:`.trajectory_file`.

The file holds the samples (``t``, ``q``, ``qd``, ``qdd``, ``tau``, ``tip``), the basis and its
coefficients (so the motion can be evaluated at any time), the objective, the plan's status and
the scenario's TOML text: a file alone is enough to re-validate the plan.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import TrajectoryFileError
from ..fileio import atomic_write_bytes
from .basis import TrajectoryBasis

__all__ = ["ARRAYS", "FORMAT", "Trajectory"]

Array = NDArray[np.float64]
FORMAT = "armplan-trajectory/1"
ARRAYS = ("t", "q", "qd", "qdd", "tau", "tip", "coefficients")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A plan's joint motion.

    Attributes:
        t: (N,) sample times [s]. q, qd, qdd: (N, n) [rad], [rad/s], [rad/s^2].
        tau: (N, n) joint torques [N m]. tip: (N, 2) tip positions [m].
        basis: ``quintic`` or ``bspline``; duration T [s]; coefficients (K, n) [rad].
        objective: the objective's name; objective_value in its units.
        success: whether the plan met every constraint; message: why not, if not.
        scenario_text: the scenario's TOML (empty when planned from code).
        meta: further facts (solver statistics, armplan version, ...).
    """

    t: Array
    q: Array
    qd: Array
    qdd: Array
    tau: Array
    tip: Array
    basis: str
    duration: float
    coefficients: Array
    objective: str
    objective_value: float
    success: bool = True
    message: str = ""
    scenario_text: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ARRAYS:
            a = np.array(getattr(self, name), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @property
    def n(self) -> int:
        return int(self.q.shape[1])

    @property
    def samples(self) -> int:
        return len(self.t)

    def basis_object(self) -> TrajectoryBasis:
        return TrajectoryBasis(self.basis, self.duration, len(self.coefficients))  # type: ignore[arg-type]

    def evaluate(self, t: Array) -> tuple[Array, Array, Array]:
        """(q, qd, qdd) from the basis at any times in [0, T] [s]."""
        return self.basis_object().evaluate(self.coefficients, t)

    def monomial_coefficients(self) -> Array | None:
        """(6, n) the paper's eq.-5 coefficients a..f per joint (t in s), quintic only."""
        if self.basis != "quintic":
            return None
        return self.basis_object().monomial_coefficients(self.coefficients)

    def save(self, path: str | Path) -> None:
        """Write the .npz file atomically (temporary file, then rename).

        Raises:
            TrajectoryFileError: when an array holds NaN or inf (nothing is written: a file
                is always a finite motion that validation can replay).
        """
        for name in ARRAYS:
            if not np.all(np.isfinite(getattr(self, name))):
                raise TrajectoryFileError(
                    f"{path}: not written: the trajectory's {name} holds NaN or inf "
                    f"(the plan failed: {self.message or 'non-finite values'})"
                )
        if not np.isfinite(self.objective_value):
            raise TrajectoryFileError(f"{path}: not written: the objective is not finite")
        header = {
            "format": FORMAT,
            "basis": self.basis,
            "duration": self.duration,
            "objective": self.objective,
            "objective_value": self.objective_value,
            "success": self.success,
            "message": self.message,
            "meta": self.meta,
        }
        arrays: dict[str, Any] = {name: getattr(self, name) for name in ARRAYS}
        mono = self.monomial_coefficients()
        if mono is not None:
            arrays["monomial_coefficients"] = mono
        arrays["header"] = np.array(json.dumps(header, sort_keys=True))
        arrays["scenario"] = np.array(self.scenario_text)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        atomic_write_bytes(path, buf.getvalue())
