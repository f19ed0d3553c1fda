"""``dqfabrik bench speed``: what one ``solve()`` costs, compiled and as plain Python, beside peers.

ur5 (by default), FK targets from the default start (:func:`~dqfabrik.bench.targets.arm_targets`),
every solver called through its public function, interleaved target by target in one process
(in a seeded random order per target: see :func:`_orders`), timed with ``time.perf_counter``.
Success is judged by yourdfpy's forward kinematics of the returned joints (1 mm, and 1 degree
for full pose) with every joint inside the limits. Rows:

* FABRIK and CCD, position and full pose, with the compiled kernel and with the same kernel
  run as plain Python (what answers while the compile runs), and ikpy (the bench extra) on
  the same targets;
* the options that once ran only on a slow path, compiled, beside the default call on the
  same targets: ``trace="joint"`` and base-first CCD;
* a drag: warm-started moves along a smooth joint path with ``trace=True``, the visualiser's
  call;
* ``solve_batch`` over ``batch`` targets (position), compiled and plain: throughput, success
  and mean iterations beside ``solve()`` on the same targets;
* compile time in fresh processes: with an empty numba cache, and again with the cache warm
  (import, a first traced solve meanwhile, and when the compiled kernel is ready).

TRAC-IK (pytracik) and Robotics Toolbox are reported as skipped when they are not installed (no
adapter for them is written yet). The machine is named with its load average: on a shared
machine the figures are noisy.
"""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

from .. import kernel, robots
from ..solver import solve, solve_batch
from .peers import IkpySolver, ikpy_missing
from .report import format_table, machine_info, machine_line
from .targets import arm_targets
from .verify import UrdfFK

__all__ = ["format_speed", "run_speed"]

POSITION_TOL = 1e-3
ORIENTATION_TOL = math.radians(1.0)


def _stats(seconds: list[float], iterations: list[int], success: np.ndarray) -> dict:
    s = np.asarray(seconds)
    it = np.asarray(iterations)
    total_it = int(it.sum())
    return {
        "n": len(s),
        "success_rate": round(float(np.mean(success)), 4),
        "median_ms": round(1e3 * float(np.median(s)), 4),
        "p90_ms": round(1e3 * float(np.percentile(s, 90)), 4),
        "mean_iterations": round(float(it.mean()), 2) if len(it) else None,
        "us_per_iteration": round(1e6 * float(s.sum()) / total_it, 2) if total_it else None,
    }


def _orders(m: int, n: int, seed: int) -> np.ndarray:
    """``(n, m)``: the order the ``m`` solvers are called in for each of ``n`` targets, a
    seeded random permutation per target.

    What runs just before a call sets what it costs: a peer's solve (ikpy's is the largest)
    evicts the kernel's code and data from the caches, and the next call pays to bring them
    back. A rotation of one order kept every solver behind the same neighbour on every target
    (the compiled FABRIK call always came after ikpy's, 2-3 times its cost after our own
    solvers); a permutation per target puts each solver behind each other one about equally
    often.
    """
    rng = np.random.default_rng(seed)
    return np.array([rng.permutation(m) for _ in range(n)])


def _compile_times(timeout: float = 900.0) -> dict:
    """In a fresh process with an empty numba cache, then again with that cache warm: the
    import, the first solve (a traced full pose, the visualiser's call, answered as plain
    Python while the kernel compiles in the background), and how long after that first call
    the compiled kernel is ready."""
    code = textwrap.dedent(
        """
        import time
        t0 = time.perf_counter()
        import numpy as np
        import dqfabrik
        t1 = time.perf_counter()
        chain = dqfabrik.robots.load("ur5")
        target = chain.fk(chain.default_q() + 0.4)
        t2 = time.perf_counter()
        res = dqfabrik.solve(chain, target, trace=True)
        t3 = time.perf_counter()
        path = "compiled" if res.compiled else "plain"
        ok = dqfabrik.warmup()
        t4 = time.perf_counter()
        print(ok, path, t1 - t0, t3 - t2, t4 - t2)
        """
    )
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        env.pop("DQFABRIK_JIT", None)
        for label in ("empty_cache", "warm_cache"):
            run = subprocess.run(
                [sys.executable, "-c", code], capture_output=True, text=True, env=env,
                timeout=timeout,
            )  # fmt: skip
            if run.returncode != 0:
                out[label] = {"error": run.stderr.strip().splitlines()[-1:]}
                continue
            ok, path, imp, first, ready = run.stdout.split()
            out[label] = {
                "compiled": ok == "True",
                "import_dqfabrik_s": round(float(imp), 3),
                "first_solve_s": round(float(first), 4),
                "first_solve_path": path,
                "compiled_ready_after_first_call_s": round(float(ready), 3),
            }
    return out


def _drag_path(chain, n: int, seed: int) -> np.ndarray:
    """``n`` joint vectors along a smooth random path inside the limits (about 1 degree per
    joint per step), the kind of motion a drag in the visualiser makes."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    q = np.clip(chain.default_q() + 0.3, lo, hi)
    vel = np.zeros(chain.dof)
    out = np.empty((n, chain.dof))
    for i in range(n):
        vel = 0.9 * vel + 0.1 * rng.normal(scale=0.02, size=chain.dof)
        q = np.clip(q + vel, lo, hi)
        out[i] = q
    return out


def run_speed(
    n: int = 300,
    seed: int = 2026,
    *,
    robot: str = "ur5",
    batch: int = 7200,
    peers: bool = True,
    compile_times: bool = True,
    progress: bool = True,
) -> tuple[dict, dict]:
    """The speed table on ``n`` targets of ``robot``; JSON-ready data."""
    chain = robots.load(robot)
    fk = UrdfFK(robots.path(robot), chain)
    tg = arm_targets(chain, n, seed)
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    data: dict = {
        "robot": robot,
        "n_targets": n,
        "tolerance_m": POSITION_TOL,
        "orientation_tolerance_rad": ORIENTATION_TOL,
        "targets": "tip poses at joint vectors uniform inside the limits (seeded); q0 = default",
        "timing": "public solve() per target, solvers interleaved target by target (seeded "
        "random order per target), time.perf_counter; success by yourdfpy FK",
        "machine": machine_info() | {"numba": _numba_version(), "load_average_before": load_before},
        "rows": [],
        "skipped": [],
    }
    t_c = time.perf_counter()
    compiled = kernel.warmup()
    data["in_process_warmup_s"] = round(time.perf_counter() - t_c, 3)
    if not compiled:
        data["skipped"].append(f"compiled kernel unavailable ({kernel.compile_status()})")

    solvers: list[tuple[str, str, object]] = []
    for method in ("fabrik", "ccd"):
        if compiled:
            solvers.append((method, "compiled", None))
        solvers.append((method, "plain", None))
    ik = None
    if peers:
        missing = ikpy_missing()
        if missing:
            data["skipped"].append(f"ikpy: {missing}")
        else:
            ik = IkpySolver(robots.path(robot), chain)
            solvers.append(("ikpy", f"ikpy {ik.version}", ik))
    for name, module in (("TRAC-IK", "pytracik"), ("Robotics Toolbox ik_LM", "roboticstoolbox")):
        note = "not installed" if _missing(module) else "installed, but no adapter written yet"
        data["skipped"].append(f"{name} ({module}): {note}")

    q0 = chain.default_q()
    for kind in ("position", "pose"):
        targets = tg.positions if kind == "position" else tg.poses
        seconds = {i: [] for i in range(len(solvers))}
        iters = {i: [] for i in range(len(solvers))}
        qs = {i: np.zeros((n, chain.dof)) for i in range(len(solvers))}
        for k, order in enumerate(_orders(len(solvers), n, seed)):
            for i in order:
                method, path, peer = solvers[i]
                if peer is not None:
                    q, sec = peer.solve(tg.poses[k], q0, kind == "pose")
                    qs[i][k] = q
                    seconds[i].append(sec)
                    continue
                t = time.perf_counter()
                res = solve(chain, targets[k], method=method, seed=k, compiled=path == "compiled")
                seconds[i].append(time.perf_counter() - t)
                iters[i].append(res.iterations)
                qs[i][k] = res.q
        otol = ORIENTATION_TOL if kind == "pose" else None
        for i, (method, path, _) in enumerate(solvers):
            check = fk.check(qs[i], targets, tol=POSITION_TOL, orientation_tol=otol)
            row = {"solver": method, "path": path, "targets": kind}
            row |= _stats(seconds[i], iters[i], check.success)
            if path == "compiled":
                # The same solves back to back: caches warm (the interleaved figure above pays
                # for the other solvers evicting the kernel's code and data between calls).
                alone = []
                for k in range(n):
                    t = time.perf_counter()
                    solve(chain, targets[k], method=method, seed=k, compiled=True)
                    alone.append(time.perf_counter() - t)
                row["back_to_back_median_ms"] = round(1e3 * float(np.median(alone)), 4)
                row["back_to_back_p90_ms"] = round(1e3 * float(np.percentile(alone, 90)), 4)
            data["rows"].append(row)
        if progress:
            print(f"speed {kind}: done", file=sys.stderr, flush=True)

    if compiled:
        data["rows"].extend(_option_rows(chain, fk, tg, n))
        if progress:
            print("speed options: done", file=sys.stderr, flush=True)

    # A drag: warm-started moves with trace=True, as the visualiser solves.
    path_q = _drag_path(chain, n, seed)
    poses = chain.fk(path_q)
    for path in (["compiled"] if compiled else []) + ["plain"]:
        for method in ("fabrik", "ccd"):
            q_prev = path_q[0]
            sec, its, qs = [], [], np.zeros((n, chain.dof))
            for k in range(n):
                t = time.perf_counter()
                res = solve(chain, poses[k], method=method, q0=q_prev, trace=True,
                            compiled=path == "compiled")  # fmt: skip
                sec.append(time.perf_counter() - t)
                its.append(res.iterations)
                qs[k] = res.q
                q_prev = res.q
            check = fk.check(qs, poses, tol=POSITION_TOL, orientation_tol=ORIENTATION_TOL)
            row = {"solver": method, "path": path, "targets": "drag (pose, trace)"}
            data["rows"].append(row | _stats(sec, its, check.success))
    if progress:
        print("speed drag: done", file=sys.stderr, flush=True)

    # Batches: throughput, and the same answers as solve() one by one.
    if batch:
        bt = arm_targets(chain, batch, seed + 1).positions
        bcheck = {}
        threads = _threads()
        paths = [("plain", None)]
        if compiled:
            paths = [("compiled", threads), ("compiled", 1)] + paths
        for path, n_threads in paths:
            walls = []
            for _ in range(5 if path == "compiled" else 1):
                t = time.perf_counter()
                if path == "plain":
                    res = solve_batch(chain, bt, compiled=False)
                else:
                    with _num_threads(n_threads):
                        res = solve_batch(chain, bt, compiled=True)
                walls.append(time.perf_counter() - t)
            check = fk.check(res.q, bt, tol=POSITION_TOL)
            bcheck[path] = res
            data["rows"].append(
                {
                    "solver": "fabrik",
                    "path": path,
                    "targets": f"batch of {batch} (position)",
                    "threads": n_threads or 1,
                    "n": batch,
                    "success_rate": round(float(check.success.mean()), 4),
                    "mean_iterations": round(float(res.iterations.mean()), 2),
                    "solves_per_second": round(batch / float(np.median(walls))),
                    "best_solves_per_second": round(batch / min(walls)),
                    "walls_s": [round(w, 4) for w in walls],
                }
            )
        if compiled:
            one = [solve(chain, t, compiled=True) for t in bt]
            same = all(
                r.iterations == bcheck["compiled"].iterations[i]
                and r.attempts == bcheck["compiled"].attempts[i]
                for i, r in enumerate(one)
            )
            data["batch_equals_solve_one_by_one"] = bool(same)
            data["batch_solve_one_by_one_mean_iterations"] = round(
                float(np.mean([r.iterations for r in one])), 2
            )
        if progress:
            print("speed batch: done", file=sys.stderr, flush=True)

    if compile_times:
        data["compile"] = _compile_times()
    data["machine"]["load_average_after"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    _speedups(data)
    return data, {}


def _speedups(data: dict) -> None:
    """Each compiled row's median speed-up over ikpy (same targets) and over plain Python;
    each plain row's over ikpy too."""
    by = {(r["solver"], r["path"], r["targets"]): r for r in data["rows"]}
    for r in data["rows"]:
        if r["path"] not in ("compiled", "plain") or "median_ms" not in r:
            continue
        ref = by.get((r["solver"], "plain", r["targets"]))
        if ref and r["path"] == "compiled":
            r["speedup_vs_plain"] = round(ref["median_ms"] / r["median_ms"], 1)
        peer = next((p for k, p in by.items() if k[0] == "ikpy" and k[2] == r["targets"]), None)
        if peer:
            r["speedup_vs_ikpy"] = round(peer["median_ms"] / r["median_ms"], 1)


OPTION_ROWS = (
    ("fabrik", {}),
    ("fabrik", {"trace": True}),
    ("fabrik", {"trace": "joint"}),
    ("ccd", {}),
    ("ccd", {"ccd_order": "base-first"}),
    ("ccd", {"ccd_aim": "classic"}),
)
"""The option rows: each method's default call, then the options beside it."""


def _option_rows(chain, fk, tg, n: int) -> list[dict]:
    """Compiled full-pose solves with the options of :data:`OPTION_ROWS`, interleaved target by
    target; each row's median over its method's default call (``x default``)."""
    sec = [[] for _ in OPTION_ROWS]
    its = [[] for _ in OPTION_ROWS]
    qs = [np.zeros((n, chain.dof)) for _ in OPTION_ROWS]
    for k, order in enumerate(_orders(len(OPTION_ROWS), n, 0)):
        for i in order:
            method, kw = OPTION_ROWS[i]
            t = time.perf_counter()
            res = solve(chain, tg.poses[k], method=method, seed=k, compiled=True, **kw)
            sec[i].append(time.perf_counter() - t)
            its[i].append(res.iterations)
            qs[i][k] = res.q
    rows = []
    for i, (method, kw) in enumerate(OPTION_ROWS):
        check = fk.check(qs[i], tg.poses, tol=POSITION_TOL, orientation_tol=ORIENTATION_TOL)
        label = ", ".join(f"{k}={v!r}" for k, v in kw.items()) or "default call"
        row = {"solver": method, "path": "compiled", "targets": f"pose, {label}"}
        row |= _stats(sec[i], its[i], check.success)
        base = next(j for j, (m, o) in enumerate(OPTION_ROWS) if m == method and not o)
        row["x_default"] = round(float(np.median(sec[i]) / np.median(sec[base])), 2)
        rows.append(row)
    return rows


def _threads() -> int:
    import numba

    return numba.get_num_threads()


@contextlib.contextmanager
def _num_threads(n: int):
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def _alone(r: dict) -> str:
    if "back_to_back_median_ms" not in r:
        return "-"
    return f"{r['back_to_back_median_ms']:.3f}/{r['back_to_back_p90_ms']:.3f}"


def _missing(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is None


def _numba_version() -> str | None:
    try:
        from importlib.metadata import version

        return version("numba")
    except Exception:
        return None


def format_speed(data: dict) -> str:
    """The speed table, the batch rows, compile times and the machine."""
    rows = []
    for r in data["rows"]:
        if "median_ms" not in r:
            continue
        rows.append(
            [
                f"{r['solver']} {r['targets']}",
                r["path"],
                f"{100 * r['success_rate']:.1f}%",
                f"{r['median_ms']:.3f}",
                f"{r['p90_ms']:.3f}",
                "-" if r["mean_iterations"] is None else f"{r['mean_iterations']:.1f}",
                "-" if r["us_per_iteration"] is None else f"{r['us_per_iteration']:.1f}",
                r.get("speedup_vs_ikpy", "-"),
                r.get("x_default", "-"),
                _alone(r),
            ]
        )
    title = (
        f"solve() on {data['robot']}, {data['n_targets']} FK targets from the default start "
        "(drag: warm-started, trace=True); success by yourdfpy (1 mm; pose also 1 deg)"
    )
    header = ["solver / targets", "path", "success", "median ms", "p90 ms", "mean it",
              "us/it", "x ikpy", "x default", "back to back"]  # fmt: skip
    out = [format_table(header, rows, title)]
    batch = [
        [r["targets"], r["path"], r["threads"], f"{100 * r['success_rate']:.1f}%",
         f"{r['mean_iterations']:.2f}", f"{r['solves_per_second']:,}",
         f"{r['best_solves_per_second']:,}"]
        for r in data["rows"] if "solves_per_second" in r
    ]  # fmt: skip
    if batch:
        header = ["solve_batch", "path", "threads", "success", "mean it", "solves/s (median of 5)",
                  "best"]  # fmt: skip
        out.append(format_table(header, batch, "Batches"))
        if "batch_equals_solve_one_by_one" in data:
            out.append(
                "compiled batch equals solve() one by one (iterations, attempts): "
                f"{data['batch_equals_solve_one_by_one']}; solve() mean iterations "
                f"{data['batch_solve_one_by_one_mean_iterations']}"
            )
    out.append(
        "median/p90: solvers interleaved target by target; plain: the same kernel run as plain "
        "Python (it answers while the compile runs); x ikpy: ikpy's median over this row's; "
        "x default: this row's median over its method's default call (option rows); back to "
        "back: the compiled median/p90 ms over the same targets called in a row (warm caches)"
    )
    comp = data.get("compile")
    if comp:
        parts = []
        for label, c in comp.items():
            if "error" in c:
                parts.append(f"{label}: failed {c['error']}")
            else:
                parts.append(
                    f"{label.replace('_', ' ')}: first solve {1e3 * c['first_solve_s']:.0f} ms "
                    f"({c['first_solve_path']}), compiled path ready "
                    f"{c['compiled_ready_after_first_call_s']:.2f} s after it"
                )
        out.append("fresh process: " + "; ".join(parts))
    for note in data["skipped"]:
        out.append(f"skipped: {note}")
    m = data["machine"]
    out.append(machine_line(m) + f"; numba {m.get('numba')}")
    load = m.get("load_average_before"), m.get("load_average_after")
    if load[0] is not None:
        out.append(
            f"load average (1/5/15 min) before {tuple(round(x, 2) for x in load[0])}, after "
            f"{tuple(round(x, 2) for x in load[1])}: a shared machine makes these figures noisy"
        )
    return "\n\n".join(out)
