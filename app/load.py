"""A class on one server, measured through the websocket: ``python -m app.load``.

Starts the app in this process on 127.0.0.1 (a robot, the lesson's default settings), then
plays tabs as websocket clients that speak viser's protocol the way the page does: each
connects, reports its camera, waits for its scene, and drags its gizmo (a drag start, updates
30 ms apart, a drag end). Nothing here runs a browser; the server cannot tell these tabs from
pages. Scenarios (one or several with ``--scenario``):

* ``class``: ``--tabs`` tabs drag at once. Per tab: *last move shown*, from its last update
  to the first redraw of its arm after it (a joint transform sent to that tab), and *release
  drawn*, from its drag end to the lesson's step text sent to it.
* ``flood``: one client sends gizmo updates without pause while one tab drags; that tab's
  *move shown* (from each update to the next redraw of its arm) and whether the flooder was
  closed.

Figures are medians and 90th percentiles over tabs (class) or moves (flood). Usage::

    python -m app.load                          # both scenarios, 30 tabs, ur5
    python -m app.load --scenario class --tabs 50 --robot puma560
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import io
import statistics
import time

import msgspec
import numpy as np
import viser
import websockets
import zstandard

__all__ = ["main", "run_class", "run_flood"]

UPDATE_PERIOD = 0.03
"""Seconds between a tab's gizmo updates (the page sends at most one per 50 ms; a brisk hand)."""


def _decode(frame: bytes) -> list[dict]:
    """The messages of one server frame (viser's wire format: sizes, zstd msgpack, buffers)."""
    inner, packed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    raw = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + packed], max_output_size=inner)
    return list(msgspec.msgpack.decode(raw).get("messages", ()))


def _encode(message: dict) -> bytes:
    return msgspec.msgpack.encode(message)


class FakeTab:
    """One tab: a websocket that reports a camera, finds its gizmo and drags it."""

    def __init__(self, url: str, protocol: str) -> None:
        self.url, self.protocol = url, protocol
        self.ws = None
        self.owner = ""
        self.start = np.zeros(3)
        self.redraws: list[float] = []  # when a joint transform reached this tab
        self.steps: list[float] = []  # when a step text reached this tab
        self._reader: asyncio.Task | None = None

    async def open(self, timeout: float = 60.0) -> None:
        self.ws = await websockets.connect(self.url, subprotocols=[self.protocol], max_size=None)
        await self.ws.send(_encode({
            "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [2.0, -2.0, 1.5], "fov": 0.9, "near": 0.01, "far": 100.0,
            "image_height": 720, "image_width": 1280, "look_at": [0.0, 0.0, 0.4],
            "up_direction": [0.0, 0.0, 1.0],
        }))  # fmt: skip
        found = asyncio.get_running_loop().create_future()
        self._reader = asyncio.create_task(self._read(found))
        await asyncio.wait_for(found, timeout)

    async def _read(self, found: asyncio.Future) -> None:
        try:
            async for frame in self.ws:
                now = time.perf_counter()
                for m in _decode(frame):
                    kind = m.get("type")
                    if kind == "TransformControlsMessage" and m.get("name") == "/target":
                        self.owner = m.get("owner", "")
                        self.start = np.array(m.get("props", {}).get("position", (0, 0, 0)) or 0)
                    elif kind == "SetPositionMessage" and m.get("name") == "/target":
                        self.start = np.asarray(m["position"], dtype=float)
                        if not found.done():
                            found.set_result(True)
                    elif kind == "SetOrientationMessage" and "/robot" in m.get("name", ""):
                        self.redraws.append(now)
                    elif kind == "GuiUpdateMessage" and "dqf-step" in str(m.get("updates", "")):
                        self.steps.append(now)
                if self.owner and not found.done() and self.redraws:
                    found.set_result(True)
        except websockets.ConnectionClosed:
            pass

    async def drag(self, moves: int, distance: float = 0.12) -> tuple[float, float]:
        """A drag of ``moves`` updates; returns (last move shown, release drawn) in seconds."""
        send, name, owner = self.ws.send, "/target", self.owner
        await send(_encode({"type": "TransformControlsDragStartMessage", "name": name,
                            "owner": owner}))  # fmt: skip
        last = 0.0
        for i in range(1, moves + 1):
            p = self.start + np.array([0.0, distance * i / moves, 0.0])
            await send(_encode({
                "type": "TransformControlsUpdateMessage", "name": name,
                "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [float(x) for x in p], "owner": owner,
            }))  # fmt: skip
            last = time.perf_counter()
            await asyncio.sleep(UPDATE_PERIOD)
        end = time.perf_counter()
        await send(_encode({"type": "TransformControlsDragEndMessage", "name": name,
                            "owner": owner}))  # fmt: skip
        shown = await self._first_after(self.redraws, last, 60.0)
        drawn = await self._first_after(self.steps, end, 60.0)
        return shown - last, drawn - end

    async def _first_after(self, times: list[float], t: float, timeout: float) -> float:
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            later = [x for x in times if x > t]
            if later:
                return later[0]
            await asyncio.sleep(0.005)
        return float("nan")

    async def close(self) -> None:
        if self.ws is not None:
            await self.ws.close()
        if self._reader is not None:
            await asyncio.gather(self._reader, return_exceptions=True)


def _serve(robot: str, max_tabs: int, budget: bool = True):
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


def _stats(values: list[float]) -> str:
    ms = [1e3 * v for v in values if np.isfinite(v)]
    if not ms:
        return "none"
    p90 = float(np.percentile(ms, 90))
    return f"median {statistics.median(ms):.0f} ms, p90 {p90:.0f} ms ({len(ms)} of {len(values)})"


async def _class(url: str, protocol: str, tabs: int, moves: int) -> tuple[list, list]:
    clients = [FakeTab(url, protocol) for _ in range(tabs)]
    await asyncio.gather(*(c.open() for c in clients))
    await asyncio.sleep(2.0)  # every tab's first lesson drawn
    results = await asyncio.gather(*(c.drag(moves) for c in clients))
    await asyncio.gather(*(c.close() for c in clients))
    return [r[0] for r in results], [r[1] for r in results]


def run_class(robot: str = "ur5", tabs: int = 30, moves: int = 20, budget: bool = True) -> dict:
    """``tabs`` tabs drag at once; per tab, last move shown and release drawn (s)."""
    server = _serve(robot, max_tabs=tabs + 5, budget=budget)
    try:
        url = f"ws://127.0.0.1:{server.get_port()}"
        shown, drawn = asyncio.run(_class(url, f"viser-v{viser.__version__}", tabs, moves))
    finally:
        server.stop()
    return {"tabs": tabs, "moves": moves, "last_move_shown_s": shown, "release_drawn_s": drawn}


async def _flood(url: str, protocol: str, seconds: float, moves: int) -> tuple[list, str]:
    tab = FakeTab(url, protocol)
    await tab.open()
    flooder = FakeTab(url, protocol)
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
                        "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [float(x) for x in p],
                        "owner": owner,
                    }))  # fmt: skip
                await asyncio.sleep(0.05)  # about 1,000 a second
        except websockets.ConnectionClosed as exc:
            outcome[0] = f"closed ({exc.rcvd.reason if exc.rcvd else exc})"

    async def drags() -> list[float]:
        shown = []
        await asyncio.sleep(1.0)
        while len(shown) < 5 * moves:
            send, name = tab.ws.send, "/target"
            await send(_encode({"type": "TransformControlsDragStartMessage", "name": name,
                                "owner": tab.owner}))  # fmt: skip
            for i in range(1, moves + 1):
                p = tab.start + np.array([0.0, 0.1 * i / moves, 0.0])
                t = time.perf_counter()
                await send(_encode({
                    "type": "TransformControlsUpdateMessage", "name": name,
                    "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [float(x) for x in p],
                    "owner": tab.owner,
                }))  # fmt: skip
                shown.append((await tab._first_after(tab.redraws, t, 30.0)) - t)
                await asyncio.sleep(UPDATE_PERIOD)
            await send(_encode({"type": "TransformControlsDragEndMessage", "name": name,
                                "owner": tab.owner}))  # fmt: skip
        return shown

    _, shown = await asyncio.gather(flood(), drags())
    await tab.close()
    await flooder.close()
    return shown, outcome[0]


def run_flood(
    robot: str = "ur5", seconds: float = 15.0, moves: int = 20, budget: bool = True
) -> dict:
    """One client floods gizmo updates for ``seconds`` while one tab drags."""
    server = _serve(robot, max_tabs=10, budget=budget)
    try:
        url = f"ws://127.0.0.1:{server.get_port()}"
        shown, outcome = asyncio.run(_flood(url, f"viser-v{viser.__version__}", seconds, moves))
    finally:
        server.stop()
    return {"move_shown_s": shown, "flooder": outcome}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m app.load", description=__doc__.split("\n")[0])
    parser.add_argument("--robot", default="ur5")
    parser.add_argument("--tabs", type=int, default=30)
    parser.add_argument("--moves", type=int, default=20)
    parser.add_argument("--scenario", choices=("class", "flood", "all"), default="all")
    parser.add_argument("--no-budget", action="store_true",
                        help="switch the message budget off (to compare)")  # fmt: skip
    args = parser.parse_args(argv)
    if args.scenario in ("class", "all"):
        r = run_class(args.robot, args.tabs, args.moves, budget=not args.no_budget)
        print(f"class: {r['tabs']} tabs drag at once ({r['moves']} updates each), {args.robot}")
        print(f"  last move shown: {_stats(r['last_move_shown_s'])}")
        print(f"  release drawn:   {_stats(r['release_drawn_s'])}")
    if args.scenario in ("flood", "all"):
        r = run_flood(args.robot, moves=args.moves, budget=not args.no_budget)
        print(f"flood: one client sends about 1,000 updates a second, one tab drags, {args.robot}")
        print(f"  move shown: {_stats(r['move_shown_s'])}; the flooder: {r['flooder']}")


if __name__ == "__main__":
    main()
