"""A planned joint trajectory and its file format (.npz).

The file holds the samples (``t``, ``q``, ``qd``, ``qdd``, ``tau``, ``tip``), the basis and its
coefficients (so the motion can be evaluated at any time), the objective, the plan's status and
the scenario's TOML text: a file alone is enough to re-validate the plan.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .basis import TrajectoryBasis
from .errors import TrajectoryFileError
from .fileio import atomic_write_bytes

__all__ = ["FORMAT", "Trajectory", "load_trajectory"]

Array = NDArray[np.float64]
FORMAT = "armplan-trajectory/1"
_ARRAYS = ("t", "q", "qd", "qdd", "tau", "tip", "coefficients")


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
        for name in _ARRAYS:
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
        """Write the .npz file atomically (temporary file, then rename)."""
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
        arrays: dict[str, Any] = {name: getattr(self, name) for name in _ARRAYS}
        mono = self.monomial_coefficients()
        if mono is not None:
            arrays["monomial_coefficients"] = mono
        arrays["header"] = np.array(json.dumps(header, sort_keys=True))
        arrays["scenario"] = np.array(self.scenario_text)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        atomic_write_bytes(path, buf.getvalue())


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a trajectory file, refusing a missing, malformed or inconsistent one with a
    :class:`~planner.errors.TrajectoryFileError` that says what is wrong."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            contents = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise TrajectoryFileError(f"{path}: no such file") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise TrajectoryFileError(f"{path}: not a trajectory file (.npz): {exc}") from None
    missing = [k for k in (*_ARRAYS, "header", "scenario") if k not in contents]
    if missing:
        raise TrajectoryFileError(f"{path}: missing {', '.join(missing)}")
    try:
        header = json.loads(str(contents["header"]))
    except (json.JSONDecodeError, TypeError) as exc:
        raise TrajectoryFileError(f"{path}: unreadable header: {exc}") from None
    found = header.get("format") if isinstance(header, dict) else None
    if found != FORMAT:
        raise TrajectoryFileError(f"{path}: not an {FORMAT} file (format {found!r})")
    arrays = {}
    for name in _ARRAYS:
        a = contents[name]
        if a.dtype.kind not in "fi":
            raise TrajectoryFileError(f"{path}: {name} must be numeric, got dtype {a.dtype}")
        if not np.all(np.isfinite(a)):
            raise TrajectoryFileError(f"{path}: {name} contains NaN or inf")
        arrays[name] = a.astype(float)
    t = arrays["t"]
    if t.ndim != 1 or len(t) < 2:
        raise TrajectoryFileError(f"{path}: t must be a 1-D array of at least 2 times")
    N = len(t)
    q = arrays["q"]
    if q.ndim != 2 or q.shape[0] != N:
        raise TrajectoryFileError(f"{path}: q must have shape ({N}, n), got {q.shape}")
    n = q.shape[1]
    for name, shape in (("qd", (N, n)), ("qdd", (N, n)), ("tau", (N, n)), ("tip", (N, 2))):
        if arrays[name].shape != shape:
            raise TrajectoryFileError(
                f"{path}: {name} must have shape {shape}, got {arrays[name].shape}"
            )
    C = arrays["coefficients"]
    if C.ndim != 2 or C.shape[1] != n:
        raise TrajectoryFileError(f"{path}: coefficients must have shape (K, {n}), got {C.shape}")
    for key, kind in (
        ("basis", str),
        ("duration", (int, float)),
        ("objective", str),
        ("objective_value", (int, float)),
        ("success", bool),
    ):
        if not isinstance(header.get(key), kind):
            raise TrajectoryFileError(f"{path}: header.{key} is missing or of the wrong type")
    duration = float(header["duration"])
    try:
        TrajectoryBasis(header["basis"], duration, C.shape[0])
    except ValueError as exc:
        raise TrajectoryFileError(f"{path}: bad basis: {exc}") from None
    if not (np.all(np.diff(t) > 0) and t[0] >= 0 and t[-1] <= duration * (1 + 1e-12)):
        raise TrajectoryFileError(f"{path}: t must increase within [0, duration]")
    return Trajectory(
        **arrays,
        basis=header["basis"],
        duration=duration,
        objective=header["objective"],
        objective_value=float(header["objective_value"]),
        success=bool(header["success"]),
        message=str(header.get("message", "")),
        scenario_text=str(contents["scenario"]),
        meta=dict(header.get("meta") or {}),
    )
