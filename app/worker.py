"""One worker thread per tab that runs only the newest pending job of each kind. No viser.

Slow solves never queue up behind each other: a job submitted while another of its kind waits
replaces it, so the newest target wins.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = ["LatestWorker"]

log = logging.getLogger(__name__)


class LatestWorker:
    """One thread that runs the newest pending job of each kind; older pending ones are dropped.

    ``handlers`` maps a kind to a function of the job's payload; when several kinds are
    pending they run in the order of ``handlers`` (a robot switch before a solve). A submit
    never blocks, and a job never runs twice in parallel: the newest target wins.
    """

    def __init__(self, handlers: dict[str, Callable[[Any], None]], name: str = "worker") -> None:
        self._handlers = dict(handlers)
        self._pending: dict[str, Any] = {}
        self._cond = threading.Condition()
        self._running = False
        self._closed = False
        self.submitted = {k: 0 for k in handlers}
        self.ran = {k: 0 for k in handlers}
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

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until nothing is pending or running; ``False`` on timeout."""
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
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._pending and not self._closed:
                    self._cond.wait()
                if self._closed:
                    self._cond.notify_all()
                    return
                kind = next(k for k in self._handlers if k in self._pending)
                payload = self._pending.pop(kind)
                self._running = True
                self.ran[kind] += 1
            try:
                self._handlers[kind](payload)
            except Exception:  # a failing job must not kill the session's worker
                log.exception("dqfabrik app: job %r failed", kind)
            finally:
                with self._cond:
                    self._running = False
                    self._cond.notify_all()
