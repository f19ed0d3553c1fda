"""Memory a closed tab held, given back to the machine. No viser.

A tab's session is many small objects (panel handles, scene handles, trace arrays) that point at
each other, and viser keeps an unfinished upload's parts until the tab goes. When a tab closes,
Python frees them only when its cycle collector next runs, and the C allocator keeps freed pages
for reuse instead of returning them: a server that held 100 tabs kept all of their memory after
they closed (measured with ``python -m app.load --scenario uploads``, 245 MiB before, 602 MiB
after). Two measures:

* :func:`limit_arenas`, at start: glibc gives each thread that allocates its own heap (an arena,
  up to eight per core); a class's 60 session threads spread a tab's memory over many of them,
  and a heap can only shrink from its top. Two arenas keep it together.
* :class:`GiveBack`: a moment after the last tab of a burst closed, one cycle collection and
  ``malloc_trim(0)`` (free pages of every arena back to the system).

Both are glibc calls (Linux); elsewhere they do nothing. They return what the C allocator
holds, but Python's own allocator (pymalloc) keeps small objects in 1 MiB arenas of its own and
frees an arena only when every object in it has gone: a few objects that outlive a tab (a cache
entry, a thread's parser) keep its arenas. 40 tabs opened and closed left 42 more arenas, with
0.2 MB of objects in them. So a third:

* :func:`use_c_allocator`: the server re-runs itself once with ``PYTHONMALLOC=malloc`` (the C
  allocator for every object), whose free pages :func:`trim` can return one by one. Measured
  with ``python -m app.load --scenario uploads``: 249 MiB before 100 tabs, 280 after (Python's
  allocator: 245, 353); a class of 30 dragging gave p90 232-265 ms with it and 199 ms without,
  within the spread of runs.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
import sys
import threading

__all__ = ["GiveBack", "limit_arenas", "trim", "use_c_allocator"]

M_ARENA_MAX = -8  # mallopt's parameter number, from glibc's malloc.h
ARENAS = 2
"""Heaps glibc may make for the server's threads (its default: eight per core)."""


def _libc() -> ctypes.CDLL | None:
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
    except OSError:
        return None
    return libc if libc is not None and hasattr(libc, "malloc_trim") else None


_LIBC = _libc()


def limit_arenas(arenas: int = ARENAS) -> bool:
    """Let glibc make at most ``arenas`` heaps for threads started from now on; whether it
    took the setting (``False`` without glibc)."""
    return bool(_LIBC is not None and _LIBC.mallopt(M_ARENA_MAX, arenas) == 1)


def trim() -> bool:
    """Collect Python's unreachable cycles, then return the C heap's free pages to the system;
    whether any were returned (``False`` without glibc)."""
    gc.collect()
    return bool(_LIBC is not None and _LIBC.malloc_trim(0) == 1)


class GiveBack:
    """:func:`trim` ``delay`` seconds after the last :meth:`soon` (a burst of closing tabs
    costs one collection), on a thread of its own: a full collection of a large heap takes a
    tenth of a second, which the event loop must not spend."""

    def __init__(self, delay: float = 1.0) -> None:
        self.delay = delay
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None
        self.runs = 0
        self.ran = threading.Event()  # set after each trim

    def soon(self) -> None:
        """Ask for a trim ``delay`` seconds from now (an earlier request that waits moves)."""
        with self._lock:
            if self._timer is not None:
                self._timer.cancel()
            self._timer = threading.Timer(self.delay, self._run)
            self._timer.daemon = True
            self._timer.start()

    def _run(self) -> None:
        with self._lock:
            self._timer = None
        trim()
        self.runs += 1
        self.ran.set()


def use_c_allocator() -> None:
    """Re-run this program (the same interpreter and command line) with ``PYTHONMALLOC=malloc``,
    unless ``PYTHONMALLOC`` is set already (the user's choice, or this is the re-run) or glibc
    is not there to trim (then it would gain nothing). Call it first thing: the process is
    replaced, nothing after the call runs in it."""
    if _LIBC is None or os.environ.get("PYTHONMALLOC") or not sys.executable:
        return
    argv = getattr(sys, "orig_argv", None)
    if not argv:
        return
    os.environ["PYTHONMALLOC"] = "malloc"
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, *argv[1:]])
