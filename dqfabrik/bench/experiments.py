"""The benchmarks of issue 4, each a function returning ``(data, raw)``.

``data`` is JSON-ready (numbers, strings, lists) and is what ``--json`` writes; ``raw`` holds
the arrays the plots need. Every success is judged by yourdfpy forward kinematics of the
returned joints (:mod:`dqfabrik.bench.verify`), never by the solver's own numbers.
"""

from __future__ import annotations

import math

import numpy as np

from .. import dq, robots
from .peers import IkpySolver, ikpy_missing
from .report import Progress, format_table, machine_info, machine_line
from .runner import JACOBIAN_METHODS, SETTINGS, Run, methods_for, run_batch, run_each, summarize
from .targets import arm_targets, scara_database
from .verify import UrdfFK

__all__ = [
    "CCD_FORMULATION",
    "PAPER_TABLE1",
    "run_circle",
    "run_figure4",
    "run_models",
    "run_peers",
    "run_table1",
]

SCARA_TOL = 0.01  # m: the paper's "0.01" for its experiments, read as metres
ARM_TOL = 1e-3  # m
ARM_ORIENTATION_TOL = 1e-3  # rad
TABLE1_ARMS = ("puma560", "iiwa7")
MODEL_ARMS = ("kuka_kr_z5", "kuka_kr_y5", "puma560")
PEER_ARMS = ("puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7")
TABLE1_LABELS = {
    "fabrik": "DQ FABRIK",
    "ccd": "DQ CCD",
    "dls": "DLS",
    "pseudo-inverse": "Pseudo-inverse",
    "jacobian-transpose": "Jacobian transpose",
}
"""The methods of Table 1's rows: the paper's two, then (default settings) the Jacobian methods
it names."""

PAPER_TABLE1 = {
    "fabrik": {
        "mean_iterations": 6.9485,
        "ms_per_solve": 62.16,
        "ms_per_iteration": 8.685,
        "success_rate": None,
    },
    "ccd": {
        "mean_iterations": 11.66467,
        "ms_per_solve": 66.03,
        "ms_per_iteration": 5.3075,
        "success_rate": None,
    },
    "n_targets": 7200,
    "tolerance": "0.01 (unit not stated; read as metres)",
    "machine": "custom MATLAB code on an Intel Core i5 2.5 GHz, no optimisations",
    "note": (
        "the paper does not report a success rate; its ms per iteration is not its ms per solve "
        "over its mean iterations (62.16 / 6.9485 = 8.95, 66.03 / 11.665 = 5.66), so it is "
        "presumably a mean of per-target ratios"
    ),
}

CCD_FORMULATION = (
    "optimal-angle CCD (Wang and Chen 1991) in dual-quaternion form: one iteration is one sweep "
    "from the last joint to the first; each joint turns about its own axis by the angle that "
    "best aligns the tip (position only: the tip point, as in classic CCD) with the target, "
    "using the same least-squares aim kernel as FABRIK, clamped to the joint limits"
)

TIMING_NOTE = (
    "ms/solve and ms/it: dqfabrik.solve() called once per target and timed with "
    "time.perf_counter (mean over the timed solves; ms/it = their total time / their total "
    "iterations); batch ms/target: one dqfabrik.solve_batch() call over all targets, wall time "
    "/ targets (throughput). success: yourdfpy FK of the returned q within tolerance and every "
    "joint within the URDF limits."
)


# ------------------------------------------------------------------------------ helpers


class _Quiet:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> float:
        return 0.0


def _progress(total: int, label: str, show: bool) -> Progress | _Quiet:
    return Progress(total, label) if show else _Quiet()


def _fk(name: str, chain) -> UrdfFK:
    return UrdfFK(robots.path(name), chain)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.2f}%"


def _num(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _subset(n: int, k: int) -> np.ndarray:
    """``k`` indices spread evenly over ``range(n)`` (targets are ordered by ring)."""
    k = max(1, min(n, k))
    return np.unique(np.linspace(0, n - 1, k).round().astype(int))


def _per_iteration(trace) -> tuple[list[int], list[float], list[float]]:
    """Iteration numbers and the errors at the end of each iteration (start row = iteration 0)."""
    its, pos, ori = [], [], []
    for i in range(len(trace)):
        last = i == len(trace) - 1 or trace.iteration[i + 1] != trace.iteration[i]
        if last:
            its.append(int(trace.iteration[i]))
            pos.append(float(trace.position_error[i]))
            ori.append(float(trace.orientation_error[i]))
    return its, pos, ori


def _tip_path(trace) -> np.ndarray:
    """``(S, 3)`` tip positions of the trace rows that are configurations (not a detached
    FABRIK forward stage)."""
    rows = ~np.isnan(trace.q).any(axis=1)
    return dq.translation(trace.frames[rows, -1])


# -------------------------------------------------------------------------------- table 1


def _bins(values: np.ndarray, edges: np.ndarray, runs: dict[str, Run]) -> dict:
    idx = np.clip(np.digitize(values, edges) - 1, 0, len(edges) - 2)
    out = {"edges_m": [round(float(e), 4) for e in edges], "count": []}
    for m in runs:
        out[f"{m}_mean_iterations"] = []
        out[f"{m}_restarted_rate"] = []
    for b in range(len(edges) - 1):
        sel = idx == b
        out["count"].append(int(sel.sum()))
        for m, run in runs.items():
            it = run.iterations[sel]
            out[f"{m}_mean_iterations"].append(round(float(it.mean()), 3) if sel.any() else None)
            rs = run.attempts[sel] > 1
            out[f"{m}_restarted_rate"].append(round(float(rs.mean()), 4) if sel.any() else None)
    return out


def run_table1(
    n: int = 7200,
    seed: int = 0,
    *,
    arm_targets_n: int | None = None,
    arms: tuple[str, ...] = TABLE1_ARMS,
    progress: bool = True,
) -> tuple[dict, dict]:
    """Table 1 on the SCARA (paper and default settings) and the same figures on
    ``arms`` at 1 mm.

    SCARA, paper: ``solve`` on every target (timed) and ``solve_batch`` (throughput).
    SCARA, default settings: ``solve_batch`` on every target, ``solve`` timed on a spread
    subset of ``max(50, n / 10)``. Arms: ``arm_targets_n`` targets (default ``max(20, n /
    10)``), position only and full pose, both settings: ``solve_batch`` on all, ``solve``
    timed on ``ceil(arm_targets_n / 18)`` (at least 2).
    """
    machine = machine_info()
    chain = robots.load("scara")
    db = scara_database(n, seed, chain=chain)
    fk = _fk("scara", chain)
    targets = db.positions
    paper = SETTINGS["paper"]
    rows: dict[str, dict] = {"paper": {}, "default": {}}
    raw_runs: dict[str, Run] = {}
    timed_idx = _subset(n, max(50, n // 10))
    for method in methods_for("default"):
        if method in JACOBIAN_METHODS:  # the paper's stages change nothing of theirs
            bar = _progress(len(timed_idx), f"table1 scara {method} (solve subset)", progress)
            dflt = run_batch(chain, targets, method=method, tol=SCARA_TOL)
            timed = run_each(chain, targets[timed_idx], method=method, tol=SCARA_TOL, progress=bar)
            bar.close()
            check = fk.check(dflt.q, targets, tol=SCARA_TOL)
            rows["default"][method] = summarize(dflt, check, timed)
            continue
        bar = _progress(n, f"table1 scara {method} paper (solve)", progress)
        run = run_each(chain, targets, method=method, tol=SCARA_TOL, progress=bar, **paper)
        bar.close()
        batch = run_batch(chain, targets, method=method, tol=SCARA_TOL, **paper)
        row = summarize(run, fk.check(run.q, targets, tol=SCARA_TOL))
        batch_check = fk.check(batch.q, targets, tol=SCARA_TOL)
        row["batch_ms_per_target"] = round(1e3 * batch.wall / n, 4)
        row["batch_mean_iterations"] = round(float(batch.iterations.mean()), 4)
        row["batch_success_rate"] = round(float(batch_check.success.mean()), 6)
        rows["paper"][method] = row
        raw_runs[method] = run

        bar = _progress(len(timed_idx), f"table1 scara {method} default (solve subset)", progress)
        dflt = run_batch(chain, targets, method=method, tol=SCARA_TOL)
        timed = run_each(chain, targets[timed_idx], method=method, tol=SCARA_TOL, progress=bar)
        bar.close()
        rows["default"][method] = summarize(dflt, fk.check(dflt.q, targets, tol=SCARA_TOL), timed)
        raw_runs[f"{method}_default"] = dflt

    r_edges = np.linspace(db.r_min, db.r_max, 9)
    d_edges = np.linspace(0.0, float(db.distance_from_start.max()) + 1e-9, 8)
    near_base = {
        "by_distance_from_base": _bins(
            db.distance_from_base, r_edges, {m: raw_runs[m] for m in ("fabrik", "ccd")}
        ),
        "by_distance_from_start": _bins(
            db.distance_from_start, d_edges, {m: raw_runs[m] for m in ("fabrik", "ccd")}
        ),
        "settings": "paper, solve() per target (the Table 1 runs)",
    }

    n_arm = arm_targets_n if arm_targets_n is not None else max(20, n // 10)
    k_arm = max(2, math.ceil(n_arm / 18))
    arm_data = {}
    for name in arms:
        arm_data[name] = _table1_arm(name, n_arm, k_arm, seed, progress)

    data = {
        "fabrik": rows["paper"]["fabrik"],
        "ccd": rows["paper"]["ccd"],
        "paper": PAPER_TABLE1,
        "machine": machine,
        "settings": {
            "robot": "scara",
            "tolerance_m": SCARA_TOL,
            "position_only": True,
            "q0": "zeros (chain.default_q())",
            "refine": False,
            "fold_orientation": False,
            "ccd": CCD_FORMULATION,
            "timing": TIMING_NOTE,
        },
        "database": db.describe(),
        "default_settings": rows["default"],
        "near_base": near_base,
        "arms": arm_data,
    }
    raw = {"database": db, "runs": raw_runs}
    return data, raw


def _table1_arm(name: str, n: int, k: int, seed: int, progress: bool) -> dict:
    chain = robots.load(name)
    tg = arm_targets(chain, n, seed)
    fk = _fk(name, chain)
    timed_idx = _subset(n, k)
    out = {
        "n_targets": n,
        "timed_solves": len(timed_idx),
        "tolerance_m": ARM_TOL,
        "orientation_tolerance_rad": ARM_ORIENTATION_TOL,
        "targets": "tip poses at joint vectors uniform inside the limits (seeded); q0 = zeros",
        "rows": {},
    }
    for kind in ("position", "pose"):
        targets = tg.positions if kind == "position" else tg.poses
        for setting, opts in SETTINGS.items():
            for method in methods_for(setting):
                label = f"table1 {name} {kind} {setting} {method}"
                bar = _progress(len(timed_idx) + 1, label, progress)
                batch = run_batch(
                    chain,
                    targets,
                    method=method,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL,
                    **opts,
                )
                bar.update()
                timed = run_each(
                    chain,
                    targets[timed_idx],
                    method=method,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL,
                    progress=bar,
                    **opts,
                )
                bar.close()
                check = fk.check(
                    batch.q,
                    targets,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL if kind == "pose" else None,
                )
                out["rows"].setdefault(f"{kind}/{setting}", {})[method] = summarize(
                    batch, check, timed
                )
    return out


def format_table1(data: dict) -> str:
    db = data["database"]
    paper = data["paper"]
    head = [
        "method",
        "settings",
        "mean it.",
        "median it.",
        "ms/solve",
        "ms/it.",
        "success",
        "restarted",
        "batch ms/target",
    ]
    rows = []
    for setting, block in (("paper", data), ("default", data["default_settings"])):
        for method in methods_for(setting):
            if method not in block:  # a file written before the Jacobian methods were measured
                continue
            label = TABLE1_LABELS[method]
            r = block[method]
            rows.append(
                [
                    label,
                    setting,
                    f"{r['mean_iterations']:.3f}",
                    f"{r['median_iterations']:g}",
                    _num(r["ms_per_solve"]),
                    _num(r["ms_per_iteration"], ".3f"),
                    _pct(r["success_rate"]),
                    _pct(r["restarted_rate"]),
                    _num(r["batch_ms_per_target"], ".3f"),
                ]
            )
    for method, label in (("fabrik", "DQ FABRIK"), ("ccd", "DQ CCD")):
        r = paper[method]
        rows.append(
            [
                f"{label} (paper)",
                "MATLAB",
                f"{r['mean_iterations']:.3f}",
                "-",
                f"{r['ms_per_solve']:.2f}",
                f"{r['ms_per_iteration']:g}",
                "-",
                "-",
                "-",
            ]
        )
    title = (
        f"Table 1: SCARA of Figure 1 (links 0.4 m + 0.3 m, +-170 deg), {db['n']} reachable targets "
        f"(seed {db['seed']}), tolerance {data['settings']['tolerance_m']} m, position only, "
        "q0 = zeros"
    )
    parts = [format_table(head, rows, title)]
    sub = data["default_settings"]["fabrik"]["timed_solves"]
    parts.append(
        f"paper rows: solve() timed on all {db['n']} targets; default rows: iterations and "
        f"success from solve_batch() on all, ms/solve from solve() on {sub} spread targets.\n"
        f"paper rows: {paper['machine']}.\n{TIMING_NOTE}\nCCD: {CCD_FORMULATION}.\n"
        + machine_line(data["machine"])
    )
    nb = data["near_base"]["by_distance_from_base"]
    nb_rows = []
    for b, count in enumerate(nb["count"]):
        nb_rows.append(
            [
                f"{nb['edges_m'][b]:.3f}-{nb['edges_m'][b + 1]:.3f}",
                count,
                _num(nb["fabrik_mean_iterations"][b]),
                _num(nb["ccd_mean_iterations"][b]),
                _pct(nb["fabrik_restarted_rate"][b]),
                _pct(nb["ccd_restarted_rate"][b]),
            ]
        )
    parts.append(
        format_table(
            [
                "distance from base (m)",
                "targets",
                "FABRIK it.",
                "CCD it.",
                "FABRIK rest.",
                "CCD rest.",
            ],
            nb_rows,
            "Near the base (paper, the Table 1 runs): mean iterations by distance from base",
        )
    )
    for name, arm in data["arms"].items():
        arm_rows = []
        for key, block in arm["rows"].items():
            kind, setting = key.split("/")
            for method, r in block.items():
                label = TABLE1_LABELS[method].removeprefix("DQ ")
                arm_rows.append(
                    [
                        f"{kind} {setting}",
                        label,
                        f"{r['mean_iterations']:.2f}",
                        f"{r['median_iterations']:g}",
                        _pct(r["success_rate"]),
                        _pct(r["restarted_rate"]),
                        _num(r["ms_per_solve"]),
                        _num(r["ms_per_iteration"], ".3f"),
                        _num(r["batch_ms_per_target"], ".3f"),
                    ]
                )
        parts.append(
            format_table(
                [
                    "targets / settings",
                    "method",
                    "mean it.",
                    "median it.",
                    "success",
                    "restarted",
                    "ms/solve",
                    "ms/it.",
                    "batch ms/target",
                ],
                arm_rows,
                f"{name}: {arm['n_targets']} reachable targets (FK of random joints, seed "
                f"{db['seed']}), tolerance 1 mm (pose: and 1 mrad), q0 = zeros; iterations and "
                f"success from solve_batch() on all, ms/solve from solve() on "
                f"{arm['timed_solves']}",
            )
        )
    return "\n\n".join(parts)


# ------------------------------------------------------------------------------- figure 4

FIGURE4_TARGET = (-0.25, 0.25 * math.sqrt(3.0), 0.3)  # 0.5 m from the base, 120 deg round


def run_figure4(
    *, tol: float = 1e-6, max_iter: int = 60, progress: bool = True
) -> tuple[dict, dict]:
    """Figure 4 and 5: error against iteration for one SCARA target, both methods
    (paper settings, from zeros), run on to ``tol`` to show the rates; the iteration at
    which each first gets within the Table 1 tolerance is marked."""
    chain = robots.load("scara")
    target = np.array(FIGURE4_TARGET)
    fk = _fk("scara", chain)
    data = {
        "robot": "scara",
        "target_m": target.tolist(),
        "tolerance_m": tol,
        "table1_tolerance_m": SCARA_TOL,
        "settings": "paper, position only, q0 = zeros",
        "machine": machine_info(),
    }
    raw = {"target": target, "traces": {}}
    bar = _progress(2, "figure4", progress)
    for method in ("fabrik", "ccd"):
        res = _solve_traced(chain, target, method, tol, max_iter)
        its, pos, _ = _per_iteration(res.trace)
        reached = next((i for i, p in zip(its, pos) if p < SCARA_TOL), None)
        check = fk.check(res.q[None], target[None], tol=SCARA_TOL)
        data[method] = {
            "iteration": its,
            "position_error_m": pos,
            "iterations_to_table1_tolerance": reached,
            "iterations": int(res.iterations),
            "converged": bool(res.converged),
            "attempts": int(res.attempts),
            "final_position_error_m_yourdfpy": float(check.position_error[0]),
        }
        raw["traces"][method] = res.trace
        bar.update()
    bar.close()
    return data, raw


def _solve_traced(chain, target, method, tol, max_iter, **kw):
    from .. import solve

    opts = dict(SETTINGS["paper"])
    opts.update(kw)
    return solve(chain, target, method=method, tol=tol, max_iter=max_iter, trace=True, **opts)


def format_figure4(data: dict) -> str:
    rows = []
    for method, label in (("fabrik", "DQ FABRIK"), ("ccd", "DQ CCD")):
        r = data[method]
        errs = r["position_error_m"]
        rows.append(
            [
                label,
                _num(r["iterations_to_table1_tolerance"], "d"),
                r["iterations"],
                f"{errs[0]:.3g}",
                f"{errs[min(5, len(errs) - 1)]:.3g}",
                f"{errs[min(10, len(errs) - 1)]:.3g}",
                f"{errs[-1]:.3g}",
            ]
        )
    t = data["target_m"]
    return format_table(
        [
            "method",
            "it. to 0.01 m",
            f"it. to {data['tolerance_m']:g} m",
            "err it.0",
            "it.5",
            "it.10",
            "final",
        ],
        rows,
        f"Figure 4: position error (m) per iteration, SCARA, target ({t[0]:.3f}, {t[1]:.3f}, "
        f"{t[2]:.3f}) m, paper, q0 = zeros",
    )


# --------------------------------------------------------------------------------- circle

CIRCLE_CENTER = (0.4, 0.0, 0.3)
CIRCLE_RADIUS = 0.2
CIRCLE_STEPS_DEG = (10, 30)


def run_circle(*, progress: bool = True) -> tuple[dict, dict]:
    """Figure 6: the target steps round a circle (10 and 30 degrees apart, one loop); every
    solve starts from the previous solution (q0 = previous q), the first from zeros."""
    chain = robots.load("scara")
    fk = _fk("scara", chain)
    center = np.array(CIRCLE_CENTER)
    start_tip = chain.fk(chain.default_q())[:3, 3]
    data = {
        "robot": "scara",
        "center_m": list(CIRCLE_CENTER),
        "radius_m": CIRCLE_RADIUS,
        "tolerance_m": SCARA_TOL,
        "start": "first point from q0 = zeros, then q0 = previous q",
        "machine": machine_info(),
        "steps": {},
    }
    raw = {"center": center, "radius": CIRCLE_RADIUS, "steps": {}}
    for step in CIRCLE_STEPS_DEG:
        ang = np.deg2rad(np.arange(0, 360, step))
        pts = center + CIRCLE_RADIUS * np.stack([np.cos(ang), np.sin(ang), 0 * ang], axis=1)
        chord = float(
            np.linalg.norm(pts[0] - start_tip)
            + np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
        )
        block = {"points": len(pts), "target_path_m": round(chord, 4)}
        raw["steps"][step] = {"points": pts}
        for setting in ("paper", "default"):
            for method in ("fabrik", "ccd"):
                bar = _progress(len(pts), f"circle {step} deg {method} {setting}", progress)
                run = run_each(
                    chain,
                    pts,
                    method=method,
                    tol=SCARA_TOL,
                    warm_start=True,
                    trace=True,
                    progress=bar,
                    warm_up=False,
                    **SETTINGS[setting],
                )
                bar.close()
                check = fk.check(run.q, pts, tol=SCARA_TOL)
                path = np.concatenate([_tip_path(t) for t in run.traces])
                path_len = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
                q_all = np.concatenate([chain.default_q()[None], run.q])
                block.setdefault(setting, {})[method] = {
                    "iterations": run.iterations.tolist(),
                    "position_error_m": [round(float(e), 6) for e in check.position_error],
                    "success": check.success.tolist(),
                    "success_rate": round(float(check.success.mean()), 4),
                    "mean_iterations": round(float(run.iterations.mean()), 3),
                    "max_iterations": int(run.iterations.max()),
                    "tip_path_m": round(path_len, 4),
                    "tip_path_over_target_path": round(path_len / chord, 3),
                    "joint_travel_rad": round(float(np.abs(np.diff(q_all, axis=0)).sum()), 3),
                    "ms_per_solve": round(1e3 * float(run.seconds.mean()), 3),
                }
                raw["steps"][step][(setting, method)] = {"path": path, "q": run.q}
        data["steps"][str(step)] = block
    return data, raw


def format_circle(data: dict) -> str:
    rows = []
    for step, block in data["steps"].items():
        for setting in ("paper", "default"):
            for method, label in (("fabrik", "FABRIK"), ("ccd", "CCD")):
                r = block[setting][method]
                rows.append(
                    [
                        f"{step} deg ({block['points']} pts)",
                        setting,
                        label,
                        f"{r['mean_iterations']:.2f}",
                        r["max_iterations"],
                        _pct(r["success_rate"]),
                        f"{max(r['position_error_m']) * 1e3:.2f}",
                        f"{r['tip_path_over_target_path']:.2f}",
                        f"{r['joint_travel_rad']:.2f}",
                        f"{r['ms_per_solve']:.2f}",
                    ]
                )
    c = data["center_m"]
    text = format_table(
        [
            "spacing",
            "settings",
            "method",
            "mean it.",
            "max it.",
            "success",
            "max err mm",
            "tip path / target path",
            "joint travel rad",
            "ms/solve",
        ],
        rows,
        f"Figure 6: circle of radius {data['radius_m']} m round ({c[0]}, {c[1]}, {c[2]}) m, SCARA, "
        f"tolerance {data['tolerance_m']} m, warm-started (q0 = previous q)",
    )
    per_point = []
    for step, block in data["steps"].items():
        r_f = block["paper"]["fabrik"]
        r_c = block["paper"]["ccd"]
        per_point.append(
            f"{step} deg, paper, iterations per point: FABRIK {r_f['iterations']}; "
            f"CCD {r_c['iterations']}"
        )
    return text + "\n" + "\n".join(per_point) + "\n" + machine_line(data["machine"])


# --------------------------------------------------------------------------------- models

MODEL_TARGET_OFFSET = (0.0, 0.15, -0.15)  # m, from the start tip
MODEL_TARGET_TURN_DEG = 90.0  # about the base z axis


def model_target(chain) -> np.ndarray:
    """The Figure 7 target: the start tip frame turned 90 deg about the base z axis, at a point
    0.15 m to the side (+y) and 0.15 m below the start tip."""
    start = chain.fk(chain.default_q())
    c, s = (
        math.cos(math.radians(MODEL_TARGET_TURN_DEG)),
        math.sin(math.radians(MODEL_TARGET_TURN_DEG)),
    )
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    target = np.eye(4)
    target[:3, :3] = rz @ start[:3, :3]
    target[:3, 3] = start[:3, 3] + np.array(MODEL_TARGET_OFFSET)
    return target


def run_models(*, progress: bool = True) -> tuple[dict, dict]:
    """Figure 7: kuka_kr_z5, kuka_kr_y5 and puma560 reach a target turned 90 deg about z;
    position and orientation error per iteration (traces), both methods and settings."""
    from .. import solve

    data = {
        "tolerance_m": ARM_TOL,
        "orientation_tolerance_rad": ARM_ORIENTATION_TOL,
        "target": "start tip frame turned 90 deg about base z, moved (0, +0.15, -0.15) m",
        "q0": "zeros",
        "machine": machine_info(),
        "robots": {},
    }
    raw = {}
    bar = _progress(len(MODEL_ARMS) * 4, "models", progress)
    for name in MODEL_ARMS:
        chain = robots.load(name)
        fk = _fk(name, chain)
        target = model_target(chain)
        block = {"target_pose": np.round(target, 6).tolist()}
        raw[name] = {"target": target}
        for setting in ("paper", "default"):
            for method in ("fabrik", "ccd"):
                res = solve(
                    chain,
                    target,
                    method=method,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL,
                    trace=True,
                    **SETTINGS[setting],
                )
                check = fk.check(
                    res.q[None], target[None], tol=ARM_TOL, orientation_tol=ARM_ORIENTATION_TOL
                )
                its, pos, ori = _per_iteration(res.trace)
                block.setdefault(setting, {})[method] = {
                    "iterations": int(res.iterations),
                    "attempts": int(res.attempts),
                    "success": bool(check.success[0]),
                    "position_error_m": float(check.position_error[0]),
                    "orientation_error_rad": float(check.orientation_error[0]),
                    "trace_iteration": its,
                    "trace_position_error_m": pos,
                    "trace_orientation_error_rad": ori,
                    "trace_stages": sorted(set(res.trace.stage.tolist())),
                }
                raw[name][(setting, method)] = res
                bar.update()
        data["robots"][name] = block
    bar.close()
    return data, raw


def format_models(data: dict) -> str:
    rows = []
    for name, block in data["robots"].items():
        for setting in ("paper", "default"):
            for method, label in (("fabrik", "FABRIK"), ("ccd", "CCD")):
                r = block[setting][method]
                rows.append(
                    [
                        name,
                        setting,
                        label,
                        r["iterations"],
                        r["attempts"],
                        "yes" if r["success"] else "NO",
                        f"{r['position_error_m'] * 1e3:.3f}",
                        f"{math.degrees(r['orientation_error_rad']):.3f}",
                    ]
                )
    return format_table(
        [
            "robot",
            "settings",
            "method",
            "iterations",
            "attempts",
            "success",
            "pos err mm",
            "ori err deg",
        ],
        rows,
        "Figure 7: target = start tip frame turned 90 deg about z, moved (0, +0.15, -0.15) m; "
        "tolerance 1 mm and 1 mrad; q0 = zeros; errors by yourdfpy",
    )


# ---------------------------------------------------------------------------------- peers


def run_peers(
    n: int = 50, seed: int = 0, *, arms: tuple[str, ...] = PEER_ARMS, progress: bool = True
) -> tuple[dict, dict]:
    """ikpy beside FABRIK and CCD (default settings) on the same ``n`` targets per arm, same
    start (zeros), one criterion (yourdfpy FK within 1 mm, and 1 mrad for full pose)."""
    missing = ikpy_missing()
    data = {
        "n_targets": n,
        "tolerance_m": ARM_TOL,
        "orientation_tolerance_rad": ARM_ORIENTATION_TOL,
        "targets": "tip poses at joint vectors uniform inside the limits (seeded); q0 = zeros",
        "dqfabrik_settings": "default (refine, folded orientation)",
        "timing": "one call per target, timed with time.perf_counter (solve() / "
        "ikpy Chain.inverse_kinematics)",
        "ikpy": "skipped: " + missing if missing else "ikpy defaults (least_squares)",
        "machine": machine_info(),
        "robots": {},
    }
    for name in arms:
        chain = robots.load(name)
        fk = _fk(name, chain)
        tg = arm_targets(chain, n, seed)
        ikpy_solver = None if missing else IkpySolver(robots.path(name), chain)
        block = {}
        q0 = chain.default_q()
        for kind in ("position", "pose"):
            targets = tg.positions if kind == "position" else tg.poses
            otol = ARM_ORIENTATION_TOL if kind == "pose" else None
            res = {}
            for method in ("fabrik", "ccd"):
                bar = _progress(n, f"peers {name} {kind} {method}", progress)
                run = run_each(
                    chain,
                    targets,
                    method=method,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL,
                    progress=bar,
                )
                bar.close()
                check = fk.check(run.q, targets, tol=ARM_TOL, orientation_tol=otol)
                res[method] = _peer_row(check.success, run.seconds, run.iterations)
            if ikpy_solver is not None:
                bar = _progress(n, f"peers {name} {kind} ikpy", progress)
                ikpy_solver.solve(tg.poses[0], q0, kind == "pose")  # warm-up
                qs, secs = [], []
                for pose in tg.poses:
                    qi, si = ikpy_solver.solve(pose, q0, kind == "pose")
                    qs.append(qi)
                    secs.append(si)
                    bar.update()
                bar.close()
                check = fk.check(np.array(qs), targets, tol=ARM_TOL, orientation_tol=otol)
                res["ikpy"] = _peer_row(check.success, np.array(secs), None)
            block[kind] = res
        data["robots"][name] = block
    return data, {}


def _peer_row(success: np.ndarray, seconds: np.ndarray, iterations: np.ndarray | None) -> dict:
    return {
        "success_rate": round(float(success.mean()), 4),
        "median_ms_per_solve": round(1e3 * float(np.median(seconds)), 3),
        "mean_ms_per_solve": round(1e3 * float(np.mean(seconds)), 3),
        "mean_iterations": None if iterations is None else round(float(iterations.mean()), 2),
    }


def format_peers(data: dict) -> str:
    rows = []
    for name, block in data["robots"].items():
        for kind in ("position", "pose"):
            for solver, label in (("fabrik", "DQ FABRIK"), ("ccd", "DQ CCD"), ("ikpy", "ikpy")):
                r = block[kind].get(solver)
                if r is None:
                    continue
                rows.append(
                    [
                        name,
                        "position only" if kind == "position" else "full pose",
                        label,
                        _pct(r["success_rate"]),
                        f"{r['median_ms_per_solve']:.2f}",
                        f"{r['mean_ms_per_solve']:.2f}",
                        _num(r["mean_iterations"]),
                    ]
                )
    text = format_table(
        ["robot", "target", "solver", "success", "median ms", "mean ms", "mean it."],
        rows,
        f"Peers: {data['n_targets']} targets per arm, same targets and start (zeros), success = "
        "yourdfpy FK within 1 mm (full pose: and 1 mrad), joints within limits; "
        "dqfabrik default settings",
    )
    note = "" if data["ikpy"].startswith("ikpy defaults") else "\n" + data["ikpy"]
    return text + note + "\n" + machine_line(data["machine"])
