"""dqfabrik visualiser: drag a target, watch DQ FABRIK and CCD solve, step by step.

Serves a viser app (default http://127.0.0.1:8080) showing a URDF serial arm with its real
geometry. Every browser tab gets its own session:

* a target gizmo (and typed pose fields) that the selected solver follows on every move;
* ghosts of every iteration and skeletons of FABRIK's forward and backward stages;
* a step slider with play/pause and a sentence on what each step does (the paper's equations);
* error curves (log scale), a FABRIK-vs-CCD compare mode, solver settings, robot switching;
* the paper's Figure 6 circle demo with end-effector trails.

Nothing is fetched from the internet, by the server or the page.
"""

from __future__ import annotations

import math
import sys
import threading
import time

if __name__ == "__main__" and sys.argv[1:2] == ["export"]:  # python -m app export ...
    from .export import main as _export

    sys.exit(_export(sys.argv[2:]))

if __name__ == "__main__":  # refuse bad --port/--host/--package-dir before the heavy imports
    from .options import parse

    parse(sys.argv[1:])

import viser

from dqfabrik import DQFabrikError, warmup

from . import guard, memory, options
from .robot import RobotSpec, load_robot, shipped_specs, spec_from_arg
from .scene import camera_pose
from .session import Session
from .targets import presets
from .worker import Turns

__all__ = ["create_app", "main"]

# Every viser server started in this process gets the message size limit and Origin check.
guard.install()


FULL_PAGE = (
    "**This class server is full.** It serves {max_tabs} browser tabs at once, and all of "
    "them are open. Close a tab you no longer use (or ask the lecturer to start the server "
    "with a larger `--max-tabs`), then reload this page."
)
"""What a tab beyond ``--max-tabs`` is shown instead of a lesson."""


def create_app(
    server: viser.ViserServer,
    initial: RobotSpec,
    specs: list[RobotSpec] | None = None,
    max_tabs: int = options.DEFAULT_MAX_TABS,
) -> dict[int, Session]:
    """Give every client of ``server`` its own :class:`Session`, up to ``max_tabs`` at once
    (the next one is shown :data:`FULL_PAGE`); returns the live sessions."""
    specs = list(specs or shipped_specs())
    if initial.label not in {s.label for s in specs}:
        specs.insert(0, initial)
    sessions: dict[int, Session] = {}
    server.gui.configure_theme(
        control_width="large", show_logo=False, show_share_button=False, dark_mode=False
    )
    server.scene.set_up_direction("+z")
    # Shadow maps give software WebGL (no GPU) banding on round links, and cost frame time.
    server.scene.configure_default_lights(cast_shadow=False)
    robot = load_robot(initial)
    position, look_at = camera_pose(robot, list(presets(robot.chain).values())[:3])
    server.initial_camera.position = tuple(position)
    server.initial_camera.look_at = tuple(look_at)

    # A session takes a while to build (its panel, then its robot on its worker), and a tab
    # may close meanwhile: a slot is taken before the build, and a session whose tab has gone
    # by the time it is built is closed at once instead of being served forever.
    lock = threading.Lock()
    building: set[int] = set()
    gone: set[int] = set()
    memory.limit_arenas()  # before the sessions' threads start
    refused = Refusals()
    turns = Turns(TURNS)
    give_back = memory.GiveBack()

    def let_go(session: Session) -> None:
        session.close()
        give_back.soon()  # its memory, once a burst of closes is over

    @server.on_client_connect
    def _(client: viser.ClientHandle) -> None:
        cid = client.client_id
        with lock:
            taken = len(sessions) + len(building)
            if taken < max_tabs:
                building.add(cid)
        if taken >= max_tabs:
            client.gui.add_markdown(FULL_PAGE.format(max_tabs=max_tabs))
            line = refused.add(taken, max_tabs)
            if line:
                print(line, flush=True)
            return
        session = None
        try:
            session = Session(client, specs, initial, turns=turns)
        finally:
            with lock:
                building.discard(cid)
                left = cid in gone or session is None
                gone.discard(cid)
                if not left:
                    sessions[cid] = session
            if left and session is not None:
                let_go(session)

    @server.on_client_disconnect
    def _(client: viser.ClientHandle) -> None:
        with lock:
            session = sessions.pop(client.client_id, None)
            if session is None and client.client_id in building:
                gone.add(client.client_id)
        if session is not None:
            let_go(session)

    return sessions


class Refusals:
    """The lecturer's line for tabs turned away: the first at once, then at most one every
    ``every`` seconds with how many were turned away since (a hall of idle tabs reloading
    must not flood the terminal)."""

    def __init__(self, every: float = 10.0, clock=time.monotonic) -> None:
        self.every, self.clock = every, clock
        self._lock = threading.Lock()
        self._since = 0
        self._last = -math.inf

    def add(self, taken: int, max_tabs: int) -> str:
        """Count one refusal; the line to print now, or ``""``."""
        with self._lock:
            self._since += 1
            now = self.clock()
            if now - self._last < self.every:
                return ""
            count, self._since, self._last = self._since, 0, now
        tabs = "a tab" if count == 1 else f"{count} tabs"
        return f"dqfabrik app: {tabs} turned away, {taken} of {max_tabs} open (--max-tabs)"


def main(argv: list[str] | None = None) -> None:
    """Parse the command line and serve until interrupted; bad arguments exit with code 2."""
    if argv is None:  # the command line's own run: with the C allocator (app.memory)
        memory.use_c_allocator()
    parser = options.parser(__doc__.split("\n")[0])
    args = options.parse(argv, __doc__.split("\n")[0])  # host, port, package folders
    try:
        initial = spec_from_arg(args.robot, args.tip_link, args.base_link, args.packages)
        load_robot(initial)
    except DQFabrikError as exc:
        parser.error(str(exc))
    except Exception as exc:  # a loader failure nobody foresaw: still one line, not a traceback
        parser.error(f"cannot load {args.robot or 'the robot'}: {type(exc).__name__}: {exc}")
    guard.install(hosts=args.allow_host)
    # Compile the solver's fast path in the background; solves use numpy until it is ready.
    warmup(block=False)
    server = viser.ViserServer(host=args.host, port=args.port, verbose=False)
    if args.port != 0 and server.get_port() != args.port:  # taken since the check
        server.stop()
        parser.error(f"port {args.port} on {args.host} is busy: choose another --port")
    sessions = create_app(server, initial, max_tabs=args.max_tabs)
    print(f"dqfabrik app: http://{args.host}:{server.get_port()}  (Ctrl+C to stop)", flush=True)
    try:
        shown, last = None, 0.0
        while True:  # the lecturer's status: when the number of tabs changes, or each minute
            time.sleep(STATUS_EVERY)
            tabs = len(sessions)
            if tabs != shown or time.monotonic() - last > 60.0:
                print(status_line(tabs, args.max_tabs), flush=True)
                shown, last = tabs, time.monotonic()
    except KeyboardInterrupt:
        server.stop()


TURNS = 1
"""Tabs whose jobs run at once (:class:`~app.worker.Turns`); the others wait their turn."""

STATUS_EVERY = 2.0
"""Seconds between the server's looks at how many tabs are open."""


def status_line(tabs: int, max_tabs: int) -> str:
    """The lecturer's status: tabs open, and the machine's load (1-minute load average over
    its cores)."""
    import os

    try:
        load = f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    except (AttributeError, OSError):  # no load average on this platform
        load = "load unknown"
    return f"dqfabrik app: {tabs} of {max_tabs} tabs open, {load}"


if __name__ == "__main__":
    main()
