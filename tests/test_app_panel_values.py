"""Panel values from the socket are checked against their widget before use (app.guard).

A client without a browser can send any value for any widget. Each bad one here goes through
viser's incoming-message dispatch, as a browser's message does, to a session on a live server;
it must be dropped with one log line, the widget must keep (and be sent again) the value in
force, nothing may raise, and the lesson must not change. Values the page does send pass.
"""

from __future__ import annotations

import logging
import math

import pytest
import viser
import viser._messages as messages

from app import guard
from app.latency import send
from app.robot import shipped_specs
from app.session import Session

NAN, INF = math.nan, math.inf

# Every widget the issue named, by its label (all kinds of the panel's widgets are among them).
NAMED = (
    "Max iterations",
    "Tolerance (mm)",
    "Position (m)",
    "Step",
    "Ghosts (max)",
    "Play (steps/s)",
    "Targets (N)",
    "Target #",
    "Points apart",
    "Situation",
    "Method",
    "Robot",
    "Start from",
    "Step by",
    "CCD sweep",
    "Target kind",
    "Compare methods",
    "Compare with",
    "Third arm",
    "Compare paper and beyond",
    "Point FABRIK beside",
    "Closed-form solutions",
    "Beyond the paper",
    "Joint limits",
    "Show ghosts",
    "Projector",
)
NOT_NUMBERS = ["abc", [1, 2], None, NAN, INF, -INF, 1e300, -1e300, True, False, {"x": 1}, "12"]
NOT_VECTORS = [
    "abc",
    [1, 2],
    [0.1, 0.2, 0.3, 0.4],
    None,
    NAN,
    0.5,
    [NAN, 0.0, 0.0],
    [0.0, INF, 0.0],
    [0.0, 0.0, 1e300],
    [True, 0.0, 0.0],
    ["a", 0.0, 0.0],
    [None, 0.0, 0.0],
]
NOT_OPTIONS = ["no such option", "", [1, 2], None, NAN, 1, True, {"x": 1}]
NOT_BOOLS = ["abc", "true", 1, 0, None, [1, 2], NAN, 1.0]
NOT_CLICKS = ["abc", None, 1, False, [1, 2]]


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    session = Session(server, specs, specs[0], threaded=False)
    assert session.wait_ready()
    p = session.experiment  # a small run enables "Target #" (disabled until there are results)
    p.n.value = 10
    assert p.start() and p.wait(120) and not p.index.disabled
    yield server, session
    session.close()
    server.stop()


def _label(handle) -> str:
    return getattr(handle, "label", "?")


def _widgets(s: Session) -> dict[str, object]:
    """The session's input widgets by label (the first of each label)."""
    out: dict[str, object] = {}
    for handle in s.target.gui._gui_input_handle_from_uuid.values():
        out.setdefault(_label(handle), handle)
    return out


def _bad_values(handle) -> list:
    """Values the page never sends for ``handle``, by the widget's declared type and range."""
    if isinstance(handle, viser.GuiButtonHandle):
        return NOT_CLICKS
    if isinstance(handle, viser.GuiDropdownHandle):
        return NOT_OPTIONS
    if isinstance(handle, viser.GuiCheckboxHandle):
        return NOT_BOOLS
    if isinstance(handle, viser.GuiVector3Handle):
        return NOT_VECTORS
    if isinstance(handle, viser.GuiNumberHandle | viser.GuiSliderHandle):
        bad = list(NOT_NUMBERS)
        if isinstance(handle.value, int):
            bad.append(2.5)
        if handle.min is not None:
            bad.append(handle.min - 1)
        if handle.max is not None:
            bad.append(handle.max + 1)
        return bad
    return ["abc", 1.0, None, True]  # widgets that take no value from the page at all


def _from_socket(server, handle, updates: dict) -> None:
    """``updates`` for ``handle`` as a browser's GuiUpdateMessage arrives: through the server's
    incoming-message dispatch, on its event loop (raises what the dispatch raises)."""
    send(server, messages.GuiUpdateMessage(handle._impl.uuid, updates))


@pytest.fixture
def resent(app, monkeypatch):
    """The GuiUpdateMessages the server queues for the pages (uuid, value)."""
    server, _ = app
    interface = server._websock_server
    real = interface.queue_message
    out: list[tuple[str, object]] = []

    def queue(message) -> None:
        if isinstance(message, messages.GuiUpdateMessage) and "value" in message.updates:
            out.append((message.uuid, message.updates["value"]))
        real(message)

    monkeypatch.setattr(interface, "queue_message", queue)
    return out


def test_every_named_widget_is_covered(app):
    """The widgets the issue names are all on the panel (so the sweep below covers them)."""
    _, s = app
    missing = [label for label in NAMED if label not in _widgets(s)]
    assert not missing


def test_bad_values_are_dropped_with_one_line_and_the_value_in_force_stays(app, resent, caplog):
    """Every input widget, every value the page cannot send: no exception, exactly one warning
    line naming the widget, the widget's value unchanged and sent to the page again, the
    lesson's settings and target unchanged, no job to run."""
    server, s = app
    settings, target = s.lesson.settings, s.lesson.target.copy()
    cases = 0
    for handle in list(s.target.gui._gui_input_handle_from_uuid.values()):
        label = _label(handle)
        for bad in _bad_values(handle):
            before = handle.value
            caplog.clear()
            resent.clear()
            with caplog.at_level(logging.WARNING):
                _from_socket(server, handle, {"value": bad})
            lines = [r for r in caplog.records if r.levelno >= logging.WARNING]
            assert len(lines) == 1, (label, bad, [r.getMessage() for r in lines])
            assert lines[0].name == "app.guard" and repr(label) in lines[0].getMessage()
            assert handle.value == before, (label, bad)
            if not handle._impl.is_button:  # buttons (and upload buttons) show no value
                assert resent == [(handle._impl.uuid, before)], (label, bad)
            cases += 1
    assert cases > 300
    assert s.lesson.settings == settings
    assert (s.lesson.target == target).all()
    assert s.drain() == 0


def test_other_properties_are_refused(app, caplog):
    """The page only ever sends a widget's value: an update of its options, range or state is
    dropped like a bad value."""
    server, s = app
    w = _widgets(s)
    for handle, updates in (
        (w["Method"], {"options": ["FABRIK", "evil"]}),
        (w["Max iterations"], {"value": 10, "max": 5}),
        (w["Target #"], {"disabled": True}),
        (w["Step"], {}),
    ):
        before = (handle.value, getattr(handle, "options", None), handle.disabled)
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            _from_socket(server, handle, updates)
        assert len([r for r in caplog.records if r.name == "app.guard"]) == 1
        assert (handle.value, getattr(handle, "options", None), handle.disabled) == before


def test_page_values_pass(app, caplog):
    """What the page sends passes the check and reaches the widget: an option, a bool, a number
    in range (an int for a float field, an integral float for an int field), a vector; the
    test writes the value in force back (the app's callbacks run for a real tab only)."""
    server, s = app
    w = _widgets(s)
    good = {
        "Method": "CCD",
        "Compare methods": True,
        "Tolerance (mm)": 2,
        "Max iterations": 150.0,
        "Ghosts (max)": 20,
        "Play (steps/s)": 0.5,
        "Position (m)": [0.3, 0.1, 0.5],
        "Step": 0,
    }
    with caplog.at_level(logging.WARNING):
        for label, value in good.items():
            handle = w[label]
            before = handle.value
            assert guard.panel_refusal(handle, {"value": value}) is None
            _from_socket(server, handle, {"value": value})
            got = handle.value
            assert got == (tuple(value) if isinstance(value, list) else value), label
            handle.value = before  # as the server writes the value in force back
            assert handle.value == before
    assert not [r for r in caplog.records if r.name == "app.guard"]


def test_a_disabled_widget_takes_nothing(app, caplog):
    """A disabled field (the page cannot edit it) drops even a value of the right type."""
    server, s = app
    index = s.experiment.index
    index.disabled = True
    try:
        with caplog.at_level(logging.WARNING):
            _from_socket(server, index, {"value": 3})
        assert index.value != 3
        assert "disabled" in caplog.records[-1].getMessage()
    finally:
        index.disabled = False


def test_the_check_is_installed_once_per_panel(app):
    """check_panel wraps the panel's handler once (a second call changes nothing)."""
    server, s = app
    handlers = server._websock_server._incoming_handlers[messages.GuiUpdateMessage]
    n = len(handlers)
    guard.check_panel(s.target.gui)
    assert len(handlers) == n
    assert s.target.gui._handle_gui_updates not in handlers
