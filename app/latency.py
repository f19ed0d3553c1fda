"""Latency from a gizmo drag to the redrawn arm, measured on the server.

Starts a viser server in-process with one session on the server's own scene (no browser),
then plays drag gestures the way a browser sends them: a ``TransformControlsDragStartMessage``,
``--moves`` ``TransformControlsUpdateMessage`` moves along a path (at most one per 50 ms, the
browser's rate), and a ``TransformControlsDragEndMessage``, each handed to the server's
incoming-message dispatch on its event loop. Two figures per robot and method:

* **drag**: from an update message to the arm redrawn at its answer (the follow solve:
  warm-started from the previous move, untraced, the primary method);
* **release**: from the end message to the lesson's traced solve drawn (from the pose the
  gesture began at, with ghosts, skeletons, step text, readout and plot).

The path: half a horizontal circle of radius ``--radius`` from the robot's "mid" preset, with
a +-5 degree yaw wobble; 60 moves make steps of about 3 mm, a brisk hand drag. The lesson's
default settings (the paper's method) unless ``--beyond``.

Usage::

    python -m app.latency                       # 6-DOF robots and iiwa7, FABRIK and CCD
    python -m app.latency --robots puma560 --moves 100 --methods fabrik
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import time

import numpy as np
import viser
import viser._messages as messages

from .poses import pose_parts, rpy_to_wxyz, wxyz_to_rpy
from .robot import shipped_specs
from .session import Session

__all__ = ["drag", "main", "measure"]

DEFAULT_ROBOTS = ("puma560", "ur5", "kuka_kr_y5", "kuka_kr_z5", "iiwa7")


def _path(start: np.ndarray, moves: int, radius: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """``moves`` gizmo poses ``(wxyz, position)`` on a circle through ``start``."""
    wxyz0, p0 = pose_parts(start)
    rpy0 = wxyz_to_rpy(wxyz0)
    out = []
    for i in range(1, moves + 1):
        a = np.pi * i / moves  # half a circle: the release is away from the start
        p = p0 + radius * np.array([np.cos(a) - 1.0, np.sin(a), 0.0])
        rpy = rpy0 + np.array([0.0, 0.0, 5.0 * np.sin(a)])
        out.append((rpy_to_wxyz(rpy), p))
    return out


def send(server: viser.ViserServer, message: object) -> None:
    """Deliver ``message`` to ``server`` as a browser's would arrive: through its incoming-
    message dispatch, on its event loop (client id -1: the server's own scene)."""
    dispatch = server._websock_server._handle_incoming_message
    asyncio.run_coroutine_threadsafe(dispatch(-1, message), server.get_event_loop()).result(10)


def drag(server: viser.ViserServer, wxyz: np.ndarray, position: np.ndarray) -> None:
    """One gizmo move of ``/target`` (an update message)."""
    send(
        server,
        messages.TransformControlsUpdateMessage(
            name="/target", wxyz=tuple(map(float, wxyz)), position=tuple(map(float, position))
        ),
    )


def grab(server: viser.ViserServer) -> None:
    """The start of a drag gesture of ``/target``."""
    send(server, messages.TransformControlsDragStartMessage(name="/target"))


def release(server: viser.ViserServer) -> None:
    """The end of a drag gesture of ``/target``."""
    send(server, messages.TransformControlsDragEndMessage(name="/target"))


def wait_drawn(
    session: Session, kind: str, position: np.ndarray, after: int = 0, timeout: float = 60.0
):
    """The first job of ``kind`` numbered above ``after`` drawn for a target at ``position``
    (m), or ``None``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for p in reversed(session.published):
            if p.seq <= after:
                break
            if p.kind == kind and np.allclose(p.target[:3, 3], position, atol=1e-9):
                return p
        time.sleep(0.001)
    return None


def _percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def measure(
    server: viser.ViserServer, session: Session, moves: int, radius: float
) -> dict[str, float]:
    """One drag gesture of ``moves`` moves through ``server``'s message dispatch; ms."""
    start = session.lesson.presets["mid"]
    session.set_target(start)
    session.wait_idle(60)
    latencies, solves, iters = [], [], []
    grab(server)
    path = _path(start, moves, radius)
    for wxyz, pos in path:
        last = session.published[-1].seq
        t0 = time.perf_counter()
        drag(server, wxyz, pos)
        pub = wait_drawn(session, "follow", pos, after=last)
        t1 = time.perf_counter()
        if pub is None:
            raise RuntimeError("a move was not drawn within 60 s")
        latencies.append((t1 - t0) * 1e3)
        solves.append(sum(pub.solve_ms.values()))
        iters.append(sum(pub.iterations.values()))
        time.sleep(max(0.0, 0.05 - (t1 - t0)))
    draws = [p.draw_ms for p in session.published if p.kind == "follow"][-moves:]
    t0 = time.perf_counter()
    last = session.published[-1].seq
    release(server)
    pub = wait_drawn(session, "lesson", path[-1][1], after=last)
    t_release = (time.perf_counter() - t0) * 1e3
    return {
        "median": statistics.median(latencies),
        "p90": _percentile(latencies, 90),
        "max": max(latencies),
        "solve_median": statistics.median(solves),
        "iter_median": statistics.median(iters),
        "draw_median": statistics.median(draws),
        "release": t_release,
        "release_iters": sum(pub.iterations.values()) if pub else -1,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m app.latency", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--robots", nargs="*", default=list(DEFAULT_ROBOTS))
    parser.add_argument("--methods", nargs="*", default=["fabrik", "ccd"])
    parser.add_argument("--moves", type=int, default=60)
    parser.add_argument("--radius", type=float, default=0.06, help="path radius (m)")
    parser.add_argument(
        "--compare", action="store_true", help="also measure compare mode (FABRIK + CCD)"
    )
    parser.add_argument(
        "--beyond", action="store_true", help="beyond the paper (folded passes and refine)"
    )
    args = parser.parse_args(argv)
    specs = {s.label: s for s in shipped_specs()}
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = Session(server, list(specs.values()), specs[args.robots[0]])
    session.wait_ready(60)
    session.change("beyond", bool(args.beyond))
    print(
        f"{'robot':<12} {'dof':>3} {'method':<7} {'median':>8} {'p90':>8} {'max':>8} "
        f"{'solve':>7} {'iters':>5} {'draw':>6} {'release':>8} {'it':>4}"
        f"   (ms; drag: per move, {args.moves} moves)"
    )
    try:
        for name in args.robots:
            if session.robot is None or session.robot.spec.label != name:
                session.worker.submit("robot", specs[name])
                time.sleep(0.1)
                session.wait_ready(60)
                session.wait_idle(60)
            runs = [(m, False) for m in args.methods] + [("fabrik", True)] * args.compare
            for method, compare in runs:
                session.change("method", method)
                session.change("compare", compare)
                session.wait_idle(60)
                label = "both" if compare else method.upper()
                r = measure(server, session, args.moves, args.radius)
                print(
                    f"{name:<12} {session.robot.chain.dof:>3} {label:<7} {r['median']:>8.1f} "
                    f"{r['p90']:>8.1f} {r['max']:>8.1f} {r['solve_median']:>7.1f} "
                    f"{r['iter_median']:>5.0f} {r['draw_median']:>6.1f} {r['release']:>8.1f} "
                    f"{r['release_iters']:>4}",
                    flush=True,
                )
    finally:
        session.close()
        server.stop()


if __name__ == "__main__":
    main()
