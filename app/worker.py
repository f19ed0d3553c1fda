"""One worker per tab that runs only the newest pending job of each kind. No viser.

Slow solves never queue up behind each other: a job submitted while another of its kind waits
replaces it, so the newest target wins. The tabs' workers take :class:`Turns`: a few jobs run
at once, the others wait in the order they asked, without holding the interpreter.

The worker runs its jobs on a thread of its own, or (``threaded=False``, for tests) holds them
until :meth:`LatestWorker.run_pending` runs them in the calling thread: a test then decides
when jobs run and sees exactly which ones wait, without racing a thread.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections import deque
from collections.abc import Callable, Collection, Iterator
from typing import Any

__all__ = ["LatestWorker", "Turns"]

log = logging.getLogger(__name__)


URGENT_RUN = 4
"""Short jobs that may go before a waiting long one, in a row (:class:`Turns`)."""


class Turns:
    """Tabs served in turn: at most ``slots`` jobs at once across the workers that share this,
    the others waiting first come, first served.

    Thirty tabs' workers that each run as soon as they have a job share Python's interpreter
    lock with viser's event loop, which reads every tab's socket: with thirty threads asking
    for it, the loop got a thirtieth of the time, the tabs' newest moves waited unread in the
    sockets, and each worker drew moves that were already stale. A waiting worker sleeps on
    an event of its own (it holds neither the lock nor the interpreter), and a finished job
    hands its slot to the longest waiting one, so no tab waits behind another's backlog.

    Short jobs (``urgent``: a drag's move, a few milliseconds) go before long ones (a lesson's
    traced solve and drawing, tens): when thirty tabs let go at once, each tab's arm reaches
    its released target in a round of short jobs instead of after every other tab's lesson.
    A long job waits behind at most :data:`URGENT_RUN` short ones in a row, so lessons are
    drawn while tabs keep dragging.
    """

    def __init__(self, slots: int = 1) -> None:
        self._lock = threading.Lock()
        self._free = slots
        self._waiting: deque[threading.Event] = deque()
        self._urgent: deque[threading.Event] = deque()
        self._passed = 0  # short jobs served in a row while a long one waited

    @contextlib.contextmanager
    def turn(self, urgent: bool = False) -> Iterator[None]:
        """Wait for a slot (first come, first served; ``urgent`` ones first), hold it for the
        ``with`` block."""
        with self._lock:
            ready = None
            if self._free > 0 and not self._waiting and not self._urgent:
                self._free -= 1
            else:
                ready = threading.Event()
                (self._urgent if urgent else self._waiting).append(ready)
        if ready is not None:
            ready.wait()
        try:
            yield
        finally:
            with self._lock:
                nxt = self._next()
                if nxt is not None:
                    nxt.set()  # the slot passes on, never freed between
                else:
                    self._free += 1

    def _next(self) -> threading.Event | None:
        """The waiter the slot passes to (caller holds the lock)."""
        if self._urgent and (not self._waiting or self._passed < URGENT_RUN):
            self._passed = self._passed + 1 if self._waiting else 0
            return self._urgent.popleft()
        self._passed = 0
        return self._waiting.popleft() if self._waiting else None

    @property
    def waiting(self) -> int:
        """Workers waiting for a slot."""
        with self._lock:
            return len(self._waiting) + len(self._urgent)


class LatestWorker:
    """Runs the newest pending job of each kind; older pending ones are dropped.

    ``handlers`` maps a kind to a function of the job's payload; when several kinds are
    pending they run in the order of ``handlers`` (a robot switch before a solve). A submit
    never blocks, and a job never runs twice in parallel: the newest target wins.

    ``threaded=True`` (the app): one daemon thread runs the jobs as they come; with ``turns``,
    the jobs of the kinds in ``in_turn`` each take a turn first (:class:`Turns`), those in
    ``urgent`` (short jobs) an urgent one. ``threaded=False`` (tests): no thread; submitted
    jobs wait (each replacing the pending job of its kind, as with the thread) until
    :meth:`run_pending` runs them in the caller's thread.
    """

    def __init__(
        self,
        handlers: dict[str, Callable[[Any], None]],
        name: str = "worker",
        *,
        threaded: bool = True,
        turns: Turns | None = None,
        in_turn: Collection[str] = (),
        urgent: Collection[str] = (),
    ) -> None:
        self._handlers = dict(handlers)
        self._turns = turns
        self._in_turn = frozenset(in_turn)
        self._urgent = frozenset(urgent)
        self._pending: dict[str, Any] = {}
        self._cond = threading.Condition()
        self._running = False
        self._closed = False
        self.threaded = threaded
        self.submitted = {k: 0 for k in handlers}
        self.ran = {k: 0 for k in handlers}
        self._thread: threading.Thread | None = None
        if threaded:
            self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
            self._thread.start()

    @property
    def dropped(self) -> dict[str, int]:
        """Jobs replaced before they ran, per kind."""
        with self._cond:
            return {k: self.submitted[k] - self.ran[k] - int(k in self._pending) for k in self.ran}

    def submit(self, kind: str, payload: Any = None) -> None:
        """Queue ``payload`` as the newest job of ``kind`` (replacing a pending one)."""
        if kind not in self._handlers:
            raise KeyError(f"unknown job kind {kind!r}; known: {list(self._handlers)}")
        with self._cond:
            if self._closed:
                return
            self._pending[kind] = payload
            self.submitted[kind] += 1
            self._cond.notify_all()

    def discard(self, kind: str) -> None:
        """Drop a pending job of ``kind`` (one that a newer job of another kind supersedes)."""
        with self._cond:
            if self._pending.pop(kind, None) is not None:
                self.ran[kind] += 1  # counted as handled, not as dropped by a newer one
                self._cond.notify_all()

    def pending(self, kind: str) -> bool:
        """Whether a job of ``kind`` waits (a long job can check this to give way)."""
        with self._cond:
            return kind in self._pending

    def pending_payload(self, kind: str) -> Any:
        """The payload of the job of ``kind`` that waits (``KeyError`` if none does)."""
        with self._cond:
            return self._pending[kind]

    def run_pending(self) -> int:
        """Run the pending jobs in this thread, in the handlers' order, until none waits (jobs
        that the jobs submit included); returns how many ran. Only without a thread."""
        if self.threaded:
            raise RuntimeError("a threaded LatestWorker runs its jobs on its own thread")
        count = 0
        while True:
            with self._cond:
                job = self._take()
                if job is None:
                    return count
            self._execute(*job)
            count += 1

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until nothing is pending or running; ``False`` on timeout. Without a thread,
        nothing else would run the pending jobs: they run now, in this thread."""
        if not self.threaded:
            self.run_pending()
            return True
        end = time.monotonic() + timeout
        with self._cond:
            while self._pending or self._running:
                left = end - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)
            return True

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread after the job that runs (pending jobs are dropped)."""
        with self._cond:
            self._closed = True
            self._pending.clear()
            self._cond.notify_all()
        thread = self._thread
        if thread is not None and threading.current_thread() is not thread:
            thread.join(timeout)

    def _take(self, kinds: Collection[str] | None = None) -> tuple[str, Any] | None:
        """The next job to run (of ``kinds`` only, if given), marked as running (caller holds
        the condition)."""
        if self._closed or not self._pending:
            return None
        kind = next(
            (k for k in self._handlers if k in self._pending and (kinds is None or k in kinds)),
            None,
        )
        if kind is None:
            return None
        payload = self._pending.pop(kind)
        self._running = True
        self.ran[kind] += 1
        return kind, payload

    def _execute(self, kind: str, payload: Any) -> None:
        try:
            self._handlers[kind](payload)
        except Exception:  # a failing job must not kill the session's worker
            log.exception("dqfabrik app: job %r failed", kind)
        finally:
            with self._cond:
                self._running = False
                self._cond.notify_all()

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._pending and not self._closed:
                    self._cond.wait()
                if self._closed:
                    self._cond.notify_all()
                    return
                kind = next(k for k in self._handlers if k in self._pending)
                job = None if self._turns is not None and kind in self._in_turn else self._take()
            if job is not None:
                self._execute(*job)
                continue
            # A job that takes turns is taken once the turn has come, so it is the newest of
            # its kind then (moves that came while the tab waited replaced it).
            with self._turns.turn(urgent=kind in self._urgent):
                with self._cond:
                    job = self._take(self._in_turn)
                if job is not None:
                    self._execute(*job)
