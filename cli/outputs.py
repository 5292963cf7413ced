"""The rule for every file a command writes, checked before any work:

* an output is never one of the command's inputs;
* an existing file is replaced only if it is a file of the same kind that armplan writes
  (a trajectory, report, recording or model), unless ``--force`` is given;
* an output's folder must be writable; missing folders are created when the file is written;
* an output is never a folder or a special file (a FIFO, a device).

Refusals are :class:`~.common.UsageError` (exit status 2) naming the user's path.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .common import UsageError

__all__ = ["FORCE_HELP", "Output", "check_outputs"]

FORCE_HELP = "replace existing files that armplan did not write"

#: What each kind of output is called in messages, with its article.
KINDS = {
    "trajectory": "an armplan trajectory (.npz)",
    "report": "an armplan report (.json)",
    "recording": "a Rerun recording (.rrd)",
    "model": "an armplan MJCF model (.xml)",
}
#: The file name ending of each kind.
SUFFIXES = {"trajectory": ".npz", "report": ".json", "recording": ".rrd", "model": ".xml"}


@dataclass(frozen=True)
class Output:
    """A file a command will write, and what kind of file it is."""

    path: Path
    kind: str


def check_outputs(outputs: Sequence[Output], inputs: Sequence[Path], force: bool) -> None:
    """Apply the module's rule to ``outputs`` of a command reading ``inputs``."""
    seen: dict[Path, Output] = {}
    for out in outputs:
        target = out.path.resolve()
        if target in seen:
            raise UsageError(f"{out.path} is given for two outputs")
        seen[target] = out
        for i in inputs:
            if i.exists() and target.exists() and os.path.samefile(i, target):
                raise UsageError(f"{out.path} is an input of this command; it is not overwritten")
        _check_target(out, force)


def _check_target(out: Output, force: bool) -> None:
    p = out.path
    if p.is_dir():
        raise UsageError(f"{p} is a folder; give a file name for {KINDS[out.kind]}")
    suffix = SUFFIXES[out.kind]
    if p.suffix.lower() != suffix:
        raise UsageError(f"{p}: give a name ending in {suffix} for {KINDS[out.kind]}")
    if p.exists() or p.is_symlink():
        if not p.is_file():
            raise UsageError(f"{p} exists and is not a regular file; it is not overwritten")
        if not force and not _is_kind(p, out.kind):
            raise UsageError(
                f"{p} exists and is not {KINDS[out.kind]}; it is not overwritten "
                "(--force replaces it)"
            )
    folder = p.parent
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise UsageError(f"cannot write {p}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {p}: the folder {folder} is not writable")


def _is_kind(p: Path, kind: str) -> bool:
    """Whether the existing file ``p`` is one armplan writes as ``kind``."""
    try:
        if kind == "trajectory":
            return _is_trajectory(p)
        if kind == "report":
            data = json.loads(p.read_text(encoding="utf-8"))
            return isinstance(data, dict) and "armplan" in data.get("versions", {})
        if kind == "recording":
            with open(p, "rb") as fh:
                return fh.read(4) == b"RRF2"
        head = p.read_bytes()[:4096].decode("utf-8", "replace")
        return "<mujoco" in head and "armplan" in head
    except (OSError, ValueError, AttributeError, zipfile.BadZipFile):
        return False


def _is_trajectory(p: Path) -> bool:
    import numpy as np

    from planner.motion.trajectory import FORMAT

    if not zipfile.is_zipfile(p):
        return False
    with np.load(p, allow_pickle=False) as data:
        if "header" not in data.files:
            return False
        header = json.loads(str(data["header"]))
    return isinstance(header, dict) and header.get("format") == FORMAT
