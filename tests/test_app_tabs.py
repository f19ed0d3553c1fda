"""A class on one server (issue 18): a tab's gizmo events wait bounded for its worker, a tab
that closes while its session is built gives its place back, and memory a closed tab held goes
back to the system. Driven deterministically: sessions without threads, fake clients."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import app.__main__ as app_main
from app import memory
from app.latency import drag, grab, release
from app.poses import pose_parts
from app.robot import spec_from_arg
from app.session import MAX_GESTURE_EVENTS
from tests.helpers import live_session


def test_a_flood_of_drag_starts_and_ends_waits_bounded_and_solves_nothing():
    """Grab-and-let-go 500 times before the worker runs once: at most MAX_GESTURE_EVENTS
    events wait (the oldest dropped), and running them solves nothing (nothing moved); the
    arm and its lesson are as they were, and the next real drag is solved."""
    with live_session("ur5") as s:
        server = s.target
        n, target = len(s.published), s.lesson.target.copy()
        for _ in range(500):
            grab(server)
            release(server)
        assert len(s._gestures) <= MAX_GESTURE_EVENTS
        s.drain()
        assert len(s.published) == n and not s.lesson.dragging
        np.testing.assert_allclose(s.lesson.target, target, atol=1e-12)  # via the gizmo
        wxyz, p = pose_parts(target)
        grab(server)
        drag(server, wxyz, p + [0.0, 0.03, 0.0])
        release(server)
        s.drain()
        assert s.published[-1].kind == "lesson"
        np.testing.assert_allclose(s.published[-1].target[:3, 3], p + [0.0, 0.03, 0.0])


def test_gizmo_updates_are_noted_on_the_loop_and_handled_by_the_worker():
    """The event loop only notes a move (the lesson's target does not change until the worker
    runs), so a tab that draws never holds up another tab's socket."""
    with live_session("ur5") as s:
        server = s.target
        before = s.lesson.target.copy()
        wxyz, p = pose_parts(before)
        grab(server)
        drag(server, wxyz, p + [0.02, 0.0, 0.0])
        assert s.worker.pending("gesture") and not s.lesson.dragging
        np.testing.assert_array_equal(s.lesson.target, before)
        s.drain()
        assert s.lesson.dragging
        np.testing.assert_allclose(s.lesson.target[:3, 3], p + [0.02, 0.0, 0.0])


class _FakeServer:
    """What create_app asks of a viser server; the test calls its connect callbacks."""

    def __init__(self) -> None:
        self.connect, self.disconnect = [], []
        self.gui = SimpleNamespace(configure_theme=lambda **_: None)
        self.scene = SimpleNamespace(
            set_up_direction=lambda *_: None, configure_default_lights=lambda **_: None
        )
        self.initial_camera = SimpleNamespace(position=None, look_at=None)

    def on_client_connect(self, fn):
        self.connect.append(fn)
        return fn

    def on_client_disconnect(self, fn):
        self.disconnect.append(fn)
        return fn


def _client(cid: int):
    shown = []
    gui = SimpleNamespace(add_markdown=shown.append)
    return SimpleNamespace(client_id=cid, gui=gui, shown=shown)


def test_a_tab_that_closes_while_its_session_is_built_gives_its_place_back(monkeypatch):
    """The tab goes while its session is being built: the session is closed as soon as it is
    built, is not served, and its place is free again; a place is taken before the build, so
    tabs that open at once never make more sessions than ``max_tabs``."""
    server, built = _FakeServer(), []

    class FakeSession:
        def __init__(self, client, specs, initial, turns=None) -> None:
            self.closed = False
            built.append(self)
            if client.client_id == 1:  # the tab closes during the build
                for fn in server.disconnect:
                    fn(client)
            if client.client_id == 3:  # another tab opens during this one's build
                for fn in server.connect:
                    fn(_client(4))

        def close(self) -> None:
            self.closed = True

    monkeypatch.setattr(app_main, "Session", FakeSession)
    sessions = app_main.create_app(server, spec_from_arg("ur5"), max_tabs=2)
    (connect,), (disconnect,) = server.connect, server.disconnect
    connect(_client(1))
    assert built[0].closed and sessions == {}
    connect(_client(2))
    full = _client(3)
    connect(full)  # two places: tab 2's and tab 3's (taken while tab 4 opened)
    assert set(sessions) == {2, 3} and len(built) == 3
    assert not any(b.closed for b in built[1:])
    disconnect(_client(2))
    assert built[1].closed and set(sessions) == {3}


def test_a_tab_beyond_the_cap_is_shown_why(monkeypatch):
    server = _FakeServer()
    monkeypatch.setattr(app_main, "Session", lambda *_, **__: SimpleNamespace())
    sessions = app_main.create_app(server, spec_from_arg("ur5"), max_tabs=1)
    (connect,) = server.connect
    connect(_client(1))
    late = _client(2)
    connect(late)
    assert set(sessions) == {1}
    assert late.shown == [app_main.FULL_PAGE.format(max_tabs=1)]


def _rss_mib() -> float:
    for line in open(f"/proc/{os.getpid()}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc_trim")
def test_trim_gives_freed_heap_pages_back():
    """80 MB in 100 kB blocks (below glibc's mmap threshold: they live in the heap), each
    followed by a small block that stays, then freed: the heap cannot shrink from its top, so
    without trim() the freed pages stay with the process. After it, at least half of the
    80 MB is back with the system."""
    if memory._LIBC is None:
        pytest.skip("no glibc")
    memory.trim()
    start = _rss_mib()
    big, small = [], []
    for _ in range(800):
        big.append(bytearray(os.urandom(100_000)))
        small.append(bytearray(600))
    grown = _rss_mib() - start
    assert grown > 60
    del big
    assert memory.trim()
    assert _rss_mib() - start < 0.5 * grown
    assert len(small) == 800


_SMALL_OBJECTS = """
import gc, os, sys
from pathlib import Path
from app import memory
memory.use_c_allocator()
def rss():
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
memory.trim()
start = rss()
objs = [(i, str(i)) for i in range(1_000_000)]  # small objects, as a tab's session is
kept = objs[::5000]  # a few outlive it, spread over the heap
grown = rss() - start
del objs
memory.trim()
print(os.environ.get("PYTHONMALLOC"), round(grown), round(rss() - start), len(kept))
"""


def test_the_server_reruns_itself_with_the_c_allocator_whose_pages_trim_returns():
    """``use_c_allocator`` re-runs the program with ``PYTHONMALLOC=malloc`` (once: the re-run
    sees it set), and then a million small objects freed, with a few kept among them, give
    their pages back at the trim. A ``PYTHONMALLOC`` the user set is kept."""
    if memory._LIBC is None:
        pytest.skip("no glibc")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONMALLOC"}
    root = Path(__file__).resolve().parent.parent
    out = subprocess.run(
        [sys.executable, "-c", _SMALL_OBJECTS], env=env, cwd=root, capture_output=True,
        text=True, timeout=300, check=True,
    ).stdout.split()  # fmt: skip
    allocator, grown, left, kept = out[0], float(out[1]), float(out[2]), int(out[3])
    assert allocator == "malloc" and kept == 200
    assert grown > 50 and left < 0.5 * grown
    env["PYTHONMALLOC"] = "pymalloc"
    out = subprocess.run(
        [sys.executable, "-c", _SMALL_OBJECTS], env=env, cwd=root, capture_output=True,
        text=True, timeout=300, check=True,
    ).stdout.split()  # fmt: skip
    assert out[0] == "pymalloc"


def test_give_back_trims_once_for_a_burst_of_requests():
    """Each request moves the one waiting trim later (a burst of closing tabs costs one
    collection); the trim itself is run here, in this thread, not waited for."""
    give_back = memory.GiveBack(delay=3600.0)
    give_back.soon()
    first = give_back._timer
    give_back.soon()
    second = give_back._timer
    assert first is not second and first.finished.is_set() and not second.finished.is_set()
    second.cancel()
    give_back._run()
    assert give_back.runs == 1 and give_back.ran.is_set() and give_back._timer is None


def test_tabs_turned_away_are_counted_in_one_line_every_ten_seconds():
    now = [0.0]
    refused = app_main.Refusals(every=10.0, clock=lambda: now[0])
    assert refused.add(40, 40) == "dqfabrik app: a tab turned away, 40 of 40 open (--max-tabs)"
    assert [refused.add(40, 40) for _ in range(459)] == [""] * 459
    now[0] = 10.0
    assert refused.add(40, 40) == ("dqfabrik app: 460 tabs turned away, 40 of 40 open (--max-tabs)")


def test_turns_are_taken_first_come_first_served():
    """One slot: while a job holds it, later jobs wait in the order they asked, and each
    finished job hands the slot to the longest waiting one."""
    import threading

    from app.worker import Turns

    turns, order, steps = Turns(1), [], []
    release_first = threading.Event()

    def job(name: str, hold: threading.Event | None = None) -> None:
        with turns.turn():
            order.append(name)
            if hold is not None:
                hold.wait(60)

    first = threading.Thread(target=job, args=("first", release_first))
    first.start()
    while not order:  # the first job holds the slot
        threading.Event().wait(0.001)
    waiters = []
    for name in ("second", "third"):
        t = threading.Thread(target=job, args=(name,))
        t.start()
        waiters.append(t)
        while turns.waiting < len(waiters):  # it waits, in this order
            threading.Event().wait(0.001)
    steps.append(list(order))
    release_first.set()
    for t in (first, *waiters):
        t.join(60)
    assert steps == [["first"]] and order == ["first", "second", "third"]
    assert turns.waiting == 0
    with turns.turn():  # the slot is free again
        pass


def test_short_jobs_go_first_but_a_long_one_waits_behind_only_a_few():
    """One slot held; a lesson (long) asks first, then more moves (short, urgent) than
    URGENT_RUN: the moves go first in their order, the lesson after URGENT_RUN of them, the
    remaining moves after it."""
    import threading

    from app.worker import URGENT_RUN, Turns

    turns, order = Turns(1), []
    hold = threading.Event()

    def job(name: str, urgent: bool, wait: threading.Event | None = None) -> None:
        with turns.turn(urgent=urgent):
            order.append(name)
            if wait is not None:
                wait.wait(60)

    first = threading.Thread(target=job, args=("held", False, hold))
    first.start()
    while not order:
        threading.Event().wait(0.001)
    names = ["lesson"] + [f"move{i}" for i in range(URGENT_RUN + 2)]
    threads = []
    for name in names:
        t = threading.Thread(target=job, args=(name, name != "lesson"))
        t.start()
        threads.append(t)
        while turns.waiting < len(threads):  # it waits, in this order
            threading.Event().wait(0.001)
    hold.set()
    for t in (first, *threads):
        t.join(60)
    moves = names[1:]
    assert order == ["held", *moves[:URGENT_RUN], "lesson", *moves[URGENT_RUN:]]
    assert turns.waiting == 0


def test_a_job_that_waits_for_its_turn_runs_the_newest_move():
    """A tab's worker waits for its turn before it takes a job: the moves that came while it
    waited replace the job, and it solves the newest only (taken first, it would solve a
    stale move, then the newest)."""
    import threading

    from app.worker import LatestWorker, Turns

    turns, seen = Turns(1), []
    worker = LatestWorker({"follow": seen.append}, threaded=True, turns=turns, in_turn=("follow",))
    try:
        with turns.turn():  # another tab's job holds the only slot
            worker.submit("follow", 1)
            while turns.waiting < 1:  # the worker waits for its turn
                threading.Event().wait(0.001)
            worker.submit("follow", 2)
            worker.submit("follow", 3)
        assert worker.wait_idle(60)
        assert seen == [3] and worker.dropped["follow"] == 2
    finally:
        worker.close()
