"""``dqfabrik bench ccd-variants``: the CCD variants a reader would try to reproduce Table 1.

The bench's Table 1 gets CCD needing fewer iterations than FABRIK on the SCARA, against the
paper's 11.66 vs 6.95. The paper does not say how its DQ CCD sweeps, aims or counts, so each
reading is measured on the same database (paper settings, tolerance 0.01 m, q0 = zeros,
solve ``i`` seeded ``i`` as in Table 1):

* the sweep order: tip to base (ours) or base to tip (``ccd_order="base-first"``);
* the aim: least squares over the tip's points (ours) or the classic joint-to-tip line
  (``ccd_aim="classic"``), identical without orientation control (one point);
* what an iteration is: a sweep (ours) or a single joint's update. The second count is read
  from a joint-level trace (``trace="joint"``): the joint turns made until the first
  configuration within tolerance, over all attempts (as if the solver checked the error after
  every joint). FABRIK's joint turns are counted the same way, for comparison.

Because classic and least-squares aims coincide on position targets, an arm block repeats the
variants on full-pose targets (puma560 and iiwa7, FK of random joints, 1 mm and 1 mrad), where
they differ. Success is judged by yourdfpy forward kinematics of the returned joints.
"""

from __future__ import annotations

import time

import numpy as np

from .. import robots, solve
from .report import Progress, format_table, machine_info, machine_line
from .runner import SETTINGS, run_batch, run_each
from .targets import arm_targets, scara_database
from .verify import UrdfFK

__all__ = ["CCD_VARIANTS", "format_ccd_variants", "joint_updates", "run_ccd_variants"]

SCARA_TOL = 0.01  # m, Table 1's tolerance
ARM_TOL = 1e-3  # m
ARM_ORIENTATION_TOL = 1e-3  # rad
VARIANT_ARMS = ("puma560", "iiwa7")
PAPER = {"fabrik": 6.9485, "ccd": 11.66467}

CCD_VARIANTS: tuple[tuple[str, str, dict], ...] = (
    ("ccd", "CCD tip-first, least-squares aim (ours, Table 1)", {}),
    ("ccd-base-first", "CCD base-first", {"ccd_order": "base-first"}),
    ("ccd-classic", "CCD classic aim", {"ccd_aim": "classic"}),
    (
        "ccd-classic-base-first",
        "CCD classic aim, base-first",
        {"ccd_aim": "classic", "ccd_order": "base-first"},
    ),
)
"""(key, label, solver options) of each CCD variant; ``method="ccd"`` for all."""


def joint_updates(trace, tol: float) -> int:
    """Joint turns in a joint-level ``trace`` up to its first configuration row within ``tol``
    (m, position), over all attempts; all its joint turns if no row gets there."""
    config = ~np.isnan(trace.q).any(axis=1)
    reached = np.flatnonzero(config & (trace.position_error <= tol))
    last = int(reached[0]) if reached.size else len(trace) - 1
    return int(np.sum(trace.joint[: last + 1] >= 0))


class _Quiet:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> float:
        return 0.0


def _quiet_progress(total: int, label: str, show: bool) -> Progress | _Quiet:
    return Progress(total, label) if show else _Quiet()


def _scara_row(
    chain, fk, db, method: str, options: dict, timed_idx, progress: bool
) -> tuple[dict, np.ndarray]:
    """Traced solves on every target (iterations, joint updates), untimed; times from
    untraced ``solve()`` calls on ``timed_idx``. Returns the row and the iterations."""
    paper = SETTINGS["paper"]
    n = len(db)
    iters = np.zeros(n, dtype=np.int64)
    updates = np.zeros(n, dtype=np.int64)
    attempts = np.zeros(n, dtype=np.int64)
    q = np.zeros((n, chain.dof))
    bar = _quiet_progress(n, f"ccd-variants scara {method} {options or ''}", progress)
    for i, target in enumerate(db.positions):
        res = solve(
            chain, target, method=method, tol=SCARA_TOL, seed=i, trace="joint", **paper, **options
        )
        iters[i], attempts[i], q[i] = res.iterations, res.attempts, res.q
        updates[i] = joint_updates(res.trace, SCARA_TOL)
        bar.update()
    bar.close()
    check = fk.check(q, db.positions, tol=SCARA_TOL)
    timed = run_each(
        chain, db.positions[timed_idx], method=method, tol=SCARA_TOL, **paper, **options
    )
    total_it = int(timed.iterations.sum())
    near = db.distance_from_base
    edges = np.linspace(db.r_min, db.r_max, 5)
    bins = np.clip(np.digitize(near, edges) - 1, 0, len(edges) - 2)
    row = {
        "mean_iterations": round(float(iters.mean()), 4),
        "median_iterations": float(np.median(iters)),
        "mean_joint_updates": round(float(updates.mean()), 4),
        "median_joint_updates": float(np.median(updates)),
        "success_rate": round(float(check.success.mean()), 6),
        "restarted_rate": round(float(np.mean(attempts > 1)), 6),
        "ms_per_solve": round(1e3 * float(timed.seconds.mean()), 4),
        "ms_per_iteration": round(1e3 * float(timed.seconds.sum()) / total_it, 4)
        if total_it
        else None,
        "timed_solves": len(timed_idx),
        "by_distance_from_base": {
            "edges_m": [round(float(e), 4) for e in edges],
            "mean_iterations": [round(float(iters[bins == b].mean()), 3) for b in range(4)],
            "restarted_rate": [round(float(np.mean(attempts[bins == b] > 1)), 4) for b in range(4)],
        },
    }
    return row, iters


def run_ccd_variants(
    n: int | None = None,
    seed: int = 0,
    *,
    arm_targets_n: int | None = None,
    arms: tuple[str, ...] = VARIANT_ARMS,
    progress: bool = True,
) -> tuple[dict, dict]:
    """Every CCD variant (and FABRIK) on the Table 1 database of ``n`` targets (default
    7,200), and on ``arm_targets_n`` full-pose targets per arm (default ``max(10, n / 72)``)."""
    n = 7200 if n is None else int(n)
    t0 = time.perf_counter()
    chain = robots.load("scara")
    fk = UrdfFK(robots.path("scara"), chain)
    db = scara_database(n, seed, chain=chain)
    timed_idx = np.unique(np.linspace(0, n - 1, max(1, min(n, max(20, n // 20)))).astype(int))
    scara, iterations = {}, {}
    runs = [("fabrik", "fabrik", {})] + [(k, "ccd", o) for k, _, o in CCD_VARIANTS]
    for key, method, options in runs:
        scara[key], iterations[key] = _scara_row(
            chain, fk, db, method, options, timed_idx, progress
        )

    n_arm = arm_targets_n if arm_targets_n is not None else max(10, n // 72)
    arm_data = {}
    for name in arms:
        arm_chain = robots.load(name)
        arm_fk = UrdfFK(robots.path(name), arm_chain)
        poses = arm_targets(arm_chain, n_arm, seed).poses
        block = {}
        for setting, opts in SETTINGS.items():
            rows = {}
            runs = [("fabrik", "fabrik", {})] + [(k, "ccd", o) for k, _, o in CCD_VARIANTS]
            for key, method, options in runs:
                batch = run_batch(
                    arm_chain,
                    poses,
                    method=method,
                    tol=ARM_TOL,
                    orientation_tol=ARM_ORIENTATION_TOL,
                    **opts,
                    **options,
                )
                check = arm_fk.check(
                    batch.q, poses, tol=ARM_TOL, orientation_tol=ARM_ORIENTATION_TOL
                )
                rows[key] = {
                    "mean_iterations": round(float(batch.iterations.mean()), 3),
                    "median_iterations": float(np.median(batch.iterations)),
                    "success_rate": round(float(check.success.mean()), 4),
                    "restarted_rate": round(float(np.mean(batch.attempts > 1)), 4),
                }
            block[setting] = rows
            if progress:
                print(f"ccd-variants {name} {setting}: done", flush=True)
        arm_data[name] = block

    data = {
        "paper": {"fabrik_mean_iterations": PAPER["fabrik"], "ccd_mean_iterations": PAPER["ccd"]},
        "variants": {key: {"label": label, "options": o} for key, label, o in CCD_VARIANTS},
        "scara": scara,
        "scara_settings": {
            "database": db.describe(),
            "tolerance_m": SCARA_TOL,
            "settings": "paper (refine off, paper's passes), position only, q0 = zeros",
            "iterations": "solve() per target with seed = target index, as Table 1",
            "joint_updates": "joint turns until the first configuration within tolerance, "
            "from trace='joint', over all attempts",
            "timing": f"solve() without trace on {len(timed_idx)} spread targets",
        },
        "arms": arm_data,
        "arm_settings": {
            "n_targets": n_arm,
            "targets": "full poses, FK of joints uniform inside the limits (seeded); q0 = zeros",
            "tolerance_m": ARM_TOL,
            "orientation_tolerance_rad": ARM_ORIENTATION_TOL,
            "iterations": "solve_batch()",
        },
        "machine": machine_info(),
        "seconds_total": round(time.perf_counter() - t0, 2),
    }
    return data, {"database": db, "iterations": iterations}


def format_ccd_variants(data: dict) -> str:
    """The SCARA variants beside the paper's 11.66, the arm block, and the near-base split."""
    s = data["scara"]
    paper = data["paper"]
    labels = {"fabrik": "DQ FABRIK (ours)"} | {k: v["label"] for k, v in data["variants"].items()}
    rows = []
    for key, r in s.items():
        ref = paper["fabrik_mean_iterations"] if key == "fabrik" else paper["ccd_mean_iterations"]
        rows.append(
            [
                labels[key],
                f"{r['mean_iterations']:.3f}",
                f"{r['median_iterations']:g}",
                f"{r['mean_joint_updates']:.3f}",
                f"{r['median_joint_updates']:g}",
                f"{ref:.2f}",
                f"{100 * r['success_rate']:.2f}%",
                f"{100 * r['restarted_rate']:.2f}%",
                "-" if r["ms_per_iteration"] is None else f"{r['ms_per_iteration']:.3f}",
            ]
        )
    db = data["scara_settings"]["database"]
    parts = [
        format_table(
            [
                "variant",
                "mean it.",
                "median it.",
                "mean joint upd.",
                "median upd.",
                "paper it.",
                "success",
                "restarted",
                "ms/it.",
            ],
            rows,
            f"CCD variants against the paper's Table 1 (FABRIK 6.95, CCD 11.66 mean iterations): "
            f"SCARA, {db['n']} targets (seed {db['seed']}), tol 0.01 m, the paper's method, "
            "q0 = zeros",
        ),
        "it.: iterations as the solver counts them (FABRIK: forward + backward pass; CCD: one "
        "sweep). joint upd.: single joint turns until the first configuration within 0.01 m "
        "(trace='joint'), as if the error were checked after every joint. ms/it.: "
        f"{data['scara_settings']['timing']} (FABRIK and the default CCD may run on the "
        "compiled path, the variants run on numpy: compare the variants with each other).",
    ]
    near_rows = []
    for key, r in s.items():
        b = r["by_distance_from_base"]
        near_rows.append(
            [labels[key]]
            + [
                f"{m:.2f} ({100 * rr:.0f}%)"
                for m, rr in zip(b["mean_iterations"], b["restarted_rate"])
            ]
        )
    edges = s["fabrik"]["by_distance_from_base"]["edges_m"]
    parts.append(
        format_table(
            ["variant"] + [f"{edges[i]:.2f}-{edges[i + 1]:.2f} m" for i in range(len(edges) - 1)],
            near_rows,
            "Mean iterations (restarted share) by the target's distance from the base axis",
        )
    )
    arm_rows = []
    for name, block in data["arms"].items():
        for setting, rows_ in block.items():
            for key, r in rows_.items():
                arm_rows.append(
                    [
                        name,
                        setting,
                        labels[key],
                        f"{r['mean_iterations']:.2f}",
                        f"{r['median_iterations']:g}",
                        f"{100 * r['success_rate']:.1f}%",
                        f"{100 * r['restarted_rate']:.1f}%",
                    ]
                )
    arm = data["arm_settings"]
    parts.append(
        format_table(
            ["robot", "settings", "variant", "mean it.", "median it.", "success", "restarted"],
            arm_rows,
            f"Full-pose targets ({arm['n_targets']} per arm, FK of random joints), 1 mm and "
            "1 mrad, q0 = zeros, solve_batch(); success by yourdfpy",
        )
    )
    parts.append(machine_line(data["machine"]))
    return "\n\n".join(parts)
