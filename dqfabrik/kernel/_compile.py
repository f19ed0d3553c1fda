"""One source, two ways to run it: the kernel's functions as plain Python, or compiled by numba.

Every function of the kernel is written once, in plain Python over numpy arrays and scalars,
and marked with :func:`kernel`. Imported normally, the modules *are* the plain-Python solver
(it answers while the compile runs, with ``DQFABRIK_JIT=0``, and where numba is missing).
:func:`build` makes the compiled twin of the same code objects: for each module a copy of its
globals in which every kernel function is replaced by its numba dispatcher (and ``prange`` by
numba's), so that compiled code only ever calls compiled code. Nothing is transcribed; a test
checks that both give the same answers.
"""

from __future__ import annotations

import hashlib
import os
import types
from collections.abc import Callable
from pathlib import Path

__all__ = ["build", "kernel", "plain_entries", "prange", "source_hash"]

prange = range
"""``range`` in plain Python; numba's parallel range in the compiled kernel."""

_KERNELS: list[Callable] = []


def kernel(func: Callable | None = None, *, entry: bool = False, parallel: bool = False):
    """Mark ``func`` as part of the kernel (it stays a plain Python function).

    ``entry``: called from outside the kernel (:func:`build` returns it); ``parallel``: has a
    ``prange`` loop.
    """

    def mark(f: Callable) -> Callable:
        f._kernel = {"entry": entry, "parallel": parallel}  # type: ignore[attr-defined]
        _KERNELS.append(f)
        return f

    return mark if func is None else mark(func)


def plain_entries() -> dict[str, Callable]:
    """The entry points as plain Python functions, by name."""
    return {f.__name__: f for f in _KERNELS if f._kernel["entry"]}


def source_hash() -> str:
    """A hash of every file that defines kernel functions (numba's cache checks only a
    function's own file, not the files of the functions it calls: see :func:`build`)."""
    h = hashlib.sha256()
    for path in sorted({Path(f.__code__.co_filename) for f in _KERNELS}):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def build() -> dict[str, Callable]:
    """Compile the kernel; returns the compiled entry points by name (blocking).

    numba compiles each function at its first call (the caller makes one with the argument
    types every solve passes, so one compile serves every option). numba's on-disk cache
    makes a second process's build a load. numba checks only the timestamp of a function's
    own file, so a change in any kernel file would leave a stale caller in the cache: the
    cache is flushed whenever :func:`source_hash` changes.
    """
    import numba

    spaces: dict[str, dict] = {}
    compiled: dict[int, Callable] = {}
    stamp_ok = _stamp_matches()
    for f in _KERNELS:
        g = spaces.get(f.__module__)
        if g is None:
            g = spaces[f.__module__] = dict(vars(__import__(f.__module__, fromlist=["_"])))
            g["prange"] = numba.prange
        twin = types.FunctionType(f.__code__, g, f.__name__, f.__defaults__, f.__closure__)
        twin.__qualname__, twin.__module__, twin.__doc__ = f.__qualname__, f.__module__, f.__doc__
        compiled[id(f)] = _dispatcher(twin, f._kernel["parallel"])
        if not stamp_ok:
            _flush(compiled[id(f)])
    # Every name that refers to a kernel function now refers to its compiled twin.
    for g in spaces.values():
        for name, value in list(g.items()):
            if id(value) in compiled and callable(value):
                g[name] = compiled[id(value)]
    _write_stamp()
    return {f.__name__: compiled[id(f)] for f in _KERNELS if f._kernel["entry"]}


def _dispatcher(func: Callable, parallel: bool):
    """numba's dispatcher of ``func``, compiling one version for literal and plain arguments.

    numba types a constant argument (``aim(..., 0, 4 + j)``, a stage code) as a literal and
    compiles the callee once per literal value; with ~50 small functions that doubled the
    cold compile. Calls from compiled code here type their arguments without literals.
    """
    import numba
    from numba.core import types
    from numba.core.registry import CPUDispatcher

    class Dispatcher(CPUDispatcher):
        def get_call_template(self, args, kws):
            return super().get_call_template(tuple(types.unliteral(a) for a in args), kws)

    options = dict(nopython=True, nogil=True, error_model="numpy", boundscheck=False,
                   parallel=parallel)  # fmt: skip
    try:
        d = Dispatcher(py_func=func, targetoptions=options)
        d.enable_caching()
        return d
    except Exception:  # noqa: BLE001 - another numba: its own dispatcher (slower to compile)
        return numba.njit(cache=True, **options)(func)


def _stamp_path() -> Path:
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path(__file__).parent / "__pycache__")
    return Path(base) / "dqfabrik-kernel.stamp"


def _stamp_matches() -> bool:
    try:
        return _stamp_path().read_text() == source_hash()
    except OSError:
        return False


def _write_stamp() -> None:
    try:
        _stamp_path().parent.mkdir(parents=True, exist_ok=True)
        _stamp_path().write_text(source_hash())
    except OSError:
        pass  # a read-only install: numba then caches elsewhere or not at all


def _flush(dispatcher) -> None:
    cache = getattr(dispatcher, "_cache", None)
    try:
        cache.flush()
    except Exception:  # noqa: BLE001 - a numba without this internal: nothing to flush
        pass
