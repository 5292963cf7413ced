"""Reading trajectory files (.npz) back: every array and header field is checked before a
:class:`~.trajectory.Trajectory` is built, and a missing, malformed or inconsistent file is
refused with a :class:`~planner.errors.TrajectoryFileError` saying what is wrong."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import TrajectoryFileError
from ..fileio import regular_file
from .basis import TrajectoryBasis
from .trajectory import ARRAYS, FORMAT, Trajectory

__all__ = ["load_trajectory"]

Array = NDArray[np.float64]

#: Header fields and the Python types they must have.
_HEADER_TYPES: tuple[tuple[str, type | tuple[type, ...]], ...] = (
    ("basis", str),
    ("duration", (int, float)),
    ("objective", str),
    ("objective_value", (int, float)),
    ("success", bool),
)


def load_trajectory(path: str | Path) -> Trajectory:
    """Read the trajectory file at ``path``."""
    path = Path(path)
    contents = _read_npz(path)
    header = _header(path, contents)
    arrays = _arrays(path, contents)
    duration = float(header["duration"])
    _check_basis_and_times(path, header["basis"], duration, arrays)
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


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    regular_file(path, TrajectoryFileError, "trajectory file (.npz)")
    if not zipfile.is_zipfile(path):
        raise TrajectoryFileError(
            f"{path}: not a trajectory file: an armplan trajectory is an .npz (zip) archive, "
            "this file is not one"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            contents = {k: data[k] for k in data.files}
    except ValueError as exc:
        # numpy refuses pickled (object) arrays; a trajectory file has none.
        what = "object arrays" if "pickle" in str(exc) else str(exc)
        raise TrajectoryFileError(f"{path}: not a trajectory file: it holds {what}") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise TrajectoryFileError(f"{path}: not a readable .npz archive: {exc}") from None
    missing = [k for k in (*ARRAYS, "header", "scenario") if k not in contents]
    if missing:
        raise TrajectoryFileError(f"{path}: missing {', '.join(missing)}")
    return contents


def _header(path: Path, contents: dict[str, np.ndarray]) -> dict[str, Any]:
    try:
        header = json.loads(str(contents["header"]))
    except (json.JSONDecodeError, TypeError) as exc:
        raise TrajectoryFileError(f"{path}: unreadable header: {exc}") from None
    found = header.get("format") if isinstance(header, dict) else None
    if found != FORMAT:
        raise TrajectoryFileError(f"{path}: not an {FORMAT} file (format {found!r})")
    for key, kind in _HEADER_TYPES:
        if not isinstance(header.get(key), kind):
            raise TrajectoryFileError(f"{path}: header.{key} is missing or of the wrong type")
    return header


def _arrays(path: Path, contents: dict[str, np.ndarray]) -> dict[str, Array]:
    """The numeric arrays, finite and of consistent shapes."""
    arrays = {}
    for name in ARRAYS:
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
    # The coefficients define the motion: they say how many joints there are.
    C = arrays["coefficients"]
    if C.ndim != 2 or C.shape[1] < 1:
        raise TrajectoryFileError(
            f"{path}: coefficients must have shape (K, n), K per joint, got {C.shape}"
        )
    n = C.shape[1]
    for name, shape in (
        ("q", (N, n)),
        ("qd", (N, n)),
        ("qdd", (N, n)),
        ("tau", (N, n)),
        ("tip", (N, 2)),
    ):
        if arrays[name].shape != shape:
            raise TrajectoryFileError(
                f"{path}: {name} must have shape {shape} ({N} times of t, {n} joints of the "
                f"coefficients), got {arrays[name].shape}"
            )
    return arrays


def _check_basis_and_times(
    path: Path, basis: str, duration: float, arrays: dict[str, Array]
) -> None:
    try:
        TrajectoryBasis(basis, duration, arrays["coefficients"].shape[0])  # type: ignore[arg-type]
    except ValueError as exc:
        raise TrajectoryFileError(f"{path}: bad basis: {exc}") from None
    t = arrays["t"]
    if not (np.all(np.diff(t) > 0) and t[0] >= 0 and t[-1] <= duration * (1 + 1e-12)):
        raise TrajectoryFileError(f"{path}: t must increase within [0, duration]")
