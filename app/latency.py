"""Latency from a gizmo drag to the redrawn pose, ghosts and plot, measured on the server.

Starts a viser server in-process with one session on the server's own scene (no browser),
then feeds it ``--moves`` gizmo moves along a path: each move is a
``TransformControlsUpdateMessage`` handed to the server's incoming-message dispatch on its
event loop, the same path a browser's drag takes. A move counts as done when the session has
solved it (``trace=True``, once per method) and redrawn the robot, ghosts, skeleton, readout,
step text and plot. Moves are sent one at a time, at most one per 50 ms (the browser's rate).

The path: a horizontal circle of radius ``--radius`` through the robot's "mid" preset, with
a +-5 degree yaw wobble; 60 moves make steps of about 6 mm, a brisk hand drag. Every solve
starts from the previous answer (continuity), as in the app's default.

Usage::

    python -m app.latency                       # 6-DOF robots and iiwa7, FABRIK and CCD
    python -m app.latency --robots puma560 --moves 100 --methods fabrik

Measured on the 2-core development machine (Intel Xeon, no GPU), Python 3.11.7, numpy 2.4.6,
viser 1.1.1, dqfabrik at commit 24f24c6 (``--compare`` adds the "both" rows)::

    robot        dof method    median      p90      max   solve iters   draw   (ms per drag)
    puma560        6 FABRIK      12.5     15.5    138.0     6.1     3    4.7
    puma560        6 CCD         11.4     16.3    103.3     4.8     3    4.6
    puma560        6 both        14.0     19.0    180.9     7.7     6    4.7
    ur5            6 FABRIK      12.6     33.6    303.7     6.0     3    4.6
    ur5            6 CCD         11.9     28.3    198.4     4.9     3    4.7
    kuka_kr_y5     6 FABRIK      11.4     14.6     15.2     5.3     2    4.3
    kuka_kr_y5     6 CCD         10.4     12.5     13.6     4.1     2    4.4
    kuka_kr_z5     6 FABRIK      10.2     13.3     64.9     4.6     2    3.5
    kuka_kr_z5     6 CCD          9.4     11.6     13.6     3.5     2    3.8
    iiwa7          7 FABRIK      10.7     14.0     17.5     5.0     2    3.7
    iiwa7          7 CCD         11.8     13.7     15.5     4.9     3    5.2
    iiwa7          7 both        14.7     16.6     22.0     7.9     5    5.1

"solve" is the solver's share and "draw" the redraw's; the rest is message dispatch and
thread hand-over. The max rows are the moves where a method stalls and refines or restarts.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import time

import numpy as np
import viser
import viser._messages as messages

from .robot import shipped_specs
from .runner import pose_parts, rpy_to_wxyz, wxyz_to_rpy
from .session import Session

__all__ = ["drag", "main", "measure"]

DEFAULT_ROBOTS = ("puma560", "ur5", "kuka_kr_y5", "kuka_kr_z5", "iiwa7")


def _path(start: np.ndarray, moves: int, radius: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """``moves`` gizmo poses ``(wxyz, position)`` on a circle through ``start``."""
    wxyz0, p0 = pose_parts(start)
    rpy0 = wxyz_to_rpy(wxyz0)
    out = []
    for i in range(1, moves + 1):
        a = 2 * np.pi * i / moves
        p = p0 + radius * np.array([np.cos(a) - 1.0, np.sin(a), 0.0])
        rpy = rpy0 + np.array([0.0, 0.0, 5.0 * np.sin(a)])
        out.append((rpy_to_wxyz(rpy), p))
    return out


def drag(server: viser.ViserServer, wxyz: np.ndarray, position: np.ndarray) -> None:
    """Deliver one gizmo move of ``/target`` to ``server`` as a browser's drag would arrive:
    a ``TransformControlsUpdateMessage`` through its incoming-message dispatch, on its loop."""
    msg = messages.TransformControlsUpdateMessage(
        name="/target", wxyz=tuple(map(float, wxyz)), position=tuple(map(float, position))
    )
    dispatch = server._websock_server._handle_incoming_message
    asyncio.run_coroutine_threadsafe(dispatch(-1, msg), server.get_event_loop()).result(10)


def _percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def measure(
    server: viser.ViserServer, session: Session, moves: int, radius: float
) -> dict[str, float]:
    """Feed ``moves`` drags to ``session`` through ``server``'s message dispatch; stats in ms."""
    start = session._scene.presets["mid"]
    session.set_target(start, solve=False)
    session.wait_published(session.request_solve(), 60)
    latencies, solves, iters = [], [], []
    for wxyz, pos in _path(start, moves, radius):
        t0 = time.perf_counter()
        drag(server, wxyz, pos)
        seq = session._seq
        pub = session.wait_published(seq, 60)
        t1 = time.perf_counter()
        if pub is None:
            raise RuntimeError(f"move {seq} was not drawn within 60 s")
        latencies.append((t1 - t0) * 1e3)
        solves.append(sum(pub.solve_ms.values()))
        iters.append(sum(pub.iterations.values()))
        time.sleep(max(0.0, 0.05 - (t1 - t0)))
    return {
        "median": statistics.median(latencies),
        "p90": _percentile(latencies, 90),
        "max": max(latencies),
        "solve_median": statistics.median(solves),
        "iter_median": statistics.median(iters),
        "draw_median": statistics.median([p.draw_ms for p in session.published[-moves:]]),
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
        "--compare", action="store_true", help="also measure compare mode (FABRIK + CCD per drag)"
    )
    args = parser.parse_args(argv)
    specs = {s.label: s for s in shipped_specs()}
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = Session(server, list(specs.values()), specs[args.robots[0]])
    session.wait_ready(60)
    print(
        f"{'robot':<12} {'dof':>3} {'method':<7} {'median':>8} {'p90':>8} {'max':>8} "
        f"{'solve':>7} {'iters':>5} {'draw':>6}   (ms per drag, {args.moves} moves)"
    )
    try:
        for name in args.robots:
            if session.robot is None or session.robot.spec.label != name:
                session.worker.submit("robot", specs[name])
                time.sleep(0.1)
                session.wait_ready(60)
            runs = [(m, False) for m in args.methods] + [("fabrik", True)] * args.compare
            for method, compare in runs:
                label = "FABRIK" if method == "fabrik" else "CCD"
                session.ui_setup.method.value = label
                session.ui_setup.compare.value = compare
                session.worker.wait_idle(60)
                label = "both" if compare else label
                r = measure(server, session, args.moves, args.radius)
                print(
                    f"{name:<12} {session.robot.chain.dof:>3} {label:<7} {r['median']:>8.1f} "
                    f"{r['p90']:>8.1f} {r['max']:>8.1f} {r['solve_median']:>7.1f} "
                    f"{r['iter_median']:>5.0f} {r['draw_median']:>6.1f}",
                    flush=True,
                )
    finally:
        session.close()
        server.stop()


if __name__ == "__main__":
    main()
