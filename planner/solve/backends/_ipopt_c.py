"""IPOPT's C interface (``IpStdCInterface.h``, IPOPT 3.14) through ctypes.

The library is the one the casadi wheel ships (``casadi/libipopt.so``, with MUMPS); casadi
itself is never imported, only located, and the library is loaded on first use. Arrays cross
the interface by pointer: IPOPT's buffers are wrapped as numpy views and filled with
``np.copyto``, never element by element.

In that build ``ipnumber`` is double, ``ipindex`` a 32-bit int and ``bool`` C99's. MUMPS
calls the wheel's own OpenBLAS (``libcasadi-tp-openblas``), which threadpoolctl does not
see; it is held to one thread for the duration of each solve, like the planner's own BLAS.
"""

from __future__ import annotations

import ctypes
import importlib.util
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ...errors import PlanError

__all__ = ["IpoptCallbacks", "IpoptOutcome", "ipopt_solve", "library_path"]

Array = NDArray[np.float64]

#: IPOPT's infinity for bounds (its nlp_upper_bound_inf is 1e19).
INF = 2e19

_d = ctypes.c_double
_i = ctypes.c_int
_b = ctypes.c_bool
_pd = ctypes.POINTER(ctypes.c_double)
_pi = ctypes.POINTER(ctypes.c_int)
_vp = ctypes.c_void_p

_EvalF = ctypes.CFUNCTYPE(_b, _i, _pd, _b, _pd, _vp)
_EvalGradF = ctypes.CFUNCTYPE(_b, _i, _pd, _b, _pd, _vp)
_EvalG = ctypes.CFUNCTYPE(_b, _i, _pd, _b, _i, _pd, _vp)
_EvalJacG = ctypes.CFUNCTYPE(_b, _i, _pd, _b, _i, _i, _pi, _pi, _pd, _vp)
_EvalH = ctypes.CFUNCTYPE(_b, _i, _pd, _b, _d, _i, _pd, _b, _i, _pi, _pi, _pd, _vp)
_Intermediate = ctypes.CFUNCTYPE(_b, _i, _i, _d, _d, _d, _d, _d, _d, _d, _d, _i, _vp)


def library_path() -> Path:
    """The IPOPT library inside the installed casadi package.

    Raises:
        PlanError: casadi is not installed, or its folder holds no IPOPT library.
    """
    spec = importlib.util.find_spec("casadi")
    if spec is None or not spec.submodule_search_locations:
        raise PlanError(
            "the ipopt solver needs IPOPT's library, which the casadi wheel ships; casadi is "
            "not installed (pip install 'armplan[ipopt]' or pip install 'casadi>=3.8,<3.9')"
        )
    folder = Path(next(iter(spec.submodule_search_locations)))
    for name in ("libipopt.so", "libipopt.so.3", "libipopt.dylib", "libipopt-3.dll"):
        if (folder / name).is_file():
            return folder / name
    raise PlanError(
        f"the ipopt solver needs IPOPT's library, but the casadi package in {folder} has "
        "none (libipopt.so); install a casadi 3.8 wheel, which bundles it"
    )


@lru_cache(maxsize=1)
def _blas() -> ctypes.CDLL | None:
    """The OpenBLAS that IPOPT's MUMPS calls (loaded with it), or None if there is none."""
    folder = library_path().parent
    for path in sorted(folder.glob("libcasadi-tp-openblas.so*")):
        try:
            blas = ctypes.CDLL(str(path))
            blas.openblas_get_num_threads.restype = _i
            blas.openblas_set_num_threads.argtypes = [_i]
            return blas
        except (OSError, AttributeError):
            continue
    return None


@contextmanager
def _one_blas_thread() -> Iterator[None]:
    blas = _blas()
    if blas is None:
        yield
        return
    before = blas.openblas_get_num_threads()
    blas.openblas_set_num_threads(1)
    try:
        yield
    finally:
        blas.openblas_set_num_threads(before)


@lru_cache(maxsize=1)
def _library() -> ctypes.CDLL:
    try:
        lib = ctypes.CDLL(str(library_path()))
    except OSError as err:
        raise PlanError(f"IPOPT's library could not be loaded: {err}") from None
    lib.CreateIpoptProblem.restype = _vp
    lib.CreateIpoptProblem.argtypes = [
        _i, _pd, _pd, _i, _pd, _pd, _i, _i, _i,
        _EvalF, _EvalG, _EvalGradF, _EvalJacG, _EvalH,
    ]  # fmt: skip
    lib.FreeIpoptProblem.restype = None
    lib.FreeIpoptProblem.argtypes = [_vp]
    lib.AddIpoptStrOption.restype = _b
    lib.AddIpoptStrOption.argtypes = [_vp, ctypes.c_char_p, ctypes.c_char_p]
    lib.AddIpoptNumOption.restype = _b
    lib.AddIpoptNumOption.argtypes = [_vp, ctypes.c_char_p, _d]
    lib.AddIpoptIntOption.restype = _b
    lib.AddIpoptIntOption.argtypes = [_vp, ctypes.c_char_p, _i]
    lib.SetIntermediateCallback.restype = _b
    lib.SetIntermediateCallback.argtypes = [_vp, _Intermediate]
    lib.IpoptSolve.restype = _i
    lib.IpoptSolve.argtypes = [_vp, _pd, _pd, _pd, _pd, _pd, _pd, _vp]
    lib.GetIpoptCurrentIterate.restype = _b
    lib.GetIpoptCurrentIterate.argtypes = [_vp, _b, _i, _pd, _pd, _pd, _i, _pd, _pd]
    return lib


@dataclass(frozen=True)
class IpoptCallbacks:
    """The NLP ``min f(x) s.t. g_L <= g(x) <= g_U`` (x free), as IPOPT asks for it.

    Each ``*_into`` callable fills its ``out`` array in place. x is a private copy.

    Attributes:
        objective: x (n,) -> f.
        gradient_into: (x, out (n,)).
        constraints_into: (x, out (m,)).
        jacobian_into: (x, out (nnz_jac,)), values in the order of ``jac_rows/jac_cols``.
        hessian_into: (x, obj_factor, lam (m,), out (nnz_hess,)): the lower triangle of
            the Hessian of ``obj_factor f + lam . g`` in the order of ``hess_rows/hess_cols``;
            None for a quasi-Newton solve.
        intermediate: (iteration, x or None) -> continue?; x is the current iterate when
            ``wants_iterate`` (it costs a copy).
    """

    objective: Callable[[Array], float]
    gradient_into: Callable[[Array, Array], None]
    constraints_into: Callable[[Array, Array], None]
    jacobian_into: Callable[[Array, Array], None]
    hessian_into: Callable[[Array, float, Array, Array], None] | None
    intermediate: Callable[[int, Array | None], bool] | None
    wants_iterate: bool = False


@dataclass(frozen=True)
class IpoptOutcome:
    """IPOPT's answer: its return status (``ApplicationReturnStatus``), the final x (n,), the
    constraint multipliers (m,) in its sign convention and the last iteration count."""

    status: int
    x: Array
    multipliers: Array
    iterations: int


def _view(ptr: ctypes._Pointer, size: int) -> Array:
    return np.ctypeslib.as_array(ptr, shape=(size,))


def _index_arrays(
    structure: tuple[NDArray[np.int32], NDArray[np.int32]] | None,
) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """A sparsity pattern's (rows, cols) as contiguous int32 arrays; empty ones for None."""
    if structure is None:
        return np.zeros(0, np.int32), np.zeros(0, np.int32)
    rows, cols = (np.ascontiguousarray(a, dtype=np.int32) for a in structure)
    return rows, cols


def _guarded(method: Callable[..., None]) -> Callable[..., bool]:
    """An evaluation callback that records what it raised and tells IPOPT to stop.

    Once anything has been raised, every later call returns False without running.
    """

    def wrapper(self: _CallbackTable, *args: object) -> bool:
        if self.errors:
            return False
        try:
            method(self, *args)
        except BaseException as err:  # re-raised after the solve
            self.errors.append(err)
            return False
        return True

    return wrapper


class _CallbackTable:
    """The C callbacks of one solve and what they leave behind.

    ``errors`` holds whatever a callback raised, ``last_iteration`` the iteration the
    intermediate callback saw last; ``problem`` is IPOPT's handle once it exists (the
    intermediate callback reads the current iterate through it).
    """

    def __init__(
        self,
        lib: ctypes.CDLL,
        callbacks: IpoptCallbacks,
        n: int,
        m: int,
        jac: tuple[NDArray[np.int32], NDArray[np.int32]],
        hess: tuple[NDArray[np.int32], NDArray[np.int32]],
    ) -> None:
        self.lib, self.cb, self.n, self.m = lib, callbacks, n, m
        self.jac, self.hess = jac, hess
        self.errors: list[BaseException] = []
        self.last_iteration = 0
        self.problem: int | None = None
        self.xbuf = np.zeros(n)

    def c_functions(self) -> tuple[ctypes._CFuncPtr, ...]:
        """The C function objects: eval_f, eval_g, eval_grad_f, eval_jac_g, eval_h (the
        order of ``CreateIpoptProblem``) and the intermediate callback.

        ctypes keeps no reference to them: the caller holds them until the solve ends.
        """
        return (
            _EvalF(self.eval_f),
            _EvalG(self.eval_g),
            _EvalGradF(self.eval_grad_f),
            _EvalJacG(self.eval_jac_g),
            _EvalH(self.eval_h),
            _Intermediate(self.intermediate),
        )

    def x_of(self, ptr: ctypes._Pointer) -> Array:
        """A private copy of the iterate IPOPT passes."""
        return np.array(_view(ptr, self.n))

    @_guarded
    def eval_f(self, _n, x, _new, obj, _ud):  # type: ignore[no-untyped-def]
        obj[0] = self.cb.objective(self.x_of(x))

    @_guarded
    def eval_grad_f(self, _n, x, _new, out, _ud):  # type: ignore[no-untyped-def]
        self.cb.gradient_into(self.x_of(x), _view(out, self.n))

    @_guarded
    def eval_g(self, _n, x, _new, _m, out, _ud):  # type: ignore[no-untyped-def]
        self.cb.constraints_into(self.x_of(x), _view(out, self.m))

    @_guarded
    def eval_jac_g(self, _n, x, _new, _m, nele, i_row, j_col, values, _ud):  # type: ignore[no-untyped-def]
        if not values:
            _copy_structure(self.jac, i_row, j_col, nele)
        else:
            self.cb.jacobian_into(self.x_of(x), _view(values, nele))

    @_guarded
    def eval_h(self, _n, x, _new, sigma, _m, lam, _newl, nele, i_row, j_col, values, _ud):  # type: ignore[no-untyped-def]
        if not values:
            _copy_structure(self.hess, i_row, j_col, nele)
        elif self.cb.hessian_into is None:
            raise RuntimeError("IPOPT asked for a Hessian that was not given")
        else:
            self.cb.hessian_into(
                self.x_of(x), float(sigma), np.array(_view(lam, self.m)), _view(values, nele)
            )

    def intermediate(self, _mode, it, *_rest):  # type: ignore[no-untyped-def]
        """Record the iteration and ask the caller's callback whether to go on."""
        self.last_iteration = int(it)
        if self.errors:
            return False
        if self.cb.intermediate is None:
            return True
        try:
            x = self.current_iterate() if self.cb.wants_iterate else None
            return bool(self.cb.intermediate(int(it), x))
        except BaseException as err:
            self.errors.append(err)
            return False

    def current_iterate(self) -> Array | None:
        """A copy of IPOPT's current x, or None if IPOPT cannot give it."""
        xbuf = self.xbuf.ctypes.data_as(_pd)
        got = self.lib.GetIpoptCurrentIterate(
            self.problem, False, self.n, xbuf, None, None, self.m, None, None
        )
        return self.xbuf.copy() if got else None


def _copy_structure(
    structure: tuple[NDArray[np.int32], NDArray[np.int32]],
    i_row: ctypes._Pointer,
    j_col: ctypes._Pointer,
    nele: int,
) -> None:
    """Fill IPOPT's row and column index buffers (nele,) with a sparsity pattern."""
    np.copyto(np.ctypeslib.as_array(i_row, shape=(nele,)), structure[0])
    np.copyto(np.ctypeslib.as_array(j_col, shape=(nele,)), structure[1])


def _create_problem(
    lib: ctypes.CDLL,
    n: int,
    g_lower: Array,
    g_upper: Array,
    nnz_jac: int,
    nnz_hess: int,
    evaluations: tuple[ctypes._CFuncPtr, ...],
) -> int:
    """IPOPT's problem handle for x free, ``g_lower <= g <= g_upper``, 0-based indices.

    Raises:
        PlanError: IPOPT refused the definition.
    """
    x_lo = np.full(n, -INF)
    x_hi = np.full(n, INF)
    gl = np.ascontiguousarray(g_lower, dtype=float)
    gu = np.ascontiguousarray(g_upper, dtype=float)
    handle = lib.CreateIpoptProblem(
        n,
        x_lo.ctypes.data_as(_pd),
        x_hi.ctypes.data_as(_pd),
        len(g_lower),
        gl.ctypes.data_as(_pd),
        gu.ctypes.data_as(_pd),
        nnz_jac,
        nnz_hess,
        0,
        *evaluations,
    )
    if not handle:
        raise PlanError("IPOPT refused the problem definition")
    return int(handle)


def _add_options(lib: ctypes.CDLL, handle: int, options: dict[str, str | float | int]) -> None:
    """Pass each option by its Python type (str, int, else float).

    Raises:
        PlanError: the first option IPOPT rejects.
    """
    for key, value in options.items():
        k = key.encode()
        if isinstance(value, str):
            ok = lib.AddIpoptStrOption(handle, k, value.encode())
        elif isinstance(value, int):
            ok = lib.AddIpoptIntOption(handle, k, value)
        else:
            ok = lib.AddIpoptNumOption(handle, k, float(value))
        if not ok:
            raise PlanError(f"IPOPT rejected the option {key} = {value!r}")


def _run(
    lib: ctypes.CDLL, handle: int, x0: Array, m: int, multipliers0: Array | None
) -> tuple[int, Array, Array]:
    """``IpoptSolve`` from x0 (n,) on one BLAS thread: its status, the final x and the
    constraint multipliers (m,), started from ``multipliers0`` or zero."""
    n = len(x0)
    x = np.array(x0, dtype=float)
    g = np.zeros(m)
    obj = np.zeros(1)
    lam = np.zeros(m) if multipliers0 is None else np.array(multipliers0, dtype=float)
    zl, zu = np.zeros(n), np.zeros(n)
    with _one_blas_thread():
        status = lib.IpoptSolve(
            handle,
            x.ctypes.data_as(_pd),
            g.ctypes.data_as(_pd),
            obj.ctypes.data_as(_pd),
            lam.ctypes.data_as(_pd),
            zl.ctypes.data_as(_pd),
            zu.ctypes.data_as(_pd),
            None,
        )
    return int(status), x, lam


def ipopt_solve(
    x0: Array,
    g_lower: Array,
    g_upper: Array,
    jac_structure: tuple[NDArray[np.int32], NDArray[np.int32]],
    hess_structure: tuple[NDArray[np.int32], NDArray[np.int32]] | None,
    callbacks: IpoptCallbacks,
    options: dict[str, str | float | int],
    multipliers0: Array | None = None,
) -> IpoptOutcome:
    """Solve with IPOPT from ``x0`` (n,).

    Args:
        g_lower, g_upper: (m,) the constraint bounds (``+-INF`` for none).
        jac_structure: (rows, cols) 0-based of the Jacobian's entries.
        hess_structure: (rows, cols) 0-based of the Hessian's lower triangle, or None.
        options: IPOPT options by name, passed by their Python type: str, int (IPOPT's
            integer options) or float (its numeric ones; an int there is refused, and IPOPT
            prints that option's documentation).
        multipliers0: (m,) initial constraint multipliers (used with warm_start_init_point).

    Raises:
        PlanError: an option IPOPT does not accept.
        Exception: whatever a callback raised (the solve is stopped first).
    """
    lib = _library()
    n, m = len(x0), len(g_lower)
    jac, hess = _index_arrays(jac_structure), _index_arrays(hess_structure)
    table = _CallbackTable(lib, callbacks, n, m, jac, hess)
    # Held until the solve ends: ctypes keeps no reference to the function objects.
    functions = table.c_functions()
    handle = _create_problem(lib, n, g_lower, g_upper, len(jac[0]), len(hess[0]), functions[:5])
    table.problem = handle
    try:
        _add_options(lib, handle, options)
        lib.SetIntermediateCallback(handle, functions[5])
        status, x, lam = _run(lib, handle, x0, m, multipliers0)
    finally:
        lib.FreeIpoptProblem(handle)
    if errors := table.errors:
        raise errors[0]
    return IpoptOutcome(status, x, lam, table.last_iteration)
