"""numba's `njit` for the core, with an on-disk cache that cannot serve code older than its source.

numba's own cache is keyed by the compiled function's file alone: after an edit to kinematics.py, a
filter step that calls it (and inlined it) would still be loaded, stale, from the step's cache. Here
every compiled function of the core is cached in a directory named after a hash of all the core's
sources (and numba's version): any edit to any of them selects a new, empty directory, so nothing
compiled from older sources is ever loaded. Old directories are left for the user to delete.

Where: `$NUMBA_CACHE_DIR/uav_attitude_est/<hash>` if NUMBA_CACHE_DIR is set, else
`$XDG_CACHE_HOME/uav_attitude_est/numba/<hash>` (default `~/.cache/...`). If that folder cannot be
created, numba falls back to its usual locations (beside the sources, or its user-wide cache).
Set `NUMBA_DISABLE_JIT=1` to run everything as plain Python (for debugging).

Every compiled function contracts a * b + c into one fused multiply-add where LLVM finds it
(`fastmath={"contract"}`: one rounding instead of two, nothing else of fastmath: no reassociation,
NaN and infinity kept) and uses numpy's error model (a division by zero gives inf or NaN instead of
a check and an exception on every division).

Why the per-sample helpers of a compiled loop are `inline` (numba inlines them before compiling),
not separate `njit` functions: numba links a callee into each caller's module as a weak
(linkonce_odr) copy, optimized again there. In a process that compiled them, a call that LLVM did
not inline can reach the callee's own compiled copy; in one that loaded the caller from the cache,
the caller's copy. With `contract` the two copies may fuse different multiply-adds: the estimates of
a freshly compiled process and of a cached one then differed by a few ulps per step (5e-14 rad over
a bag; issue 9). Inlined, the step is one function compiled once, and both give the same bits.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import sys
from pathlib import Path

# numba imports `coverage` at its own import whenever it is installed (colcon-core brings it, through
# pytest-cov), only to report the lines it compiles to a running coverage measurement, which it does
# only with NUMBA_JIT_COVERAGE=1. Every measurement (`coverage run`, pytest-cov, COVERAGE_PROCESS_START)
# imports coverage before the code it measures, so if it is not imported yet nothing is measuring:
# numba is then imported as if coverage were not installed, which saves 0.04-0.08 s of CPU on every
# start (issue 9, BENCHMARKS.md "Node start-up"). `import coverage` afterwards works as always
# (test_package_layout.py).
_COVERAGE_HIDDEN = "coverage" not in sys.modules and not os.environ.get("NUMBA_JIT_COVERAGE")
if _COVERAGE_HIDDEN:
    sys.modules["coverage"] = None  # an import of it raises ImportError, as when it is not installed
try:
    import numba
    from numba.core.caching import CacheImpl, FunctionCache, UserProvidedCacheLocator
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.runtime import rtsys
finally:
    if _COVERAGE_HIDDEN:
        del sys.modules["coverage"]
import numpy as np  # noqa: E402
import scipy  # noqa: E402 - numba imported it already

CORE_DIR = Path(__file__).resolve().parent


def source_hash() -> str:
    """sha256 (16 hex digits) of every .py file of the core, in path order, and numba's version."""
    h = hashlib.sha256(numba.__version__.encode())
    for path in sorted(CORE_DIR.rglob("*.py")):
        h.update(str(path.relative_to(CORE_DIR)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "uav_attitude_est"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uav_attitude_est" / "numba"


CACHE_DIR = cache_root() / source_hash()


@functools.cache
def _in_core(py_file: str) -> bool:
    return Path(py_file).resolve().is_relative_to(CORE_DIR)


class _SourceHashLocator(UserProvidedCacheLocator):
    """Caches the core's functions under CACHE_DIR; declines every other file (numba's usual locators).

    numba makes a locator for every compiled function at its definition (65 in the modules a node
    imports, in 6 files and 2 folders): the core's path is resolved once per file, and the cache
    folder checked writable (numba's check writes a temporary file in it) once per folder and
    process, not per function: 0.3 ms a function on a slow machine (issue 9, BENCHMARKS.md
    "Session 7: warm start")."""

    _writable: set[str] = set()  # cache folders checked in this process

    def __init__(self, py_func, py_file) -> None:
        super().__init__(py_func, py_file)
        self._cache_path = str(CACHE_DIR / self.get_suitable_cache_subpath(py_file))

    def ensure_cache_path(self) -> None:
        if self._cache_path in self._writable:
            os.makedirs(self._cache_path, exist_ok=True)  # still there (a save after the folder was deleted)
            return
        super().ensure_cache_path()
        self._writable.add(self._cache_path)

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_core(py_file):
            return None
        return super(UserProvidedCacheLocator, cls).from_function(py_func, py_file)


BLAS_MODULE = "scipy.linalg.cython_blas"


def load_blas_module() -> None:
    """Load scipy's BLAS function-pointer module by itself, before numba's BLAS check imports it.

    At its first call of any compiled function, even one loaded from the cache, numba builds its
    contexts, and one of the modules it imports then (numba.np.arraymath) checks that BLAS is there
    by importing `scipy.linalg.cython_blas`. Imported by name, that runs its package first:
    scipy.linalg's `__init__`, which imports scipy's array-API layer, which touches every numpy
    submodule (numpy.f2py, ...): 0.2 s of CPU on a start, a fifth of a warm node start (issue 9,
    BENCHMARKS.md "Node start-up"). The module itself, a Cython extension, needs nothing of its
    package: loaded here from its file and put in `sys.modules` under its own name, the import in
    numba's check finds it, and so do numba's BLAS wrappers (they look the functions up in it by
    its name; LAPACK's, in scipy.linalg.cython_lapack, import their module as usual when used). It
    is the same module: BLAS is really there for any compiled function that uses it, and `import
    scipy.linalg` later works as always (test_package_layout.py). The one
    difference: `scipy.linalg.cython_blas` is then not an attribute of the package (`import
    scipy.linalg.cython_blas as blas` gives it). If the file is not where scipy keeps it, nothing
    is done and numba imports it as usual.
    """
    if BLAS_MODULE in sys.modules:
        return
    spec = importlib.machinery.PathFinder.find_spec(BLAS_MODULE, [str(Path(scipy.__file__).parent / "linalg")])
    if spec is None:
        return
    module = importlib.util.module_from_spec(spec)
    sys.modules[BLAS_MODULE] = module
    try:
        spec.loader.exec_module(module)
    except Exception:  # noqa: BLE001 - a scipy whose module needs its package: numba's own import then
        del sys.modules[BLAS_MODULE]


load_blas_module()

if _SourceHashLocator not in CacheImpl._locator_classes:
    CacheImpl._locator_classes.insert(0, _SourceHashLocator)

njit = numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
# For a function called once per sample: numba inlines it into its caller before compiling, so the
# step is compiled as one function (same bits fresh and cached, module docstring), and the pairs of
# reference count updates around a call with an array argument (a row view of the inputs or outputs)
# cancel out; as a separate call each costs two atomic updates per sample (issue 9, BENCHMARKS.md).
inline = numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"contract"}, inline="always")


def record(dtype: np.dtype) -> np.ndarray:
    """A one-element array of the record `dtype`, zeroed: a filter's state, scratch or packed parameters.

    The compiled functions read and write its fields as attributes (`state.t_prev`), as numba allows on
    a record. With NUMBA_DISABLE_JIT they run as plain Python, where only a record of a np.recarray
    (np.record) has attributes: the array is then viewed as one, the same memory and dtype."""
    array = np.zeros(1, dtype)
    return array.view(np.recarray) if numba.config.DISABLE_JIT else array


def load_cached(dispatcher, *args) -> bool:
    """Load `dispatcher`'s machine code for these arguments' types from numba's cache, without
    building numba's compiler contexts; False (nothing done) if the cache does not hold it.

    A compiled function's first call, even one numba then finds in its cache, first builds numba's
    typing and target contexts (`BaseContext.refresh`: it imports and registers every
    implementation numba has, numba.np.arraymath, numba.typed, ...) and reads the entry points
    of every installed distribution (numba's extensions): about 0.3 s of CPU of a node's warm
    start on a slow machine, a quarter of it (issue 9, BENCHMARKS.md "Session 7: warm start").
    Loading a cached function needs neither: only numba's runtime (NRT, which the cached code
    calls) and the code generator. This does what numba's `Dispatcher.compile` does on a cache
    hit, under numba's compiler lock, with the runtime initialized instead of the contexts
    refreshed: the same cached object code, the same overload (a later call with these types
    runs it directly; the cache hit is counted as numba counts it). A later compilation in the
    process (another signature, a cache miss) builds the contexts as usual: numba's compiler
    refreshes them itself. Without a cache (NUMBA_DISABLE_JIT, a function not cached) it does
    nothing and says False; so does a numba whose internals moved (renamed or re-signed: then the
    call compiles or loads the usual way).
    """
    cache = getattr(dispatcher, "_cache", None)
    if not isinstance(cache, FunctionCache):
        return False
    try:
        argtypes = tuple(dispatcher.typeof_pyval(a) for a in args)
        with global_compiler_lock:
            if argtypes in dispatcher.overloads:
                return True
            rtsys.initialize(dispatcher.targetctx)
            result = cache._load_overload(argtypes, dispatcher.targetctx)
            if result is None:
                return False
            dispatcher._cache_hits[argtypes] += 1
            dispatcher.targetctx.insert_user_function(result.entry_point, result.fndesc, [result.library])
            dispatcher.add_overload(result)
    except (AttributeError, TypeError, KeyError):  # another numba's internals (numba is not pinned)
        return False
    return True
