"""Typed fields commit when the typing is over (app.fields), on a clock the tests move.

The first tests drive :class:`~app.fields.Commits` alone; the others type into a session's
panel as the page does (the widget takes the page's value, then its callbacks run with the
client set), one keystroke's value at a time, 0.4 s apart on the session's clock, and read what
is in force: the lesson's settings, the field's value, the message under it, the lesson jobs.
No thread runs: due commits and jobs run when a test drains the session.
"""

from __future__ import annotations

import asyncio
import threading
from types import SimpleNamespace

import numpy as np
import pytest
import viser

from app.fields import HINT, PAGE_SCRIPT, PAUSE, Commits, ManualClock, install_page_script
from app.robot import shipped_specs
from app.session import Session

KEY = 0.4
"""Seconds between two keystrokes: a person's pace."""


def _commits() -> tuple[Commits, ManualClock, list[str]]:
    clock = ManualClock()
    applied: list[str] = []
    c = Commits(clock=clock, threaded=False)
    c.add("a", lambda: applied.append("a"))
    c.add("b", lambda: applied.append("b"))
    return c, clock, applied


def test_a_value_commits_after_the_pause_and_not_before():
    c, clock, applied = _commits()
    for _ in range(5):  # five keystrokes, a person's pace: the pause restarts each time
        c.edited("a")
        clock.advance(KEY)
        assert c.run_due() == [] and c.pending("a")
    clock.advance(PAUSE - KEY - 1e-6)
    assert c.run_due() == [] and c.pending("a")
    clock.advance(2e-6)
    assert c.run_due() == ["a"] and applied == ["a"] and not c.pending("a")
    assert c.edits["a"] == 5 and c.applied["a"] == 1
    clock.advance(10 * PAUSE)
    assert c.run_due() == []  # committed once


def test_enter_or_leaving_commits_at_once_and_only_an_edited_field():
    c, clock, applied = _commits()
    c.commit("a")  # focus in and out without typing: nothing to commit
    assert c.run_due() == [] and applied == []
    c.edited("a")
    c.edited("b")
    c.commit("a")
    assert c.run_due() == ["a"] and c.pending("b")
    clock.advance(PAUSE)
    assert c.run_due() == ["b"] and applied == ["a", "b"]


def test_fields_are_independent_and_a_cancelled_edit_never_commits():
    c, clock, applied = _commits()
    c.edited("a")
    clock.advance(1.0)
    c.edited("b")
    assert c.due_in("a") == pytest.approx(PAUSE - 1.0) and c.due_in("b") == pytest.approx(PAUSE)
    clock.advance(PAUSE - 1.0)
    assert c.run_due() == ["a"]
    c.cancel("b")
    clock.advance(PAUSE)
    assert c.run_due() == [] and applied == ["a"] and c.due_in("b") is None


def test_flush_commits_what_is_pending_now():
    """A button that acts on the settings first commits what was typed (all, or the named)."""
    c, clock, applied = _commits()
    c.edited("a")
    c.edited("b")
    assert c.flush("b") == ["b"] and c.pending("a")
    assert c.flush() == ["a"] and applied == ["b", "a"]
    assert c.flush() == []  # nothing pending: nothing happens


def test_a_failing_apply_is_logged_and_the_others_still_commit(caplog):
    clock = ManualClock()
    c = Commits(clock=clock, threaded=False)
    done = []

    def bad():
        raise ValueError("boom")

    c.add("bad", bad)
    c.add("good", lambda: done.append(1))
    c.edited("bad")
    c.edited("good")
    clock.advance(PAUSE)
    assert c.run_due() == ["bad", "good"] and done == [1]
    assert "committing field 'bad' failed" in caplog.text


def test_the_thread_commits_when_the_pause_is_over():
    """With its thread, a commit runs by itself once the clock passes the pause (a clock the
    test moves; the test waits on the commit's event, not on time)."""
    clock = ManualClock()
    done = threading.Event()
    c = Commits(clock=clock, threaded=True, pause=PAUSE)
    try:
        c.add("a", done.set)
        c.edited("a")
        c.commit("a")  # due now: the thread wakes and applies it
        assert done.wait(30)
        assert c.applied["a"] == 1 and not c.pending("a")
    finally:
        c.close()


def test_the_page_script_submits_after_the_throttle():
    """The script holds Enter's own submit back and submits the form later than viser's 50 ms
    throttle; it acts on inputs inside forms only, and when the focus leaves the form."""
    from app.fields import SUBMIT_DELAY_MS

    assert SUBMIT_DELAY_MS > 50
    for part in ("preventDefault", "requestSubmit", "focusout", "relatedTarget", 'closest("form")'):
        assert part in PAGE_SCRIPT
    assert f"{PAUSE:g} s" in HINT


# ----------------------------------------------------------------------------- a session


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    clock = ManualClock()
    session = Session(server, specs, specs[0], threaded=False, clock=clock)
    assert session.wait_ready()
    yield server, session, clock
    session.close()
    server.stop()


def _page_value(handle, value) -> None:
    """The page's message for ``handle`` with ``value``: viser stores the value, then runs the
    callbacks with the client set (the coroutines on a loop, as viser awaits them)."""
    handle._impl.value = type(handle._impl.value)(value)
    for cb in list(handle._impl.update_cb):
        out = cb(SimpleNamespace(client="a browser tab", client_id=1, target=handle))
        if asyncio.iscoroutine(out):
            asyncio.run(out)


def _submit(form) -> None:
    """Enter, or the focus leaving the form: the page submits it."""
    for cb in list(form._submit_cb):
        out = cb(SimpleNamespace(client="a browser tab", client_id=1, target=form))
        if asyncio.iscoroutine(out):
            asyncio.run(out)


def _type(s: Session, clock: ManualClock, handle, values) -> None:
    """Keystrokes 0.4 s apart: each value the page sends, then the session runs what is due."""
    for v in values:
        _page_value(handle, v)
        clock.advance(KEY)
        s.drain()


def _pause(s: Session, clock: ManualClock) -> None:
    clock.advance(PAUSE)
    s.drain()


def _lesson_jobs(s: Session) -> int:
    return s.worker.submitted["lesson"]


def test_typing_half_a_millimetre_applies_it_once(app):
    """``0.5`` typed into Tolerance (mm): the page sends 0 then 0.5 ("0." sends nothing new);
    neither is applied while typing, 0.5 mm is applied once after the pause, no message."""
    _, s, clock = app
    sv = s.ui_solver
    before = _lesson_jobs(s)
    _type(s, clock, sv.tol_mm, [0.0, 0.5])
    assert s.lesson.settings.tol == pytest.approx(1e-3) and _lesson_jobs(s) == before
    assert sv.tol_mm.value == 0.5  # the field keeps what is typed: the server does not write
    _pause(s, clock)
    assert s.lesson.settings.tol == pytest.approx(5e-4) and sv.tol_mm.value == 0.5
    assert _lesson_jobs(s) == before + 1 and not sv.messages["tol_mm"].visible
    s.change("tol_mm", 1.0)
    s.drain()


def test_a_budget_out_of_range_is_refused_and_the_value_in_force_shown(app):
    """``100000`` into Max iterations: no budget on the way (1, 10, 100, 1000) is applied; the
    commit refuses 100000, says why and what is kept, and the field shows 200 again."""
    _, s, clock = app
    sv = s.ui_solver
    before = _lesson_jobs(s)
    _type(s, clock, sv.max_iter, [1, 10, 100, 1000, 10000, 100000])
    assert s.lesson.settings.max_iter == 200 and sv.max_iter.value == 100000
    assert not sv.messages["max_iter"].visible  # nothing is said while typing
    _pause(s, clock)
    note = sv.messages["max_iter"]
    assert note.visible
    assert note.content == "*100000: must lie between 1 and 2000 iterations; kept 200 iterations.*"
    assert s.lesson.settings.max_iter == 200 and sv.max_iter.value == 200
    assert _lesson_jobs(s) == before
    # The next good value is applied on Enter and the message goes.
    _type(s, clock, sv.max_iter, [3, 30])
    _submit(sv.forms["max_iter"])
    s.drain()
    assert s.lesson.settings.max_iter == 30 and not note.visible
    assert _lesson_jobs(s) == before + 1
    s.change("max_iter", 200)
    s.drain()


def test_a_refusal_message_goes_when_its_kept_value_is_no_longer_in_force(app):
    """ "kept 200 iterations" stays while 200 is in force, and goes when another budget comes
    in another way (a script, a lesson opened)."""
    _, s, clock = app
    note = s.ui_solver.messages["max_iter"]
    _type(s, clock, s.ui_solver.max_iter, [9, 99, 999, 9999])
    _pause(s, clock)
    assert note.visible and "kept 200 iterations" in note.content
    s.change("tol_mm", 2.0)  # another setting: the budget in force is still 200
    s.drain()
    assert note.visible
    with s.lock:  # as opening a lesson does: its settings come in, then the panel shows them
        s.lesson.change("max_iter", 300)
        s._sync_settings()
    assert not note.visible and s.ui_solver.max_iter.value == 300
    s.change("max_iter", 200)
    s.change("tol_mm", 1.0)
    s.drain()


def test_the_server_does_not_write_a_field_being_typed_in(app):
    """A setting changed another way while a field is typed in (the compare switch re-shows
    every setting) leaves the typed text alone; the commit then decides."""
    _, s, clock = app
    sv = s.ui_solver
    _type(s, clock, sv.tol_mm, [0.0])
    s.ui_setup.compare.value = True  # as a click: every setting is shown again
    s.drain()
    assert sv.tol_mm.value == 0.0 and s.fields.pending("tol_mm")
    _pause(s, clock)
    assert sv.tol_mm.value == pytest.approx(1.0) and s.lesson.settings.tol == pytest.approx(1e-3)
    assert "*0: must lie between 0.001 and 100 mm; kept 1 mm.*" == sv.messages["tol_mm"].content
    s.ui_setup.compare.value = False
    s.drain()


def test_typing_a_position_moves_the_target_once(app):
    """``0.3`` into position x: the target does not go to x = 0 on the way; after Enter it is at
    x = 0.3, one lesson solve."""
    _, s, clock = app
    tg = s.ui_target
    s.set_target(s.lesson.presets["mid"])
    s.drain()
    y, z = tg.position.value[1:]
    before, target = _lesson_jobs(s), s.lesson.target.copy()
    _type(s, clock, tg.position, [(0.0, y, z), (0.3, y, z)])
    np.testing.assert_allclose(s.lesson.target, target)
    assert _lesson_jobs(s) == before
    _submit(tg.form)
    s.drain()
    np.testing.assert_allclose(s.lesson.target[:3, 3], (0.3, y, z), atol=1e-9)
    np.testing.assert_allclose(s.gizmo.position, (0.3, y, z), atol=1e-9)
    assert _lesson_jobs(s) == before + 1


def test_a_drag_replaces_a_typed_pose(app):
    """Typing in the pose fields, then grabbing the gizmo: the typed pose is dropped (the drag
    decides the target) and the fields follow the gizmo again."""
    from app.latency import grab, release

    server, s, clock = app
    tg = s.ui_target
    y, z = tg.position.value[1:]
    applied = s.fields.applied["target"]
    _type(s, clock, tg.position, [(0.1, y, z)])
    grab(server)
    release(server)
    _pause(s, clock)
    assert not s.fields.pending("target") and s.fields.applied["target"] == applied
    assert not np.isclose(s.lesson.target[0, 3], 0.1)
    np.testing.assert_allclose(tg.position.value, np.round(s.lesson.target[:3, 3], 4), atol=1e-4)


def test_targets_n_typed_as_50000(app):
    """``50000`` into Targets (N): the field is never rewritten while typing (the 5 on the way
    is below the minimum but says nothing), then 50,000 is in force; a 5 typed alone is
    refused after the pause and the field shows 50000 again."""
    _, s, clock = app
    p = s.experiment
    _type(s, clock, p.n, [5, 50, 500, 5000, 50000])
    assert p.n.value == 50000 and p._n == 1000 and not p.n_message.visible
    _pause(s, clock)
    assert p._n == 50000 and p.n.value == 50000 and not p.n_message.visible
    _type(s, clock, p.n, [5])
    _pause(s, clock)
    assert p._n == 50000 and p.n.value == 50000
    assert p.n_message.visible and "kept 50,000" in p.n_message.content
    p.n.value = 1000  # a server-side assignment takes effect at once
    assert p._n == 1000


def test_run_right_after_typing_n_runs_the_typed_n(app):
    """Typing N and clicking Run before the pause is over: the run has the typed N (the click
    commits it first), and so does the panel."""
    _, s, clock = app
    p = s.experiment
    _type(s, clock, p.n, [1, 12])
    assert p.start() and p.wait(120)
    assert p.experiment.n_requested == 12 and p._n == 12 and p.n.value == 12
    assert not s.fields.pending("n")
    p.n.value = 1000


def test_a_preset_right_after_typing_a_tolerance_solves_with_it(app):
    """Typing a tolerance and clicking a preset at once: the preset's solve has the typed
    tolerance; the commit's own re-run is superseded (one solve runs)."""
    _, s, clock = app
    sv = s.ui_solver
    _type(s, clock, sv.tol_mm, [2.0])
    ran = s.worker.ran["lesson"]
    s._on_preset("far")(None)
    s.drain()
    assert s.lesson.settings.tol == pytest.approx(2e-3)
    assert s.lesson.solved["fabrik"].result.iterations >= 0
    assert s.published[-1].kind == "lesson" and s.worker.ran["lesson"] - ran == 1
    np.testing.assert_allclose(s.lesson.target, s.lesson.presets["far"])
    s.change("tol_mm", 1.0)
    s.drain()


def test_every_typed_field_says_how_it_commits(app):
    _, s, _ = app
    sv, tg, p = s.ui_solver, s.ui_target, s.experiment
    for handle in (sv.tol_mm, sv.orientation_tol_deg, sv.max_iter, tg.position, p.n, p.index):
        assert HINT in handle.hint, handle.label
    assert tg.rpy.hint.endswith(HINT)


def test_the_page_script_goes_to_each_panel(monkeypatch):
    sent = []
    gui = SimpleNamespace(_websock_interface=SimpleNamespace(queue_message=sent.append))
    install_page_script(gui)
    (message,) = sent
    assert message.source == PAGE_SCRIPT
