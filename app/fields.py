"""Typed fields commit when the person has finished typing: Enter, leaving the field, or a pause.

What viser 1.1 sends while a person types (read in its client, ``components/NumberInput.tsx``,
``common.tsx``, ``ControlPanel/Generated.tsx``, and seen in headless chromium): a number field
(and each box of a vector field) sends its value on every keystroke that leaves a finite number
in it (``"0"``, then ``"0.5"``; ``""``, ``"-"`` or ``"1."`` send nothing new), at most one
message per 50 ms, the newest kept. Nothing is sent when the field loses focus or on Enter.
Inside a form (``gui.add_form``) Enter submits the form (a ``GuiFormSubmitMessage``, seen in
chromium); but by the client's code that message goes through the same 50 ms throttle as the
values, which keeps only the newest message: a submit within 50 ms of the last keystroke would
replace that keystroke's value, which would then never be sent (read, not observed).

So the server decides when typing is over. Each typed field (or group of fields, such as the
target's position and orientation) is a name in :class:`Commits`:

* every value from the page (re)starts the field's pause (:data:`PAUSE`);
* when the pause is over, or at once on Enter or when the focus leaves the field, the value the
  field holds is *committed*: the field's ``apply`` function validates it and puts it in force,
  or refuses it (its message under the field, and the field shows the value in force again);
* while a field is being typed in (edited, not yet committed) the server does not write it:
  :meth:`Commits.pending` tells the writer to wait.

Enter and leaving the field come from a small page script (:func:`install_page_script`): on
Enter, or when the focus leaves a form's inputs, it submits that form 120 ms later, after the
throttle has sent the field's last value (Enter's own immediate submit is held back).

The pause is measured on a clock that tests drive (:class:`ManualClock`); without a thread
(``threaded=False``) due commits run only when :meth:`Commits.run_due` is called.
"""

from __future__ import annotations

import inspect
import logging
import math
import threading
import time
from collections.abc import Callable, Iterable
from typing import Any

__all__ = [
    "HINT",
    "PAUSE",
    "Commits",
    "ManualClock",
    "install_page_script",
    "send_script",
]

log = logging.getLogger(__name__)

PAUSE = 1.5
"""Seconds without a value from the page after which a typed value is committed: longer than
the gap between keys at a person's pace. Measured here (keys sent 0.4 s apart by headless
chromium on a shared 2-core machine): the values reached the server 0.4-0.6 s apart, and over
1 s apart while the page was drawing its 3D view in software."""

SUBMIT_DELAY_MS = 120
"""The page script submits a field's form this long after Enter or leaving it: longer than
viser's 50 ms message throttle, so the field's last value has gone out first."""

HINT = (
    f"Applied when you press Enter, leave the field, or stop typing for {PAUSE:g} s; "
    "a refused value is explained below the field"
)
"""The tooltip of every typed field (each way is tested in the browser)."""

PAGE_SCRIPT = f"""
(() => {{
  if (window.__dqfabrikCommit) return;
  window.__dqfabrikCommit = true;
  const later = (form) =>
    setTimeout(() => {{ if (form.isConnected) form.requestSubmit(); }}, {SUBMIT_DELAY_MS});
  const formOf = (el) =>
    el && el.tagName === "INPUT" && el.closest ? el.closest("form") : null;
  document.addEventListener("keydown", (e) => {{
    const form = formOf(e.target);
    if (!form || e.key !== "Enter" || e.isComposing) return;
    e.preventDefault();  // the form's own submit would overtake the field's last value
    later(form);
  }}, true);
  document.addEventListener("focusout", (e) => {{
    const form = formOf(e.target);
    if (!form || (e.relatedTarget && form.contains(e.relatedTarget))) return;
    later(form);
  }}, true);
}})();
"""
"""Enter or leaving a form's inputs submits that form (after :data:`SUBMIT_DELAY_MS`)."""


class ManualClock:
    """A clock that only moves when told to (for tests): ``clock()`` is the time in seconds."""

    def __init__(self, start: float = 0.0) -> None:
        self.now = float(start)

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> float:
        self.now += float(seconds)
        return self.now


class Commits:
    """When each typed field's value is committed (see the module's docstring).

    ``clock()`` gives seconds (``time.monotonic`` in the app). ``threaded=True``: a daemon
    thread commits each field when its pause is over (and at once after :meth:`commit`).
    ``threaded=False`` (tests): nothing runs by itself; :meth:`run_due` commits what is due by
    the clock, and a :meth:`commit` is due at once.
    """

    def __init__(
        self,
        pause: float = PAUSE,
        clock: Callable[[], float] = time.monotonic,
        *,
        threaded: bool = True,
        name: str = "dqfabrik-commits",
    ) -> None:
        self.pause = float(pause)
        self.clock = clock
        self.threaded = threaded
        self._apply: dict[str, Callable[[], Any]] = {}
        self._due: dict[str, float] = {}
        self._cond = threading.Condition()
        self._closed = False
        self.edits = {}
        """Values from the page per field (each one (re)started the pause)."""
        self.applied = {}
        """Commits per field (each called the field's ``apply`` once)."""
        self._thread: threading.Thread | None = None
        if threaded:
            self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
            self._thread.start()

    # ------------------------------------------------------------------ fields

    def add(self, name: str, apply: Callable[[], Any]) -> None:
        """Field ``name`` commits by calling ``apply()`` (which reads the widget's value)."""
        with self._cond:
            self._apply[name] = apply
            self.edits.setdefault(name, 0)
            self.applied.setdefault(name, 0)

    def watch(
        self,
        name: str,
        handles: Iterable[Any],
        apply: Callable[[], Any],
        form: Any = None,
        on_edit: Callable[[Any], None] | None = None,
    ) -> None:
        """Bind viser widgets: a value from the page for any of ``handles`` is an edit of field
        ``name`` (``on_edit(event)`` decides, if given; it calls :meth:`edited` for a real
        edit); submitting ``form`` (a ``GuiFormHandle`` around them: Enter, leaving the field)
        commits it. Assignments on the server (``event.client is None``) are no edits here.

        The callbacks are coroutines: viser runs them on its event loop in the order the page's
        messages came, so a submit is never handled before the value typed just before it.
        """
        self.add(name, apply)
        edit = on_edit or (lambda _event: self.edited(name))

        async def on_update(event: Any) -> None:
            if event.client is not None:
                edit(event)

        async def on_submit(_event: Any) -> None:
            self.commit(name)

        for handle in handles:
            handle.on_update(on_update)
        if form is not None:
            form.on_submit(on_submit)

    # ------------------------------------------------------------------ events

    def edited(self, name: str) -> None:
        """A value from the page for ``name``: its pause starts (again)."""
        with self._cond:
            if name not in self._apply or self._closed:
                return
            self.edits[name] += 1
            self._due[name] = self.clock() + self.pause
            self._cond.notify_all()

    def commit(self, name: str) -> None:
        """Enter, or the focus left the field: an edited field is due now (nothing happens to a
        field that was not edited since its last commit)."""
        with self._cond:
            if name in self._due:
                self._due[name] = -math.inf
                self._cond.notify_all()

    def cancel(self, name: str) -> None:
        """Forget an edit of ``name`` (its value was replaced another way, e.g. by a drag)."""
        with self._cond:
            self._due.pop(name, None)

    def pending(self, name: str) -> bool:
        """Whether ``name`` is being typed in (edited and not yet committed): the server must
        not write the field now."""
        with self._cond:
            return name in self._due

    def due_in(self, name: str) -> float | None:
        """Seconds until ``name`` commits by itself (``None``: not pending)."""
        with self._cond:
            due = self._due.get(name)
            return None if due is None else max(due - self.clock(), 0.0)

    def flush(self, *names: str) -> list[str]:
        """Commit the pending fields among ``names`` (all pending ones without names) now, in
        this thread: a button that acts on the settings first puts in force what was typed
        (the page's focus leaves the field only as the click arrives)."""
        return self.run_due(names or None)

    def run_due(self, force: Iterable[str] | None = ()) -> list[str]:
        """Commit every field whose pause is over (or that was committed explicitly), in this
        thread; returns their names in the order they were applied. Fields in ``force`` (every
        pending field when ``force`` is ``None``) commit now if pending."""
        done = []
        while True:
            with self._cond:
                now = self.clock()
                ready = [
                    n
                    for n, t in self._due.items()
                    if t <= now or force is None or n in force  # type: ignore[operator]
                ]
                if not ready or self._closed:
                    return done
                name = min(ready, key=self._due.__getitem__)
                del self._due[name]
                self.applied[name] += 1
                apply = self._apply[name]
            try:
                apply()  # outside the lock: it takes the session's lock, and may write fields
            except Exception:
                log.exception("dqfabrik app: committing field %r failed", name)
            done.append(name)

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._due.clear()
            self._cond.notify_all()

    # ------------------------------------------------------------------ thread

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._closed:
                    if self._due:
                        wait = min(self._due.values()) - self.clock()
                        if wait <= 0:
                            break
                        self._cond.wait(wait)
                    else:
                        self._cond.wait()
                if self._closed:
                    return
            self.run_due()


def install_page_script(gui: Any) -> None:
    """Send :data:`PAGE_SCRIPT` to the page(s) of ``gui`` (a ``viser.GuiApi``: one client's,
    or the server's)."""
    send_script(gui, PAGE_SCRIPT)


def send_script(gui: Any, source: str) -> None:
    """Run ``source`` (JavaScript) in the page(s) of ``gui``, through viser's own message for
    that (it sends plotly's code the same way). ``RuntimeError`` if viser no longer has the
    message (a viser upgrade that needs this module updated)."""
    from viser import _messages

    message = getattr(_messages, "RunJavascriptMessage", None)
    if message is None or "source" not in inspect.signature(message).parameters:
        raise RuntimeError("viser has no RunJavascriptMessage(source): app/fields.py needs work")
    gui._websock_interface.queue_message(message(source=source))
