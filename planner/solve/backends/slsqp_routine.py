"""SciPy's compiled SLSQP iteration, ``scipy.optimize._slsqplib.slsqp`` (SciPy 1.16 and
later), loaded without importing :mod:`scipy.optimize`.

``import scipy.optimize`` imports the whole package with it (linprog, shgo, scipy.linalg,
scipy.fft, scipy.special and SciPy's array-API layer): about 0.3 s, most of the start-up of a
process that plans. The SLSQP iteration itself is one C extension that needs only numpy, so
:func:`routine` loads that extension from SciPy's installed files and returns its ``slsqp``
function. It returns None when this SciPy has no such routine, or a version outside the ones
the driver in :mod:`.slsqp` is written and tested for; :mod:`.slsqp` then calls
``scipy.optimize.minimize`` instead, to the same result (tested bit for bit).

The module is not left in ``sys.modules``: a later ``import scipy.optimize`` loads its own copy
the usual way (CPython shares one compiled function between the two).
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Callable
from functools import cache

__all__ = ["SUPPORTED", "routine"]

#: SciPy minor versions whose ``_slsqplib.slsqp`` has the interface the driver calls:
#: ``slsqp(state, f, g, C, d, x, mult, xl, xu, buffer, indices)``, all arrays updated in
#: place and the state a dict of the C struct's fields.
SUPPORTED = ((1, 16), (1, 17))

_NAME = "scipy.optimize._slsqplib"


@cache
def routine() -> Callable[..., object] | None:
    """The compiled SLSQP step, or None when this SciPy does not have the one supported."""
    import scipy

    if _minor(scipy.__version__) not in SUPPORTED:
        return None
    if _NAME in sys.modules:
        return getattr(sys.modules[_NAME], "slsqp", None)
    folder = os.path.join(os.path.dirname(scipy.__file__), "optimize")
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(folder, "_slsqplib" + suffix)
        if os.path.isfile(path):
            return _load(path)
    return None


def _load(path: str) -> Callable[..., object] | None:
    loader = importlib.machinery.ExtensionFileLoader(_NAME, path)
    spec = importlib.util.spec_from_file_location(_NAME, path, loader=loader)
    if spec is None:
        return None
    try:
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except ImportError:
        return None
    finally:
        sys.modules.pop(_NAME, None)
    return getattr(module, "slsqp", None)


def _minor(version: str) -> tuple[int, int]:
    """(major, minor) of a version string such as ``1.17.1`` or ``1.18.0rc1``."""
    parts = version.split(".")
    try:
        return int(parts[0]), int("".join(ch for ch in parts[1] if ch.isdigit()) or -1)
    except (IndexError, ValueError):
        return (-1, -1)
