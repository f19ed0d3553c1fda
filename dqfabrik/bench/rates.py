"""``dqfabrik bench rates``: success, iterations and time per robot, method and settings.

The README's "Measured" tables. Targets are tip poses of joint vectors drawn inside the limits
(:func:`~dqfabrik.bench.targets.arm_targets`), solved from the default start; success is
judged by yourdfpy's forward kinematics of the returned joints (1 mm, and 1 degree for full
pose) with every joint inside its limits. Iterations come from one ``solve_batch`` over all
targets; the median time from ``solve()`` on the first ``timed`` of them.
"""

from __future__ import annotations

import math

import numpy as np

from .. import robots
from .report import format_table, machine_info
from .runner import run_batch, run_each
from .targets import arm_targets
from .verify import UrdfFK

__all__ = ["RATE_ROBOTS", "RATE_ROWS", "format_rates", "run_rates"]

RATE_ROBOTS = ("planar3", "puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7")
POSITION_TOL = 1e-3  # m
ORIENTATION_TOL = math.radians(1.0)  # rad, for judging success (the solver's own is 1e-3)

RATE_ROWS: tuple[tuple[str, str, str, dict], ...] = (
    ("fabrik", "position", "default", {}),
    ("fabrik", "pose", "default", {}),
    ("ccd", "position", "default", {}),
    ("ccd", "pose", "default", {}),
    ("fabrik", "position", "paper", {"refine": False, "fold_orientation": False}),
    ("fabrik", "pose", "paper", {"refine": False, "fold_orientation": False}),
    ("ccd", "position", "no refine", {"refine": False}),
    ("ccd", "pose", "no refine", {"refine": False}),
    ("dls", "position", "jacobian", {}),
    ("dls", "pose", "jacobian", {}),
    ("pseudo-inverse", "position", "jacobian", {}),
    ("pseudo-inverse", "pose", "jacobian", {}),
    ("jacobian-transpose", "position", "jacobian", {}),
    ("jacobian-transpose", "pose", "jacobian", {}),
)
"""(method, targets, settings label, solver options) for each row."""


def run_rates(
    n: int = 300,
    seed: int = 2026,
    *,
    timed: int = 40,
    names: tuple[str, ...] = RATE_ROBOTS,
    progress: bool = True,
) -> tuple[dict, dict]:
    """Every row of :data:`RATE_ROWS` on ``n`` targets per robot; JSON-ready data."""
    data = {
        "n_targets": n,
        "timed_solves": min(timed, n),
        "tolerance_m": POSITION_TOL,
        "orientation_tolerance_rad": ORIENTATION_TOL,
        "targets": "tip poses at joint vectors uniform inside the limits (seeded); q0 = default",
        "machine": machine_info(),
        "robots": {},
    }
    for name in names:
        chain = robots.load(name)
        fk = UrdfFK(robots.path(name), chain)
        tg = arm_targets(chain, n, seed)
        rows = []
        for method, kind, label, options in RATE_ROWS:
            targets = tg.poses if kind == "pose" else tg.positions
            batch = run_batch(chain, targets, method=method, **options)
            otol = ORIENTATION_TOL if kind == "pose" else None
            check = fk.check(batch.q, targets, tol=POSITION_TOL, orientation_tol=otol)
            each = run_each(chain, targets[: min(timed, n)], method=method, **options)
            rows.append(
                {
                    "method": method,
                    "targets": kind,
                    "settings": label,
                    "success_rate": round(float(check.success.mean()), 6),
                    "mean_iterations": round(float(batch.iterations.mean()), 3),
                    "median_iterations": float(np.median(batch.iterations)),
                    "mean_attempts": round(float(batch.attempts.mean()), 3),
                    "median_ms_per_solve": round(1e3 * float(np.median(each.seconds)), 3),
                }
            )
            if progress:
                print(f"rates {name} {method} {kind} {label}: done", flush=True)
        data["robots"][name] = rows
    return data, {}


def format_rates(data: dict) -> str:
    """One table per settings group: success / mean iterations / median ms per robot."""
    out = []
    groups = {"default": ("default",), "paper / no refine": ("paper", "no refine"),
              "Jacobian methods": ("jacobian",)}  # fmt: skip
    for group, wanted in groups.items():
        header = ["robot"]
        table = []
        for name, rows in data["robots"].items():
            picked = [r for r in rows if r["settings"] in wanted]
            if not header[1:]:
                header += [f"{r['method']} {r['targets']}" for r in picked]
            table.append(
                [name]
                + [
                    f"{100 * r['success_rate']:.1f}% / {r['mean_iterations']:.1f} / "
                    f"{_ms(r['median_ms_per_solve'])} ms"
                    for r in picked
                ]
            )
        title = (
            f"Success / mean iterations / median solve() time, {data['n_targets']} FK targets "
            f"per robot, {group} settings (1 mm; pose also 1 deg; checked with yourdfpy)"
        )
        out.append(format_table(header, table, title))
    machine = data["machine"]
    out.append(f"machine: {machine.get('cpu', '?')}, {machine.get('cores', '?')} cores")
    return "\n\n".join(out)


def _ms(ms: float) -> str:
    """Milliseconds to two significant digits (the compiled path is well under 1 ms)."""
    return f"{ms:.2g}" if ms < 10 else f"{ms:.0f}"
