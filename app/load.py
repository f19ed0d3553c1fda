"""A class on one server, measured through the websocket: ``python -m app.load``.

Starts the app in a process of its own on 127.0.0.1 (a robot, the lesson's default settings;
its numba cache warm), then plays tabs from this process as websocket clients that speak
viser's protocol the way the page does: each connects, reports its camera, waits for its scene,
and drags its gizmo (a drag start, updates 30 ms apart, a drag end). Nothing here runs a
browser; the server cannot tell these tabs from pages. The tabs run in another process than
the server, as a class's do on other machines: reading thirty tabs' frames costs CPU that the
server must not be charged for (on one core the two would share the interpreter). The server's
CPU time and memory are read from ``/proc`` (Linux). Scenarios (one or several with
``--scenario``):

* ``class``: ``--tabs`` tabs drag at once, once the server has drawn every tab's first lesson.
  Per tab: *last move shown*, from its last update until the arm drawn in that tab (its joint
  frames as sent, composed as the page composes them) has its tip within 2 mm of that
  update's position, and *release drawn*, from its drag end to the lesson's step text sent
  to it.
* ``flood``: one client sends gizmo updates without pause while one tab drags; that tab's
  *move shown* (from each update until its drawn tip is there) and whether the flooder was
  closed.
* ``idle``: 500 idle tabs held (each reported its camera, then only reads), then a new tab: how
  long until it is ready or turned away; the server's memory before, held and after.
* ``uploads``: 100 tabs each leave a 1 MB upload nine tenths sent, then close; the server's
  memory before the tabs, with them, with the uploads and after.

Figures are medians and 90th percentiles over tabs (class) or moves (flood). Usage::

    python -m app.load                          # every scenario, 30 tabs, ur5
    python -m app.load --scenario class --tabs 50 --robot puma560
    python -m app.load --scenario class --url ws://hall:8000   # a server or proxy that runs
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import io
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import msgspec
import numpy as np
import viser
import websockets
import zstandard

from dqfabrik import dq

__all__ = ["main", "run_class", "run_flood", "run_idle", "run_uploads"]

SCENARIOS = ("class", "flood", "idle", "uploads")

FULL_WORDS = "class server is full"
"""Words of the page a tab beyond ``--max-tabs`` is shown."""

PROTOCOL = f"viser-v{viser.__version__}"

ARM = "/robot/visual/"
"""The scene path of a tab's arm (its frames, as :class:`viser.extras.ViserUrdf` names them)."""

TIP_TOL = 0.002
"""How near (m) the drawn tip must come to a move's target for the move to count as shown (a
solve reaches it within the lesson's 1 mm tolerance)."""

_NOT_A_LESSON = ("Dragging:", "Let go:")
"""Words of the step texts a drag shows before its lesson is drawn."""

_TRANSFORMS = {"SetOrientationMessage": (0, "wxyz"), "SetPositionMessage": (1, "position")}
"""A transform message's kind: where the frame keeps it, and the message's field."""
"""The websocket subprotocol viser's page asks for."""

UPDATE_PERIOD = 0.03
"""Seconds between a tab's gizmo updates (the page sends at most one per 50 ms; a brisk hand)."""


def _decode(frame: bytes) -> list[dict]:
    """The messages of one server frame (viser's wire format: sizes, zstd msgpack, buffers)."""
    inner, packed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    raw = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + packed], max_output_size=inner)
    return list(msgspec.msgpack.decode(raw).get("messages", ()))


def _encode(message: dict) -> bytes:
    return msgspec.msgpack.encode(message)


CAMERA = _encode({
    "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [2.0, -2.0, 1.5],
    "fov": 0.9, "near": 0.01, "far": 100.0, "image_height": 720, "image_width": 1280,
    "look_at": [0.0, 0.0, 0.4], "up_direction": [0.0, 0.0, 1.0],
})  # fmt: skip
"""The camera report a page sends when it opens."""


class FakeTab:
    """One tab: a websocket that reports a camera, finds its gizmo and drags it."""

    def __init__(self, url: str, protocol: str) -> None:
        self.url, self.protocol = url, protocol
        self.ws = None
        self.owner = ""
        self.start = np.zeros(3)
        self.wxyz = [1.0, 0.0, 0.0, 0.0]  # the gizmo's orientation: a drag keeps it, as a hand does
        self.redraws: list[float] = []  # when a joint transform reached this tab
        self.tips: list[tuple[float, np.ndarray]] = []  # (when, the drawn arm's tip in world)
        self._nodes: dict[str, list] = {}  # the arm's frames: name -> [wxyz, position]
        self._tip_path: list[str] = []  # the frames from the root to the arm's last one
        self.steps: list[float] = []  # when a lesson's step text reached this tab
        self.upload_button = ""  # the lesson upload button's uuid, once the panel has it
        self.full = False  # turned away: the server's "class server is full" page
        self._reader: asyncio.Task | None = None

    async def open(self, timeout: float = 60.0) -> None:
        """Connect, report a camera, and wait until the tab is ready to drag (its gizmo and
        arm drawn) or turned away (:attr:`full`)."""
        self.ws = await websockets.connect(self.url, subprotocols=[self.protocol], max_size=None)
        await self.ws.send(CAMERA)
        found = asyncio.get_running_loop().create_future()
        self._reader = asyncio.create_task(self._read(found))
        await asyncio.wait_for(found, timeout)

    async def _read(self, found: asyncio.Future) -> None:
        try:
            async for frame in self.ws:
                now = time.perf_counter()
                moved = False
                for m in _decode(frame):
                    kind = m.get("type")
                    if kind == "TransformControlsMessage" and m.get("name") == "/target":
                        self.owner = m.get("owner", "")
                        props = m.get("props", {})
                        self.start = np.array(props.get("position", (0, 0, 0)) or 0)
                        self.wxyz = [float(x) for x in props.get("wxyz", self.wxyz)]
                    elif kind == "SetOrientationMessage" and m.get("name") == "/target":
                        self.wxyz = [float(x) for x in m["wxyz"]]
                    elif kind == "SetPositionMessage" and m.get("name") == "/target":
                        self.start = np.asarray(m["position"], dtype=float)
                        if not found.done():
                            found.set_result(True)
                    elif kind == "FrameMessage" and m.get("name", "").startswith(ARM):
                        self._node(m["name"])
                    if kind in _TRANSFORMS and m.get("name", "").startswith(ARM):
                        slot, field = _TRANSFORMS[kind]
                        self._node(m["name"])[slot] = np.asarray(m[field], dtype=float)
                        moved = True
                        if kind == "SetOrientationMessage":
                            self.redraws.append(now)
                    elif kind == "GuiUpdateMessage" and "dqf-step" in str(m.get("updates", "")):
                        text = str(m.get("updates", ""))
                        if not any(w in text for w in _NOT_A_LESSON):  # a lesson's step text
                            self.steps.append(now)
                    elif kind == "GuiUploadButtonMessage":
                        self.upload_button = m.get("uuid", "")
                    elif kind == "GuiMarkdownMessage" and FULL_WORDS in str(m.get("props", "")):
                        self.full = True
                        if not found.done():
                            found.set_result(True)
                if moved and self._tip_path:
                    self.tips.append((now, self.tip()))
                if self.owner and not found.done() and self.redraws:
                    found.set_result(True)
        except websockets.ConnectionClosed:
            pass

    def _node(self, name: str) -> list:
        node = self._nodes.get(name)
        if node is None:
            node = self._nodes[name] = [np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3)]
            if name.count("/") > len(self._tip_path):  # the deepest frame: the arm's tip
                parts = name.split("/")
                self._tip_path = ["/".join(parts[: k + 1]) for k in range(1, len(parts))]
        return node

    def tip(self) -> np.ndarray:
        """The drawn arm's last frame's origin (m, world): the frames' latest transforms
        composed from the root, as the page composes them."""
        rot, pos = np.eye(3), np.zeros(3)
        for name in self._tip_path:
            node = self._nodes.get(name)
            if node is None:
                continue
            pos = pos + rot @ node[1]
            rot = rot @ dq.quat_to_matrix(node[0] / np.linalg.norm(node[0]))
        return pos

    async def wait_reached(self, target: np.ndarray, t: float, timeout: float) -> float:
        """:meth:`reached`, waiting up to ``timeout`` seconds for it."""
        return await _poll(lambda: self.reached(target, t), timeout)

    def reached(self, target: np.ndarray, t: float) -> float:
        """When, after ``t``, the drawn tip first came within :data:`TIP_TOL` of ``target``
        (NaN if it has not)."""
        for when, tip in self.tips:
            if when > t and np.linalg.norm(tip - target) <= TIP_TOL:
                return when
        return float("nan")

    async def drag(self, moves: int, distance: float = 0.12) -> tuple[float, float]:
        # Toward -y with the gizmo's orientation kept (a hand moving the translate handle): on
        # ur5 the lesson's method reaches every move of it from the mid preset (toward +y, the
        # paper's method stalls 3 cm on, and no tip would ever be shown there).
        """A drag of ``moves`` updates; returns (last move shown, release drawn) in seconds:
        from the last update to the drawn arm's tip on that update's position, and from the
        drag end to the lesson's step text."""
        send, name, owner = self.ws.send, "/target", self.owner
        await send(_encode({"type": "TransformControlsDragStartMessage", "name": name,
                            "owner": owner}))  # fmt: skip
        last = 0.0
        for i in range(1, moves + 1):
            p = self.start + np.array([0.0, -distance * i / moves, 0.0])
            await send(_encode({
                "type": "TransformControlsUpdateMessage", "name": name,
                "wxyz": self.wxyz, "position": [float(x) for x in p], "owner": owner,
            }))  # fmt: skip
            last = time.perf_counter()
            await asyncio.sleep(UPDATE_PERIOD)
        end = time.perf_counter()
        await send(_encode({"type": "TransformControlsDragEndMessage", "name": name,
                            "owner": owner}))  # fmt: skip
        drawn = await self._first_after(self.steps, end, 60.0)
        shown = await self.wait_reached(p, last, 10.0)
        return shown - last, drawn - end

    async def _first_after(self, times: list[float], t: float, timeout: float) -> float:
        return await _poll(lambda: next((x for x in times if x > t), math.nan), timeout)

    async def close(self) -> None:
        if self.ws is not None:
            await self.ws.close()
        if self._reader is not None:
            await asyncio.gather(self._reader, return_exceptions=True)


async def _poll(when, timeout: float) -> float:
    """``when()`` (a time, or NaN while it has not come), asked every 5 ms for up to
    ``timeout`` seconds; NaN if it did not come."""
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        found = when()
        if math.isfinite(found):
            return found
        await asyncio.sleep(0.005)
    return math.nan


def _serve(robot: str, max_tabs: int, budget: bool = True):
    """The app on 127.0.0.1 in this process (``budget=False``: the message budget off)."""
    from . import guard
    from .__main__ import create_app
    from .robot import spec_from_arg

    guard.install()
    # Without the budget (for a before/after): a rate no client reaches.
    guard._settings["rate"], guard._settings["burst"] = (
        (guard.MESSAGE_RATE, guard.MESSAGE_BURST) if budget else (1e12, 10**12)
    )
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: nobody is to visit
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    create_app(server, spec_from_arg(robot), max_tabs=max_tabs)
    return server


class ServerProcess:
    """The app served by a child process (``python -m app.load --serve``) until :meth:`stop`:
    its URL, and its CPU time and memory as Linux reports them."""

    def __init__(self, robot: str, max_tabs: int, budget: bool = True) -> None:
        cmd = [sys.executable, "-m", "app.load", "--serve", "--robot", robot,
               "--max-tabs", str(max_tabs)] + ([] if budget else ["--no-budget"])  # fmt: skip
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
            cwd=Path(__file__).resolve().parent.parent,
        )  # fmt: skip
        line = self.proc.stdout.readline().split()  # "port N" once it serves
        if len(line) != 2 or line[0] != "port":
            self.stop()
            raise RuntimeError(f"the app did not start (it said {' '.join(line)!r})")
        self.port = int(line[1])
        self.url = f"ws://127.0.0.1:{self.port}"

    def cpu_seconds(self) -> float:
        """User and system CPU time the server has used (s)."""
        fields = Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def rss_mib(self) -> float:
        """The server's resident memory (MiB)."""
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        return float("nan")

    def stop(self) -> None:
        if self.proc.poll() is None:
            with contextlib.suppress(OSError):
                self.proc.stdin.close()  # the child stops when its stdin closes
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def _serve_until_stdin_closes(robot: str, max_tabs: int, budget: bool) -> None:
    import dqfabrik

    dqfabrik.warmup()  # the compiled kernel from numba's cache (compiled once if it is cold)
    server = _serve(robot, max_tabs, budget)
    print("port", server.get_port(), flush=True)
    try:
        sys.stdin.read()
    finally:
        server.stop()


def _stats(values: list[float]) -> str:
    ms = [1e3 * v for v in values if np.isfinite(v)]
    if not ms:
        return "none"
    p90 = float(np.percentile(ms, 90))
    return f"median {statistics.median(ms):.0f} ms, p90 {p90:.0f} ms ({len(ms)} of {len(values)})"


async def _class(
    url: str, tabs: int, moves: int, server: ServerProcess | None
) -> tuple[list, list, float, float, float]:
    clients = [FakeTab(url, PROTOCOL) for _ in range(tabs)]
    await asyncio.gather(*(c.open() for c in clients))
    # Every tab's first lesson drawn before the drags: a tab is ready to drag once its arm is
    # drawn, but the server may still be building the others' lessons.
    if server is not None:
        await _settled(server)
    else:
        await asyncio.sleep(2.0)
    cpu = server.cpu_seconds() if server else math.nan
    mine, wall = time.process_time(), time.perf_counter()
    results = await asyncio.gather(*(c.drag(moves) for c in clients))
    cpu = server.cpu_seconds() - cpu if server else math.nan
    mine, wall = time.process_time() - mine, time.perf_counter() - wall
    await asyncio.gather(*(c.close() for c in clients))
    return [r[0] for r in results], [r[1] for r in results], cpu, mine, wall


def run_class(
    robot: str = "ur5", tabs: int = 30, moves: int = 20, budget: bool = True, url: str = ""
) -> dict:
    """``tabs`` tabs drag at once; per tab, last move shown and release drawn (s), and the
    server's CPU time over the drags (s). ``url``: the tabs join a server that runs already
    (``ws://host:port``, a reverse proxy's for one; its CPU is not measured) instead of one
    started here."""
    server = None if url else ServerProcess(robot, max_tabs=tabs + 5, budget=budget)
    try:
        shown, drawn, cpu, tabs_cpu, wall = asyncio.run(
            _class(url or server.url, tabs, moves, server)
        )
    finally:
        if server is not None:
            server.stop()
    return {
        "tabs": tabs,
        "moves": moves,
        "last_move_shown_s": shown,
        "release_drawn_s": drawn,
        "server_cpu_s": cpu,
        "tabs_cpu_s": tabs_cpu,
        "wall_s": wall,
    }


async def _flood(url: str, seconds: float, moves: int) -> tuple[list, str]:
    tab = FakeTab(url, PROTOCOL)
    await tab.open()
    flooder = FakeTab(url, PROTOCOL)
    await flooder.open()
    outcome = ["not closed"]

    async def flood() -> None:
        # The flooder drags its own gizmo: every update is a move its session would solve.
        ws, owner = flooder.ws, flooder.owner
        await ws.send(_encode({"type": "TransformControlsDragStartMessage", "name": "/target",
                               "owner": owner}))  # fmt: skip
        end, i = time.perf_counter() + seconds, 0
        try:
            while time.perf_counter() < end:
                for _ in range(50):
                    i += 1
                    p = flooder.start + np.array([0.0, 0.05 * np.sin(i / 50), 0.0])
                    await ws.send(_encode({
                        "type": "TransformControlsUpdateMessage", "name": "/target",
                        "wxyz": flooder.wxyz, "position": [float(x) for x in p],
                        "owner": owner,
                    }))  # fmt: skip
                await asyncio.sleep(0.05)  # about 1,000 a second
        except websockets.ConnectionClosed as exc:
            outcome[0] = f"closed ({exc.rcvd.reason if exc.rcvd else exc})"

    async def drags() -> list[float]:
        shown = []
        await asyncio.sleep(1.0)
        # Back and forth between the gizmo's first place and 10 cm from it (each drag begins
        # where the last let go).
        ends = [tab.start.copy(), tab.start + np.array([0.0, -0.1, 0.0])]
        while len(shown) < 5 * moves:
            send, name = tab.ws.send, "/target"
            await send(_encode({"type": "TransformControlsDragStartMessage", "name": name,
                                "owner": tab.owner}))  # fmt: skip
            a, b = ends
            for i in range(1, moves + 1):
                p = a + (b - a) * i / moves
                t = time.perf_counter()
                await send(_encode({
                    "type": "TransformControlsUpdateMessage", "name": name,
                    "wxyz": tab.wxyz, "position": [float(x) for x in p],
                    "owner": tab.owner,
                }))  # fmt: skip
                shown.append((await tab.wait_reached(p, t, 30.0)) - t)
                await asyncio.sleep(UPDATE_PERIOD)
            await send(_encode({"type": "TransformControlsDragEndMessage", "name": name,
                                "owner": tab.owner}))  # fmt: skip
            ends.reverse()
        return shown

    _, shown = await asyncio.gather(flood(), drags())
    await tab.close()
    await flooder.close()
    return shown, outcome[0]


def run_flood(
    robot: str = "ur5", seconds: float = 15.0, moves: int = 20, budget: bool = True
) -> dict:
    """One client floods gizmo updates for ``seconds`` while one tab drags."""
    server = ServerProcess(robot, max_tabs=10, budget=budget)
    try:
        shown, outcome = asyncio.run(_flood(server.url, seconds, moves))
    finally:
        server.stop()
    return {"move_shown_s": shown, "flooder": outcome}


async def _silent(url: str) -> tuple[object, asyncio.Task, asyncio.Future]:
    """An idle tab: a connection that reports its camera once (viser takes a client in at its
    first camera message) and then only reads what it is sent; the future is set at its
    first frame after that."""
    ws = await websockets.connect(url, subprotocols=[PROTOCOL], max_size=None, open_timeout=120)
    await ws.send(CAMERA)
    first = asyncio.get_running_loop().create_future()

    async def read() -> None:
        with contextlib.suppress(websockets.ConnectionClosed):
            async for _ in ws:
                if not first.done():
                    first.set_result(True)

    return ws, asyncio.create_task(read()), first


async def _idle(server: ServerProcess, n: int, max_tabs: int) -> dict:
    """``max_tabs - 1`` idle tabs (each gets a lesson), then idle ones up to ``n`` (turned away,
    the server being full but for one), then a new tab: it gets the last place."""
    rss = [server.rss_mib()]
    held = []
    for count in (max_tabs - 1, n - (max_tabs - 1)):
        for i in range(0, count, 50):  # 50 handshakes at a time
            held += await asyncio.gather(*(_silent(server.url) for _ in range(min(50, count - i))))
        await asyncio.wait_for(asyncio.gather(*(f for _, _, f in held)), 300)
        await _settled(server)
    rss.append(server.rss_mib())
    tab = FakeTab(server.url, PROTOCOL)
    t = time.perf_counter()
    await tab.open(timeout=300)
    ready = time.perf_counter() - t
    await tab.close()
    await asyncio.gather(*(ws.close() for ws, _, _ in held))
    await asyncio.gather(*(task for _, task, _ in held), return_exceptions=True)
    await _settled(server)
    rss.append(server.rss_mib())
    return {"connections": n, "new_tab_s": ready, "new_tab_full": tab.full, "rss_mib": rss}


async def _settled(server: ServerProcess, timeout: float = 120.0) -> None:
    """Wait until the server is idle: under 5 % of a core over two seconds (tabs built, or let
    go of after they closed: memory is given back a second after the last tab closes), at
    most ``timeout`` seconds."""
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        before = server.cpu_seconds()
        await asyncio.sleep(2.0)
        if server.cpu_seconds() - before < 0.1:
            return


async def _uploads(server: ServerProcess, n: int, size: int) -> dict:
    tabs = [FakeTab(server.url, PROTOCOL) for _ in range(n)]
    rss = [server.rss_mib()]
    for i in range(0, n, 10):
        await asyncio.gather(*(t.open(timeout=300) for t in tabs[i : i + 10]))
    await _settled(server)
    rss.append(server.rss_mib())
    parts, part = 10, size // 10
    for i, t in enumerate(tabs):  # each sends nine tenths of its file, and stops
        uuid = f"load-upload-{i}"
        await t.ws.send(_encode({
            "type": "FileTransferStartUpload", "source_component_uuid": t.upload_button,
            "transfer_uuid": uuid, "filename": "lesson.json", "mime_type": "application/json",
            "part_count": parts, "size_bytes": size,
        }))  # fmt: skip
        for k in range(parts - 1):
            await t.ws.send(_encode({
                "type": "FileTransferPart", "source_component_uuid": t.upload_button,
                "transfer_uuid": uuid, "part_index": k, "content": os.urandom(part),
            }))  # fmt: skip
    await _settled(server)  # the parts read
    rss.append(server.rss_mib())
    await asyncio.gather(*(t.close() for t in tabs))
    await _settled(server)
    rss.append(server.rss_mib())
    return {"uploads": n, "size": size, "rss_mib": rss, "full": sum(t.full for t in tabs)}


def run_idle(robot: str = "ur5", connections: int = 500, max_tabs: int = 40) -> dict:
    """``connections`` idle tabs held open (:func:`_silent`; all but one place of the
    ``max_tabs`` taken), then a new tab: how long until it is ready (or turned away), and the
    server's memory before, while held, and after they closed."""
    server = ServerProcess(robot, max_tabs=max_tabs)
    try:
        return asyncio.run(_idle(server, connections, max_tabs))
    finally:
        server.stop()


def run_uploads(robot: str = "ur5", uploads: int = 100, size: int = 1_000_000) -> dict:
    """``uploads`` tabs each leave an upload of ``size`` bytes nine tenths sent, then close:
    the server's memory before the tabs, with them open, with the uploads held, and after."""
    server = ServerProcess(robot, max_tabs=uploads + 5)
    try:
        return asyncio.run(_uploads(server, uploads, size))
    finally:
        server.stop()


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m app.load", description=__doc__.split("\n")[0])
    parser.add_argument("--robot", default="ur5")
    parser.add_argument("--tabs", type=int, default=30)
    parser.add_argument("--moves", type=int, default=20)
    parser.add_argument("--scenario", choices=SCENARIOS + ("all",), default="all")
    parser.add_argument("--no-budget", action="store_true",
                        help="switch the message budget off (to compare)")  # fmt: skip
    parser.add_argument("--url", default="", help="class scenario only: join a server that "
                        "runs already, e.g. a reverse proxy's ws://host:8000")  # fmt: skip
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--max-tabs", type=int, default=40, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve:  # the server's side (started by ServerProcess), as ``python -m app`` runs
        from .memory import use_c_allocator

        use_c_allocator()
        _serve_until_stdin_closes(args.robot, args.max_tabs, budget=not args.no_budget)
        return
    if args.scenario in ("class", "all"):
        r = run_class(args.robot, args.tabs, args.moves, not args.no_budget, args.url)
        where = f"at {args.url}" if args.url else args.robot
        print(f"class: {r['tabs']} tabs drag at once ({r['moves']} updates each), {where}")
        print(f"  last move shown: {_stats(r['last_move_shown_s'])}")
        print(f"  release drawn:   {_stats(r['release_drawn_s'])}")
        if not args.url:
            moves = r["tabs"] * (r["moves"] + 1)
            print(f"  server CPU over the drags: {r['server_cpu_s']:.1f} s, "
                  f"{1e3 * r['server_cpu_s'] / moves:.1f} ms per update sent")  # fmt: skip
        print(f"  the tabs' own CPU (this process): {r['tabs_cpu_s']:.1f} s "
              f"in the drags' {r['wall_s']:.1f} s")  # fmt: skip
    if args.scenario in ("flood", "all"):
        r = run_flood(args.robot, moves=args.moves, budget=not args.no_budget)
        print(f"flood: one client sends about 1,000 updates a second, one tab drags, {args.robot}")
        print(f"  move shown: {_stats(r['move_shown_s'])}; the flooder: {r['flooder']}")
    if args.scenario in ("idle", "all"):
        r = run_idle(args.robot)
        rss = ", ".join(f"{v:.0f}" for v in r["rss_mib"])
        how = "turned away (the server is full)" if r["new_tab_full"] else "ready"
        print(f"idle: {r['connections']} idle tabs held, then a new tab, {args.robot}")
        print(f"  the new tab {how} after {1e3 * r['new_tab_s']:.0f} ms")
        print(f"  server memory before, held, after closing: {rss} MiB")
    if args.scenario in ("uploads", "all"):
        r = run_uploads(args.robot)
        rss = ", ".join(f"{v:.0f}" for v in r["rss_mib"])
        print(f"uploads: {r['uploads']} tabs leave a {r['size'] / 1e6:.1f} MB upload unfinished, "
              f"then close, {args.robot}")  # fmt: skip
        print(f"  server memory before the tabs, with them, with the uploads, after: {rss} MiB")


if __name__ == "__main__":
    main()
