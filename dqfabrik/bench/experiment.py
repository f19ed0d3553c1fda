"""The paper's experiment on any chain, shared by ``dqfabrik bench experiment`` and the app.

:func:`run_experiment` solves ``N`` reachable targets with both methods in given settings and
returns per-target arrays (target positions, iterations, convergence, time per method), the
Table 1 summary (mean iterations, success, time) and iteration histograms; :func:`write_csv`
and :func:`read_csv` export and load it. No viser: the app calls it in a worker thread with a
progress callback and a cancel flag, and draws the targets as a point cloud.

Targets (``targets=``):

* ``"rings"``: the Table 1 database (:func:`~dqfabrik.bench.targets.scara_database`), for a
  planar 2R chain such as the shipped SCARA, position only;
* ``"random"``: the tip poses at joint vectors uniform inside the limits (FK of random joints,
  :func:`~dqfabrik.bench.targets.arm_targets`), full poses when ``orientation`` is on;
* ``"auto"``: rings when the chain is a SCARA-style 2R arm, else random.

How it solves: in chunks of ``chunk`` targets with :func:`dqfabrik.solve_batch` (the
compiled path when it is ready), both methods per chunk, so a cancelled run has both methods
on the same targets. A batch gives each target the answer ``solve(target, seed=0)`` gives (a
target's restarts depend on the seed and the target only), whatever the chunk. With
``exact=True`` (the default) the targets that restarted are solved again alone with
``solve(..., seed=i)``, ``i`` the target's index, as ``dqfabrik bench table1`` seeds them, so
that the runner's figures are Table 1's. A target's time is its share of the batch call's
wall time plus its own re-solve if it had one (throughput, not the latency of one ``solve``).
Measured (2-core machine, nothing else running, 2026-12-18): 1,000 full-pose puma560 targets,
the lesson's default settings, both methods (half of the solves restart): 0.32-0.45 s exact,
0.13 s not, compiled; 96 s and 58 s as plain Python (what answers while the compile runs).
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import compile_status, dq, solve, solve_batch
from ..chain import Chain
from ..errors import DQFabrikError
from ..options import Method
from .targets import arm_targets, scara_database, scara_geometry

__all__ = [
    "EXPERIMENT_ARMS",
    "Experiment",
    "MethodRun",
    "experiment_targets",
    "format_experiment",
    "read_csv",
    "run_experiment",
    "run_experiment_bench",
    "write_csv",
]

PLAIN_CHUNK = 10
"""Targets per ``solve_batch`` call while plain Python answers (the compile is not done, or
``compiled=False``). Measured on puma560, the lesson's default settings, both methods: 1,000
targets took 58 s as plain Python against 0.13 s compiled (``exact=False``), so a chunk of
250 would hold up a cancel or a progress report for 15 s; a chunk of 10 takes about 0.6 s,
and the run goes on compiled from the first chunk after the compile is done."""
METHODS = (Method.FABRIK.value, Method.CCD.value)  # the two the paper compares
ALL_METHODS = tuple(m.value for m in Method)
"""Every method an experiment can run (the Jacobian methods the paper names too)."""
TARGET_KINDS = ("auto", "rings", "random")
_CSV_MAGIC = "# dqfabrik experiment "
_RUN_FIELDS = (
    "iterations",
    "converged",
    "attempts",
    "seconds",
    "position_error",
    "orientation_error",
)


@dataclass(frozen=True)
class MethodRun:
    """One method's per-target outcome, ``(N,)`` arrays in target order."""

    iterations: np.ndarray  # int
    converged: np.ndarray  # bool
    attempts: np.ndarray  # int
    seconds: np.ndarray  # wall time spent on the target (s)
    position_error: np.ndarray  # m
    orientation_error: np.ndarray  # rad (0 for position-only targets)
    q: np.ndarray  # (N, dof) the answers (rad)

    def __len__(self) -> int:
        return int(self.iterations.shape[0])

    def summary(self) -> dict:
        """Table 1's figures: mean iterations, success, time; plus median and restarts."""
        n = len(self)
        if n == 0:
            return {"n_targets": 0}
        it = self.iterations
        total_it = int(it.sum())
        return {
            "n_targets": n,
            "mean_iterations": round(float(it.mean()), 4),
            "median_iterations": float(np.median(it)),
            "max_iterations": int(it.max()),
            "success_rate": round(float(self.converged.mean()), 6),
            "restarted_rate": round(float(np.mean(self.attempts > 1)), 6),
            "ms_per_target": round(1e3 * float(self.seconds.mean()), 4),
            "ms_per_iteration": round(1e3 * float(self.seconds.sum()) / total_it, 4)
            if total_it
            else None,
        }


@dataclass(frozen=True)
class Experiment:
    """``N`` targets solved by each method (``N`` < ``n_requested`` if cancelled).

    Attributes:
        robot: a label for the chain (its source file name, or what the caller passed).
        kind: ``"rings"`` or ``"random"``.
        positions: ``(N, 3)`` target positions in the base frame (m).
        poses: ``(N, 4, 4)`` target poses when orientation was controlled, else ``None``.
        distance_from_base: ``(N,)`` distance of each target from the first joint's axis (m).
        runs: ``{"fabrik": MethodRun, "ccd": MethodRun}`` (the methods asked for).
        settings: the solver options both methods used (JSON-ready).
        seed: the target seed; n_requested: how many targets were asked for.
        cancelled: whether the run stopped early; wall_seconds: the whole run's wall time.
        exact, chunk: how it was solved (see :func:`run_experiment`).
    """

    robot: str
    kind: str
    positions: np.ndarray
    poses: np.ndarray | None
    distance_from_base: np.ndarray
    runs: dict[str, MethodRun]
    settings: dict
    seed: int
    n_requested: int
    cancelled: bool = False
    wall_seconds: float = 0.0
    exact: bool = True
    chunk: int = 500

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def summary(self) -> dict:
        """Table 1 for this experiment: one row per method."""
        return {m: run.summary() for m, run in self.runs.items()}

    def histograms(self, edges: np.ndarray | None = None) -> dict:
        """Iteration counts per bin for each method, on shared ``edges`` (default: one bin per
        iteration count up to 40, then log-spaced bins up to the largest count)."""
        if edges is None:
            top = max([int(r.iterations.max()) for r in self.runs.values() if len(r)] or [0])
            edges = np.arange(0, min(top, 40) + 2, dtype=float)
            if top > 40:
                edges = np.unique(np.concatenate([edges, np.geomspace(41, top + 1, 12).round()]))
        edges = np.asarray(edges, dtype=float)
        out = {"edges": edges.tolist()}
        for m, run in self.runs.items():
            out[m] = np.histogram(run.iterations, bins=edges)[0].tolist()
        return out

    def fewer(self) -> np.ndarray:
        """``(N,)`` which method needed fewer iterations: ``"fabrik"``, ``"ccd"`` or ``"tie"``
        (needs both methods' runs)."""
        if not set(METHODS) <= set(self.runs):
            raise DQFabrikError("fewer() needs both methods' runs")
        d = self.runs["ccd"].iterations - self.runs["fabrik"].iterations
        return np.where(d > 0, "fabrik", np.where(d < 0, "ccd", "tie"))


def _first_axis_distance(chain: Chain, positions: np.ndarray) -> np.ndarray:
    """Distance (m) of points ``(N, 3)`` from the first joint's axis line (it does not move)."""
    frame = chain.frames(chain.default_q())[0]
    origin = dq.translation(frame)
    axis = dq.qrotate(frame[:4], chain.axes[0])
    rel = positions - origin
    return np.linalg.norm(rel - (rel @ axis)[:, None] * axis, axis=1)


def experiment_targets(
    chain: Chain, n: int, seed: int = 0, *, kind: str = "auto", orientation: bool = True
) -> tuple[str, np.ndarray, np.ndarray | None]:
    """The targets of an experiment: ``(kind, positions (n, 3), poses (n, 4, 4) or None)``.

    See the module docstring for the kinds; rings are position only.
    """
    if kind not in TARGET_KINDS:
        raise DQFabrikError(f"targets must be one of {TARGET_KINDS}, got {kind!r}")
    if int(n) < 1:
        raise DQFabrikError(f"n must be >= 1, got {n!r}")
    if kind == "auto":
        try:
            scara_geometry(chain)
            kind = "rings"
        except DQFabrikError:
            kind = "random"
    if kind == "rings":
        db = scara_database(int(n), seed, chain=chain)  # raises for a chain that is no SCARA
        return "rings", db.positions, None
    tg = arm_targets(chain, int(n), seed)
    return "random", tg.positions, (tg.poses if orientation else None)


def _cancelled(cancel) -> bool:
    if cancel is None:
        return False
    if hasattr(cancel, "is_set"):
        return bool(cancel.is_set())
    return bool(cancel())


def run_experiment(
    chain: Chain,
    n: int,
    *,
    settings: dict | None = None,
    methods: tuple[str, ...] = METHODS,
    seed: int = 0,
    targets: str = "auto",
    orientation: bool = True,
    robot: str | None = None,
    chunk: int = 500,
    exact: bool = True,
    progress: Callable[[int, int], None] | None = None,
    cancel=None,
) -> Experiment:
    """Solve ``n`` reachable targets of ``chain`` with each of ``methods``.

    Args:
        chain: the arm.
        n: how many targets (tens of thousands are fine).
        settings: options passed to :func:`dqfabrik.solve_batch` for both methods (``tol``,
            ``orientation_tol``, ``orientation``, ``refine``, ``fold_orientation``, ``limits``,
            ``max_iter``, ``ccd_order``, ``ccd_aim``, ``q0`` of shape ``(dof,)``); ``method``
            and ``seed`` are set here.
        methods: the methods to run, in order.
        seed: seeds the targets; target ``i``'s restarts are seeded ``i``.
        targets: ``"auto"``, ``"rings"`` or ``"random"`` (module docstring).
        orientation: full-pose random targets (rings are position only).
        robot: a label for the result (default: the chain's source file name).
        chunk: targets per ``solve_batch`` call (and between progress reports); at most
            :data:`PLAIN_CHUNK` while plain Python answers.
        exact: re-solve restarted targets alone with ``seed=i`` (Table 1's seeding);
            ``False``: every answer is ``solve(seed=0)``'s, a little faster (module docstring).
        progress: called as ``progress(done, total)`` after each chunk, ``total = n``.
        cancel: a ``threading.Event`` (or a callable returning True) that stops the run
            between chunks; the result then holds the targets done so far.

    Returns:
        An :class:`Experiment`.
    """
    if not isinstance(chain, Chain):
        raise DQFabrikError(f"chain must be a dqfabrik.Chain, got {type(chain).__name__}")
    for m in methods:
        if m not in ALL_METHODS:
            raise DQFabrikError(f"methods must be among {ALL_METHODS}, got {m!r}")
    if int(chunk) < 1:
        raise DQFabrikError(f"chunk must be >= 1, got {chunk!r}")
    opts = dict(settings or {})
    for key in ("method", "seed", "trace"):
        if key in opts:
            raise DQFabrikError(f"settings must not set {key!r}: run_experiment sets it")
    if opts.get("q0") is not None and np.ndim(opts["q0"]) != 1:
        raise DQFabrikError(
            f"settings['q0'] must be one start configuration ({chain.dof},), got shape "
            f"{np.shape(opts['q0'])}"
        )
    t_all = time.perf_counter()
    kind, positions, poses = experiment_targets(
        chain, n, seed, kind=targets, orientation=orientation
    )
    goal = poses if poses is not None else positions
    n = len(positions)
    cols: dict[str, dict[str, list]] = {m: {f: [] for f in (*_RUN_FIELDS, "q")} for m in methods}
    done = 0
    cancelled = False
    while done < n:
        if _cancelled(cancel):
            cancelled = True
            break
        size = min(int(chunk), PLAIN_CHUNK) if _plain_answers(opts) else int(chunk)
        idx = np.arange(done, min(done + size, n))
        for m in methods:
            _solve_chunk(chain, goal[idx], idx, m, opts, cols[m], exact)
        done = int(idx[-1]) + 1
        if progress is not None:
            progress(done, n)
    runs = {
        m: MethodRun(
            iterations=np.array(c["iterations"], dtype=np.int64),
            converged=np.array(c["converged"], dtype=bool),
            attempts=np.array(c["attempts"], dtype=np.int64),
            seconds=np.array(c["seconds"], dtype=float),
            position_error=np.array(c["position_error"], dtype=float),
            orientation_error=np.array(c["orientation_error"], dtype=float),
            q=np.array(c["q"], dtype=float).reshape(-1, chain.dof),
        )
        for m, c in cols.items()
    }
    label = robot or (Path(chain.source).stem if getattr(chain, "source", None) else "chain")
    return Experiment(
        robot=label,
        kind=kind,
        positions=positions[:done],
        poses=None if poses is None else poses[:done],
        distance_from_base=_first_axis_distance(chain, positions[:done]),
        runs=runs,
        settings=_jsonable(opts),
        seed=int(seed),
        n_requested=n,
        cancelled=cancelled,
        wall_seconds=round(time.perf_counter() - t_all, 4),
        exact=bool(exact),
        chunk=int(chunk),
    )


def _plain_answers(opts: dict) -> bool:
    """Whether the next ``solve_batch`` call runs as plain Python (see :data:`PLAIN_CHUNK`)."""
    if opts.get("compiled") is not None:
        return not opts["compiled"]
    return compile_status()["state"] != "ready"


def _solve_chunk(chain, goal, idx, method, opts, out, exact: bool) -> None:
    t = time.perf_counter()
    res = solve_batch(chain, goal, method=method, **opts)
    share = (time.perf_counter() - t) / len(idx)
    its, conv, att = res.iterations.copy(), res.converged.copy(), res.attempts.copy()
    pos, ori = res.position_error.copy(), res.orientation_error.copy()
    q = res.q.copy()
    secs = np.full(len(idx), share)
    # The batch seeds every target's restarts with 0; Table 1's runs seed target i's with i:
    # solve the targets that restarted again, alone, seeded by their index.
    for k in np.flatnonzero(att > 1) if exact else ():
        t = time.perf_counter()
        one = solve(chain, goal[k], method=method, seed=int(idx[k]), **opts)
        secs[k] += time.perf_counter() - t
        its[k], conv[k], att[k] = one.iterations, one.converged, one.attempts
        pos[k], ori[k], q[k] = one.position_error, one.orientation_error, one.q
    out["iterations"].extend(its.tolist())
    out["converged"].extend(conv.tolist())
    out["attempts"].extend(att.tolist())
    out["seconds"].extend(secs.tolist())
    out["position_error"].extend(pos.tolist())
    out["orientation_error"].extend(ori.tolist())
    out["q"].extend(q.tolist())


def _jsonable(opts: dict) -> dict:
    out = {}
    for k, v in opts.items():
        if isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


# ------------------------------------------------------------------------------------ CSV


def write_csv(exp: Experiment, path: str | Path) -> Path:
    """Write ``exp`` as CSV: a ``#`` line with the settings (JSON), a header, one row per
    target (its position, pose rotation, distance from the base, and each method's figures
    and joint angles). Floats are written exactly (``repr``), so :func:`read_csv` gives back
    the same arrays."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    dof = next(iter(exp.runs.values())).q.shape[1] if exp.runs else 0
    meta = {
        "robot": exp.robot,
        "kind": exp.kind,
        "settings": exp.settings,
        "seed": exp.seed,
        "n_requested": exp.n_requested,
        "cancelled": exp.cancelled,
        "wall_seconds": exp.wall_seconds,
        "exact": exp.exact,
        "chunk": exp.chunk,
        "methods": list(exp.runs),
        "dof": dof,
        "poses": exp.poses is not None,
    }
    header = ["index", "x", "y", "z", "distance_from_base"]
    if exp.poses is not None:
        header += [f"r{i}{j}" for i in range(3) for j in range(3)]
    for m in exp.runs:
        header += [f"{m}_{f}" for f in _RUN_FIELDS] + [f"{m}_q{j}" for j in range(dof)]
    with path.open("w", newline="") as fh:
        fh.write(_CSV_MAGIC + json.dumps(meta) + "\n")
        w = csv.writer(fh)
        w.writerow(header)
        for i in range(len(exp)):
            row: list = [i, *map(repr, exp.positions[i].tolist())]
            row.append(repr(float(exp.distance_from_base[i])))
            if exp.poses is not None:
                row += [repr(v) for v in exp.poses[i, :3, :3].ravel().tolist()]
            for run in exp.runs.values():
                row += [
                    int(run.iterations[i]),
                    int(run.converged[i]),
                    int(run.attempts[i]),
                    repr(float(run.seconds[i])),
                    repr(float(run.position_error[i])),
                    repr(float(run.orientation_error[i])),
                ]
                row += [repr(v) for v in run.q[i].tolist()]
            w.writerow(row)
    return path


def read_csv(path: str | Path) -> Experiment:
    """Load an :class:`Experiment` written by :func:`write_csv`."""
    path = Path(path)
    with path.open(newline="") as fh:
        first = fh.readline()
        if not first.startswith(_CSV_MAGIC):
            raise DQFabrikError(f"{path}: not a dqfabrik experiment CSV (no '{_CSV_MAGIC}' line)")
        try:
            meta = json.loads(first[len(_CSV_MAGIC) :])
        except json.JSONDecodeError as exc:
            raise DQFabrikError(f"{path}: bad settings line: {exc}") from exc
        reader = csv.DictReader(fh)
        rows = list(reader)
    try:
        positions = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
        positions = positions.reshape(len(rows), 3)
        dist = np.array([float(r["distance_from_base"]) for r in rows])
        poses = None
        if meta["poses"]:
            poses = np.tile(np.eye(4), (len(rows), 1, 1))
            poses[:, :3, 3] = positions
            rot = [[float(r[f"r{i}{j}"]) for i in range(3) for j in range(3)] for r in rows]
            poses[:, :3, :3] = np.array(rot).reshape(len(rows), 3, 3)
        runs = {}
        for m in meta["methods"]:
            runs[m] = MethodRun(
                iterations=np.array([int(r[f"{m}_iterations"]) for r in rows], dtype=np.int64),
                converged=np.array([r[f"{m}_converged"] == "1" for r in rows], dtype=bool),
                attempts=np.array([int(r[f"{m}_attempts"]) for r in rows], dtype=np.int64),
                seconds=np.array([float(r[f"{m}_seconds"]) for r in rows]),
                position_error=np.array([float(r[f"{m}_position_error"]) for r in rows]),
                orientation_error=np.array([float(r[f"{m}_orientation_error"]) for r in rows]),
                q=np.array(
                    [[float(r[f"{m}_q{j}"]) for j in range(meta["dof"])] for r in rows]
                ).reshape(len(rows), meta["dof"]),
            )
    except (KeyError, ValueError) as exc:
        raise DQFabrikError(f"{path}: malformed experiment CSV: {exc}") from exc
    return Experiment(
        robot=meta["robot"],
        kind=meta["kind"],
        positions=positions,
        poses=poses,
        distance_from_base=dist,
        runs=runs,
        settings=meta["settings"],
        seed=int(meta["seed"]),
        n_requested=int(meta["n_requested"]),
        cancelled=bool(meta["cancelled"]),
        wall_seconds=float(meta["wall_seconds"]),
        exact=bool(meta.get("exact", True)),
        chunk=int(meta.get("chunk", 500)),
    )


# ------------------------------------------------------------------- dqfabrik bench experiment

EXPERIMENT_ARMS = ("puma560", "iiwa7")


def run_experiment_bench(
    n: int | None = None,
    seed: int = 0,
    *,
    arm_targets_n: int | None = None,
    arms: tuple[str, ...] = EXPERIMENT_ARMS,
    csv_dir: str | Path | None = None,
    progress: bool = True,
) -> tuple[dict, dict]:
    """:func:`run_experiment` on the SCARA's Table 1 rings (``n``, default 7,200) and on
    ``arms`` (``arm_targets_n`` full-pose FK targets each, default 300), paper and
    default settings (the default with the Jacobian methods too: the paper's stages change
    FABRIK and CCD alone); Table 1 summaries and histograms as JSON, each run as CSV in
    ``csv_dir`` (none if ``None``)."""
    from .. import robots
    from .report import machine_info
    from .runner import SETTINGS, methods_for

    n = 7200 if n is None else int(n)
    n_arm = 300 if arm_targets_n is None else int(arm_targets_n)
    plan = [("scara", n, 0.01, None)] + [(a, n_arm, 1e-3, 1e-3) for a in arms]
    data: dict = {"machine": machine_info(), "seed": seed, "runs": {}, "csv": []}
    raw: dict = {}
    for name, count, tol, otol in plan:
        chain = robots.load(name)
        for setting, opts in SETTINGS.items():
            settings = dict(opts, tol=tol) | ({"orientation_tol": otol} if otol else {})
            t = time.perf_counter()
            exp = run_experiment(
                chain, count, settings=settings, methods=methods_for(setting), seed=seed,
                robot=name,
            )  # fmt: skip
            if progress:
                print(
                    f"experiment {name} {setting}: {count} targets in "
                    f"{time.perf_counter() - t:.1f} s",
                    flush=True,
                )
            key = f"{name}/{setting}"
            data["runs"][key] = {
                "robot": name,
                "settings_name": setting,
                "targets": exp.kind,
                "n_targets": len(exp),
                "settings": exp.settings,
                "summary": exp.summary(),
                "histograms": exp.histograms(),
                "fewer_iterations": {
                    w: int(np.sum(exp.fewer() == w)) for w in ("fabrik", "ccd", "tie")
                },
                "wall_seconds": exp.wall_seconds,
            }
            raw[key] = exp
            if csv_dir is not None:
                out = write_csv(exp, Path(csv_dir) / f"experiment_{name}_{setting}.csv")
                data["csv"].append(str(out))
    return data, raw


def format_experiment(data: dict) -> str:
    """Table 1 per robot and settings: mean iterations, success, time, and who needed fewer."""
    from .experiments import TABLE1_LABELS
    from .report import format_table, machine_line

    rows = []
    for key, r in data["runs"].items():
        for m, s in r["summary"].items():
            label = TABLE1_LABELS[m]
            rows.append(
                [
                    key,
                    label,
                    r["n_targets"],
                    f"{s['mean_iterations']:.3f}",
                    f"{s['median_iterations']:g}",
                    f"{100 * s['success_rate']:.2f}%",
                    f"{s['ms_per_target']:.3f}",
                    "-" if s["ms_per_iteration"] is None else f"{s['ms_per_iteration']:.3f}",
                    r["fewer_iterations"].get(m, "-"),
                ]
            )
    table = format_table(
        [
            "robot / settings",
            "method",
            "targets",
            "mean it.",
            "median it.",
            "success",
            "ms/target",
            "ms/it.",
            "fewer it.",
        ],
        rows,
        "Experiment (shared with the app): Table 1 per robot; SCARA: the Table 1 rings "
        "(0.01 m), arms: full-pose FK targets (1 mm, 1 mrad); q0 = zeros",
    )
    note = (
        "success: the solver's own convergence (dqfabrik bench table1 checks with yourdfpy). "
        "ms/target: solve_batch() wall time per target, plus the single re-solve of restarted "
        "targets (throughput). fewer it.: targets where this method needed fewer iterations than "
        "the other of FABRIK and CCD."
    )
    parts = [table, note]
    if data.get("csv"):
        parts.append("CSV: " + ", ".join(data["csv"]))
    parts.append(machine_line(data["machine"]))
    return "\n".join(parts)
