"""The solver, written once: scalar loops over one target, read beside the paper.

A walk through the files for a reader with the paper open:

* :mod:`.algebra`: quaternions and dual quaternions for one pose (eq. 3, 7, 12-16) and the
  forward kinematics (eq. 13-15).
* :mod:`.joints`: one joint's move: the aim about its axis (eq. 5, 19, 22-24), its limits
  (eq. 32-33), the turn of the points it carries (eq. 29-31).
* :mod:`.fabrik`: Algorithm 1's forward and backward stages over the paper's joint groups,
  and Algorithm 2 (eq. 34-38).
* :mod:`.ccd`: the DQ CCD sweep, its orders and aims.
* :mod:`.refine`: the optional damped-least-squares stage (beyond the paper).
* :mod:`.driver`: the loop: pre-iteration, iterations, the post-iteration error, stalls,
  restarts, the answer; and the loop over many targets.
* :mod:`.trace`: the rows a traced solve records, per stage or per joint turn.
* :mod:`.targets`, :mod:`.random`: the check of a target's numbers; the seeded restarts.
* :mod:`.tables`, :mod:`.layout`: a chain and its options as the arrays the loops read.

The same source runs two ways (:mod:`._compile`): as plain Python, and compiled by numba
(``cache=True``, ``nogil``; ``prange`` over targets). The first solve starts the compile in a
background thread; until it is ready, and with ``DQFABRIK_JIT=0`` or without numba, the
plain-Python functions answer, with the same results.
"""

from __future__ import annotations

import os
import threading
import time

import numpy as np

from . import driver, point_fabrik  # noqa: F401 - every kernel module, so build() sees them
from ._compile import plain_entries
from .layout import TABLE_ELEMENTS, Settings, Tables, element_views, trace_arrays

__all__ = ["compile_status", "solve_many", "solve_one", "warmup"]

_PLAIN = plain_entries()
_lock = threading.Lock()
_thread: threading.Thread | None = None
_entries: dict | None = None
_state = "idle"  # idle, compiling, ready, failed
_error: BaseException | None = None
_started: float | None = None
_took: float | None = None


_ENABLED = os.environ.get("DQFABRIK_JIT", "1").strip() != "0"


def enabled() -> bool:
    """False when ``DQFABRIK_JIT=0`` was set when dqfabrik was imported: plain Python only."""
    return _ENABLED


def compile_status() -> dict[str, object]:
    """``state`` (``"disabled"``, ``"idle"``, ``"compiling"``, ``"ready"``, ``"failed"``),
    seconds ``elapsed`` since the compile started (or ``took`` once done), and the error."""
    state = "disabled" if not enabled() else _state
    out: dict[str, object] = {"state": state}
    if _started is not None:
        out["elapsed"] = (time.monotonic() - _started) if _took is None else _took
    if _error is not None:
        out["error"] = f"{type(_error).__name__}: {_error}"
    return out


def _compile() -> None:
    global _entries, _state, _error, _took
    try:
        from ._compile import build

        entries = build()
        _warm(entries)
        _entries = entries
        _state = "ready"
    except Exception as exc:  # noqa: BLE001 - numba missing or broken: stay on plain Python
        _error = exc
        _state = "failed"
    finally:
        _took = time.monotonic() - (_started or time.monotonic())


def _start() -> None:
    global _thread, _state, _started
    with _lock:
        if _state != "idle" or not enabled():
            return
        _state = "compiling"
        _started = time.monotonic()
        _thread = threading.Thread(target=_compile, name="dqfabrik-compile", daemon=True)
        _thread.start()


def warmup(block: bool = True) -> bool:
    """Compile the kernel now (or load it from numba's cache), in a background thread.

    ``block``: wait for it. Returns whether the compiled kernel is ready; always False with
    ``DQFABRIK_JIT=0``. Until it is ready, solves run the same code as plain Python.
    """
    _start()
    if block and _thread is not None:
        _thread.join()
    return _state == "ready" and enabled()


def _entry(name: str, compiled: bool | None):
    """The entry point ``name`` to call, and whether it is the compiled one (see
    :func:`solve_one`'s ``compiled``)."""
    if _state == "ready" and _ENABLED and compiled is not False:
        return _entries[name], True
    if compiled is None:
        if _state == "idle":
            _start()
        use = False
    else:
        use = compiled and warmup(block=True)
    if use:
        return _entries[name], True
    return _PLAIN[name], False


def call(name: str, *args: object, compiled: bool | None = None) -> tuple[object, bool]:
    """The kernel entry point ``name`` called with ``args``; returns its result and whether
    the compiled kernel ran it (``compiled`` as for :func:`solve_one`)."""
    fn, use = _entry(name, compiled)
    if use:
        return _call(fn, args), True
    with np.errstate(all="ignore"):
        return fn(*args), False


def solve_one(
    tb: Tables,
    st: Settings,
    raw: np.ndarray,
    q0: np.ndarray,
    seed: int,
    rows: int,
    compiled: bool | None = None,
) -> tuple:
    """Solve the target ``raw`` (3, 8 or 16 float64) from ``q0 (dof,)``, keeping up to
    ``rows`` trace rows. Returns ``(status, q, limited, stats, errs, trace arrays,
    compiled)`` (see :func:`.driver.solve_core`).

    ``compiled``: None runs the compiled kernel when it is ready (and starts its compile if it
    has not started), False the plain-Python one, True the compiled one (compiling first if
    need be; the plain one when it cannot be had).
    """
    fn, use = _entry("solve_one", compiled)
    return _solve_one(fn, use, tb, st, raw, q0, seed, rows)


_NO_TRACE: dict[int, tuple] = {}


def _solve_one(fn, use, tb, st, raw, q0, seed, rows):
    n = q0.shape[0]
    if rows:
        tr = trace_arrays(rows, n)
    else:  # never written to: one set per chain size
        tr = _NO_TRACE.get(n) or _NO_TRACE.setdefault(n, trace_arrays(0, n))
    q = np.empty(n)
    limited = np.empty(n, dtype=np.bool_)
    stats = np.zeros(5, dtype=np.int64)
    errs = np.empty(2)
    args = (tb, st, raw, q0, np.uint64(seed), tr, q, limited, stats, errs)
    if use:
        direct = _DIRECT.get(id(fn))  # _call's short way written out: a solve's hot path
        try:
            status = direct(*args)
        except TypeError:  # not made yet (None), or an argument of another type
            status = _call(fn, args)
    else:
        with np.errstate(all="ignore"):  # uint64 hashing wraps, as it does compiled
            status = fn(element_views(tb, TABLE_ELEMENTS), *args[1:])
    return status, q, limited, stats, errs, tr, use


def solve_many(
    tb: Tables,
    st: Settings,
    raw: np.ndarray,
    q0: np.ndarray,
    seed: int,
    compiled: bool | None = None,
) -> tuple:
    """Solve every target ``raw (N, m)`` from ``q0 (N, dof)``; in parallel when compiled.
    Returns ``(status (N,), q, limited, stats, errs, compiled)``."""
    fn, use = _entry("solve_many", compiled)
    return _solve_many(fn, use, tb, st, raw, q0, seed)


def _solve_many(fn, use, tb, st, raw, q0, seed):
    n_targets, n = q0.shape
    q = np.empty((n_targets, n))
    limited = np.empty((n_targets, n), dtype=np.bool_)
    stats = np.zeros((n_targets, 5), dtype=np.int64)
    errs = np.empty((n_targets, 2))
    status = np.zeros(n_targets, dtype=np.int64)
    tr = _NO_TRACE.get(n) or _NO_TRACE.setdefault(n, trace_arrays(0, n))
    if not use:
        tb = element_views(tb, TABLE_ELEMENTS)  # plain Python reads them faster
        args = (tb, st, raw, q0, np.uint64(seed), tr, q, limited, stats, errs, status, 1)
        with np.errstate(all="ignore"):
            fn(*args)
        return status, q, limited, stats, errs, use
    import numba

    # Threads only where each gets some work (a thread with none still holds up the batch
    # at the end of the parallel loop until the OS schedules it); a few runs per thread.
    before = numba.get_num_threads()
    threads = max(1, min(before, n_targets // 64))
    parts = min(n_targets, 4 * threads) if n_targets else 1
    args = (tb, st, raw, q0, np.uint64(seed), tr, q, limited, stats, errs, status, parts)
    numba.set_num_threads(threads)
    try:
        _call(fn, args)
    finally:
        numba.set_num_threads(before)
    return status, q, limited, stats, errs, use


_DIRECT: dict[int, object] = {}


def _call(dispatcher, args: tuple):
    """``dispatcher(*args)``, through its compiled entry point once it has exactly one
    signature: every call passes the same types (one compile serves every option), so the
    dispatcher's type matching (about 6 us a call, a sixth of a solve) can be skipped. An
    argument of another type makes the entry point raise TypeError; the dispatcher answers."""
    direct = _DIRECT.get(id(dispatcher))
    if direct is not None:
        try:
            return direct(*args)
        except TypeError:
            pass
    out = dispatcher(*args)
    if len(dispatcher.signatures) == 1:
        _DIRECT[id(dispatcher)] = dispatcher.overloads[dispatcher.signatures[0]].entry_point
    return out


def _warm(entries: dict) -> None:
    """Compile both entry points for the argument types every call passes, on a 2-joint arm."""
    from ..chain import Chain
    from ..options import Options
    from .tables import settings_for, tables_for

    chain = Chain(
        axes=np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]),
        offsets=np.array([[1.0, 0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0.2, 0, 0],
                          [1, 0, 0, 0, 0, 0.15, 0, 0]]),
        lower=np.array([-2.0, -2.0]),
        upper=np.array([2.0, 2.0]),
    )  # fmt: skip
    tb = tables_for(chain, True, False)
    st = settings_for(chain, Options(max_iter=3), False, 1)
    raw = np.array([0.3, 0.1, 0.0])
    _solve_one(entries["solve_one"], True, tb, st, raw, np.zeros(2), 0, 8)
    _solve_many(entries["solve_many"], True, tb, st, raw[None], np.zeros((1, 2)), 0)
