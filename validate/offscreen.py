"""MuJoCo's OpenGL backend for offscreen rendering, chosen before MuJoCo is imported.

MuJoCo's Python package reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, and
keeps that backend for the life of the process: unset means GLFW, which needs a display.
:func:`choose_backend` runs when :mod:`validate` is imported (before any of its modules
imports ``mujoco``) and, on Linux, when ``MUJOCO_GL`` is unset and ``mujoco`` is not imported
yet, sets it to the first headless backend whose library is installed:

1. ``egl`` when ``libEGL`` is found (Debian: libegl1, with libgl1-mesa-dri for a software
   device when there is no GPU);
2. ``osmesa`` when ``libOSMesa`` is found (Debian: libosmesa6);
3. otherwise nothing (GLFW, which renders where there is a display).

Only a backend whose library is present is ever set: ``MUJOCO_GL=osmesa`` without libOSMesa
makes ``import mujoco`` itself fail, and nothing here may break MuJoCo's import. A value the
user set, a ``PYOPENGL_PLATFORM`` naming another platform, or a ``mujoco`` imported earlier
are left alone (a script that imports ``mujoco`` before ``validate`` on a headless machine
gets GLFW, and its recordings say that rendering was skipped and why; importing
``validate`` first, or setting ``MUJOCO_GL``, avoids it). The variable is set in
``os.environ``, so child processes inherit it.

:func:`backend` says what MuJoCo was imported with, for reports and for the reason a
rendering was skipped.
"""

from __future__ import annotations

import ctypes.util
import os
import platform
import sys
from collections.abc import MutableMapping

__all__ = ["DISABLED", "backend", "choose_backend"]

#: ``MUJOCO_GL`` values with which MuJoCo creates no OpenGL context at all.
DISABLED = ("disable", "disabled", "off", "false", "0")

_state: dict[str, str | bool | None] = {"chosen": None, "mujoco_first": False}


def _library(name: str) -> bool:
    return ctypes.util.find_library(name) is not None


def choose_backend(environ: MutableMapping[str, str] | None = None) -> str | None:
    """Set ``MUJOCO_GL`` (module docstring) if it is unset, MuJoCo is not imported yet and a
    headless backend's library is installed; returns the value set, or None."""
    env = os.environ if environ is None else environ
    if "mujoco" in sys.modules:
        _state["mujoco_first"] = "MUJOCO_GL" not in env
        return None
    if "MUJOCO_GL" in env or platform.system() != "Linux":
        return None
    wanted = env.get("PYOPENGL_PLATFORM", "").strip().lower()
    for gl, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if wanted in ("", gl) and _library(lib):
            env["MUJOCO_GL"] = gl
            _state["chosen"] = gl
            return gl
    return None


def backend() -> str:
    """The backend MuJoCo uses in this process, in words: ``egl``, ``osmesa``, ``glfw``,
    ... with how it was chosen."""
    value = os.environ.get("MUJOCO_GL", "").strip().lower()
    if _state["mujoco_first"]:
        return (
            f"{value or 'glfw'} (mujoco was imported before validate"
            f"{'' if value else ' with MUJOCO_GL unset'})"
        )
    if not value:
        found = "" if platform.system() != "Linux" else ": no libEGL or libOSMesa found"
        return f"glfw (MUJOCO_GL unset{found})"
    if _state["chosen"] == value:
        return f"{value} (MUJOCO_GL chosen by validate)"
    return f"{value} (MUJOCO_GL set by the user)"


# On import: validate/__init__.py imports this module before any module that imports mujoco.
choose_backend()
