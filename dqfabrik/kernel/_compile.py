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

import functools
import hashlib
import os
import types
from collections.abc import Callable
from pathlib import Path

__all__ = ["build", "kernel", "plain_entries", "prange", "source_hash"]

prange = range
"""``range`` in plain Python; numba's parallel range in the compiled kernel."""

_KERNELS: list[Callable] = []


def kernel(
    func: Callable | None = None,
    *,
    entry: bool = False,
    parallel: bool = False,
    inline: bool = False,
    alloc: bool = False,
    plain: Callable | None = None,
):
    """Mark ``func`` as part of the kernel (it stays a plain Python function).

    ``entry``: called from outside the kernel (:func:`build` returns it); ``parallel``: has a
    ``prange`` loop; ``inline``: compiled into each caller; ``alloc``: makes arrays (see
    :func:`_dispatcher`). ``plain``: in plain Python, applied to what ``func`` returns (the
    same numbers in a storage plain Python reads faster, :func:`.layout.element_views`); the
    compiled kernel calls ``func`` itself.
    """

    def mark(f: Callable) -> Callable:
        flags = dict(entry=entry, parallel=parallel, inline=inline, alloc=alloc or entry)
        f._kernel = flags  # type: ignore[attr-defined]
        _KERNELS.append(f)
        if plain is None:
            return f

        @functools.wraps(f)
        def run_plain(*args):
            return plain(f(*args))

        f._plain = run_plain  # type: ignore[attr-defined]
        return run_plain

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
        flags = {k: f._kernel[k] for k in ("parallel", "inline", "alloc")}
        compiled[id(f)] = _dispatcher(twin, **flags)
        if not stamp_ok:
            _flush(compiled[id(f)])
        if hasattr(f, "_plain"):  # the module's name refers to the plain-Python wrapper
            compiled[id(f._plain)] = compiled[id(f)]
    # Every name that refers to a kernel function now refers to its compiled twin.
    for g in spaces.values():
        for name, value in list(g.items()):
            if id(value) in compiled and callable(value):
                g[name] = compiled[id(value)]
    _write_stamp()
    return {f.__name__: compiled[id(f)] for f in _KERNELS if f._kernel["entry"]}


def _dispatcher(func: Callable, parallel: bool, inline: bool, alloc: bool):
    """numba's dispatcher of ``func``, compiled as the kernel needs it.

    * **One version for literal and plain arguments.** numba types a constant argument
      (``aim(..., 0, 4 + j)``, a stage code) as a literal and compiles the callee once per
      literal value; with ~50 small functions that doubled the cold compile. Calls from
      compiled code here type their arguments without literals.
    * **No reference counting where no array is made** (``_nrt=False`` unless ``alloc``).
      numba's runtime counts the references to an array with an atomic operation whenever
      compiled code reads it out of a tuple or passes it on, and the stages read the chain's
      tables and the scratch arrays out of named tuples (:mod:`.layout`) at every call:
      measured on ur5, those counts were a quarter of the compiled time, and a batch solved
      42,000 position targets a second on one core with them, 98,000 without.
      Only the entry points, :func:`~.driver.scratch` and its helper make or return arrays
      (``alloc``); every array the other functions see is owned by an entry point for the
      whole call, and none outlives it. A function compiled this way must not return an
      array (a view of an argument included): its caller would count a reference that was
      never taken, and free the array while it is still in use.
    * **The stages compiled into their caller** (``inline``, numba's ``inline="always"``):
      the functions that take the named tuples, so that a tuple is not copied (nor, before
      the above, counted) at each call: 29,000 a second before, 42,000 after.
    """
    import numba
    from numba.core import types
    from numba.core.registry import CPUDispatcher

    class Dispatcher(CPUDispatcher):
        def get_call_template(self, args, kws):
            return super().get_call_template(tuple(types.unliteral(a) for a in args), kws)

    options = dict(nopython=True, nogil=True, error_model="numpy", boundscheck=False,
                   parallel=parallel)  # fmt: skip
    if inline:
        options["inline"] = "always"
    if not alloc:
        options["_nrt"] = False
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
