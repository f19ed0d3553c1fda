"""``dqfabrik bench motion``: the paper's "smoother motion" claim, measured.

The paper: FABRIK "provided smooth poses in each iteration and does not cause any excessive
movement", CCD "tend[s] to produce an excessive movement at the beginning" (Figure 5). For
every solve the figures of :mod:`dqfabrik.motion` (joint travel per iteration, the largest
single-iteration change of any joint, joint travel over the direct joint distance, the tip's
path over the straight line to the target) are taken from its trace, for FABRIK and CCD, and
for the Jacobian methods the paper names (DLS, pseudo-inverse, Jacobian transpose; in the
default settings only: the paper's stages change FABRIK and CCD alone):

* on Table 1's SCARA database (position only, tolerance 0.01 m, q0 = zeros);
* on puma560, kuka_kr_z5, ur5 and iiwa7, FK targets of random joints (position only and full
  pose, 1 mm and 1 mrad, q0 = zeros);

each in paper and default settings. Solve ``i`` is seeded ``i`` (as Table 1); success is
judged by yourdfpy forward kinematics of the returned joints.
"""

from __future__ import annotations

import time

import numpy as np

from .. import robots, solve
from ..motion import Motion, motion, summarize_motions
from .report import Progress, format_table, machine_info, machine_line
from .runner import SETTINGS, methods_for
from .targets import arm_targets, scara_database
from .verify import UrdfFK

__all__ = ["MOTION_ARMS", "format_motion", "run_motion"]

MOTION_ARMS = ("puma560", "kuka_kr_z5", "ur5", "iiwa7")
SCARA_TOL = 0.01  # m
ARM_TOL = 1e-3  # m
ARM_ORIENTATION_TOL = 1e-3  # rad
LABELS = {"fabrik": "FABRIK", "ccd": "CCD", "dls": "DLS", "pseudo-inverse": "Pseudo-inverse",
          "jacobian-transpose": "Jacobian transpose"}  # fmt: skip


class _Quiet:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> float:
        return 0.0


def _solve_all(chain, fk, targets, method, opts, tol, label, progress) -> tuple[list, dict]:
    """Traced solves of every target; their motions and the success rate (yourdfpy)."""
    bar = Progress(len(targets), label) if progress else _Quiet()
    motions: list[Motion] = []
    q = np.zeros((len(targets), chain.dof))
    for i, target in enumerate(targets):
        res = solve(
            chain,
            target,
            method=method,
            tol=tol,
            orientation_tol=ARM_ORIENTATION_TOL,
            seed=i,
            trace=True,
            **opts,
        )
        motions.append(motion(chain, res.trace, target))
        q[i] = res.q
        bar.update()
    bar.close()
    is_pose = np.ndim(targets) == 3
    check = fk.check(q, targets, tol=tol, orientation_tol=ARM_ORIENTATION_TOL if is_pose else None)
    summary = summarize_motions(motions)
    summary["success_rate"] = round(float(check.success.mean()), 4)
    return motions, summary


def run_motion(
    n: int | None = None,
    seed: int = 0,
    *,
    arm_targets_n: int | None = None,
    arms: tuple[str, ...] = MOTION_ARMS,
    progress: bool = True,
) -> tuple[dict, dict]:
    """The motion figures on ``n`` Table 1 targets (default 7,200) and ``arm_targets_n`` FK
    targets per arm and kind (default ``max(10, n / 72)``, 100 for the full database)."""
    n = 7200 if n is None else int(n)
    n_arm = arm_targets_n if arm_targets_n is not None else max(10, n // 72)
    t0 = time.perf_counter()
    blocks: dict[str, dict] = {}
    raw: dict[str, dict] = {}

    chain = robots.load("scara")
    fk = UrdfFK(robots.path("scara"), chain)
    db = scara_database(n, seed, chain=chain)
    for setting, opts in SETTINGS.items():
        key = f"scara/position/{setting}"
        blocks[key], raw[key] = {}, {}
        for method in methods_for(setting):
            label = f"motion scara {setting} {method}"
            ms, summary = _solve_all(
                chain, fk, db.positions, method, opts, SCARA_TOL, label, progress
            )
            blocks[key][method], raw[key][method] = summary, ms

    for name in arms:
        arm = robots.load(name)
        arm_fk = UrdfFK(robots.path(name), arm)
        tg = arm_targets(arm, n_arm, seed)
        for kind, targets in (("position", tg.positions), ("pose", tg.poses)):
            for setting, opts in SETTINGS.items():
                key = f"{name}/{kind}/{setting}"
                blocks[key], raw[key] = {}, {}
                for method in methods_for(setting):
                    label = f"motion {name} {kind} {setting} {method}"
                    ms, summary = _solve_all(
                        arm, arm_fk, targets, method, opts, ARM_TOL, label, progress
                    )
                    blocks[key][method], raw[key][method] = summary, ms

    data = {
        "claim": (
            "FABRIK 'provided smooth poses in each iteration and does not cause any excessive "
            "movement'; CCD 'tend[s] to produce an excessive movement at the beginning' (Fig. 5)"
        ),
        "definitions": {
            "configurations": "start of the attempt that holds the answer, then the "
            "configuration after each of its iterations, up to the answer",
            "travel_per_iteration_rad": "sum over joints of |dq| between consecutive "
            "configurations, per solve: total / iterations",
            "first_iteration_travel_rad": "joint travel of the first iteration",
            "first_iteration_share": "first iteration's travel over the total",
            "max_step_rad": "largest |dq| of any joint in any one iteration",
            "travel_over_direct": "total joint travel over sum |q_end - q_start| (1 = no "
            "detour in joint space)",
            "tip_path_over_straight": "tip path length over the iterations over the distance "
            "from the start tip to the target (1 = straight at the target)",
            "profile_mean_travel_rad": "mean travel of iterations 1..10 over the solves that "
            "have them",
        },
        "scara": {
            "database": db.describe(),
            "tolerance_m": SCARA_TOL,
            "targets": "Table 1 database, position only",
        },
        "arms": {
            "names": list(arms),
            "n_targets": n_arm,
            "targets": "FK of joints uniform inside the limits (seeded); position only and "
            "full pose",
            "tolerance_m": ARM_TOL,
            "orientation_tolerance_rad": ARM_ORIENTATION_TOL,
        },
        "settings": {k: v for k, v in SETTINGS.items()},
        "q0": "zeros (chain.default_q())",
        "rows": blocks,
        "machine": machine_info(),
        "seconds_total": round(time.perf_counter() - t0, 2),
    }
    return data, {"motions": raw}


def _fmt(x, spec: str = ".2f") -> str:
    return "-" if x is None else format(x, spec)


def format_motion(data: dict) -> str:
    """One row per robot / targets / settings and method (FABRIK, CCD, then the Jacobian
    methods in the default settings)."""
    head = [
        "robot / targets / settings",
        "method",
        "it.",
        "travel rad",
        "rad/it.",
        "1st it. rad",
        "1st share",
        "max step rad",
        "travel/direct",
        "tip path/straight",
        "p90",
        "success",
        "restarted",
    ]
    rows = []
    for key, block in data["rows"].items():
        for method, r in block.items():
            label = LABELS[method]
            if not r.get("moving_solves"):
                continue
            rows.append(
                [
                    key,
                    label,
                    _fmt(r["mean_iterations"]),
                    _fmt(r["total_travel_rad"]["mean"]),
                    _fmt(r["travel_per_iteration_rad"]["mean"]),
                    _fmt(r["first_iteration_travel_rad"]["mean"]),
                    _fmt(r["first_iteration_share"]["mean"]),
                    _fmt(r["max_step_rad"]["mean"]),
                    _fmt(r["travel_over_direct"]["median"]),
                    _fmt(r["tip_path_over_straight"]["median"]),
                    _fmt(r["tip_path_over_straight"]["p90"]),
                    f"{100 * r['success_rate']:.1f}%",
                    f"{100 * r['restarted_rate']:.1f}%",
                ]
            )
    db = data["scara"]["database"]
    title = (
        f"Motion per solve (means over solves unless marked): SCARA {db['n']} Table 1 targets "
        f"(0.01 m); arms {data['arms']['n_targets']} FK targets per kind (1 mm, 1 mrad); "
        "q0 = zeros; the attempt that holds the answer"
    )
    notes = (
        "it.: iterations of that attempt. travel: sum |dq| over joints and iterations. 1st: "
        "the first iteration. max step: largest single-iteration change of any joint. "
        "travel/direct and tip path/straight: medians (p90: 90th percentile of tip "
        "path/straight); 1 = no detour."
    )
    return "\n".join([format_table(head, rows, title), notes, machine_line(data["machine"])])
