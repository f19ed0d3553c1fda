"""Benchmarks reproducing the paper's experiments (issue 4): ``dqfabrik bench SUBCOMMAND``.

* ``table1``: Table 1 on a seeded 7,200-target SCARA database (:func:`scara_database`),
  DQ FABRIK against DQ CCD beside the paper's numbers, plus puma560 and iiwa7 at 1 mm, and
  iterations against distance from the base (the paper's near-base observation).
* ``figure4``: error against iteration for one target, both methods (Figures 4 and 5).
* ``circle``: following a circle with points 10 and 30 degrees apart, warm-started (Figure 6).
* ``models``: kuka_kr_z5, kuka_kr_y5 and puma560 reaching a target turned 90 deg about z
  (Figure 7).
* ``peers``: ikpy beside FABRIK and CCD on the shipped 6- and 7-DOF arms.
* ``rates``: success, iterations and time per shipped robot, method and settings.
* ``speed``: the cost of one ``solve()``, compiled and numpy, beside ikpy (issue 9).
* ``motion``: the paper's smoother-motion claim measured: joint travel per iteration, the
  largest single-iteration joint change, the tip's path against the straight line, on the
  Table 1 targets and the 6- and 7-DOF arms (:mod:`dqfabrik.motion`).
* ``experiment``: :func:`run_experiment` (shared with the app) on the SCARA's rings and the
  arms, Table 1 and iteration histograms per robot, each run as CSV.
* ``ccd-variants``: the CCD variants a reader would try to reproduce Table 1's 11.66 (sweep
  order, classic aim, counting joint updates), beside the paper's figure.

Every success is checked with yourdfpy forward kinematics. matplotlib (plots) and ikpy
(peers) are optional and imported only when used. Each benchmark is a function returning
``(data, raw)``: JSON-ready results and the arrays its plot needs.

The target generators are plain seeded functions for reuse::

    from dqfabrik.bench import scara_database, arm_targets
    db = scara_database(7200, seed=0)        # db.positions (7200, 3)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .experiment import (
    Experiment,
    MethodRun,
    format_experiment,
    read_csv,
    run_experiment,
    run_experiment_bench,
    write_csv,
)
from .experiments import (
    CCD_FORMULATION,
    PAPER_TABLE1,
    format_circle,
    format_figure4,
    format_models,
    format_peers,
    format_table1,
    model_target,
    run_circle,
    run_figure4,
    run_models,
    run_peers,
    run_table1,
)
from .motion import format_motion, run_motion
from .rates import format_rates, run_rates
from .speed import format_speed, run_speed
from .targets import ArmTargets, ScaraDatabase, arm_targets, scara_database
from .variants import CCD_VARIANTS, format_ccd_variants, joint_updates, run_ccd_variants

__all__ = [
    "BENCHMARKS",
    "CCD_FORMULATION",
    "CCD_VARIANTS",
    "PAPER_TABLE1",
    "ArmTargets",
    "Experiment",
    "MethodRun",
    "Benchmark",
    "ScaraDatabase",
    "arm_targets",
    "joint_updates",
    "model_target",
    "run_ccd_variants",
    "read_csv",
    "run_circle",
    "run_experiment",
    "run_figure4",
    "run_models",
    "run_motion",
    "run_peers",
    "run_rates",
    "run_speed",
    "run_table1",
    "scara_database",
    "write_csv",
]


@dataclass(frozen=True)
class Benchmark:
    """One subcommand: what it shows, how to run, print and plot it."""

    name: str
    help: str
    run: Callable[..., tuple[dict, dict]]
    format: Callable[[dict], str]
    plot: str | None  # name of the function in dqfabrik.bench.plots


BENCHMARKS: dict[str, Benchmark] = {
    b.name: b
    for b in (
        Benchmark(
            "table1",
            "Table 1: FABRIK vs CCD on the 7,200-target SCARA database (tol 0.01 m) beside the "
            "paper, puma560 and iiwa7 at 1 mm, and iterations against distance from the base",
            run_table1,
            format_table1,
            "plot_table1",
        ),
        Benchmark(
            "figure4",
            "Figures 4-5: error against iteration (log) and poses for one SCARA target",
            run_figure4,
            format_figure4,
            "plot_figure4",
        ),
        Benchmark(
            "circle",
            "Figure 6: following a circle, points 10 and 30 deg apart, warm-started",
            run_circle,
            format_circle,
            "plot_circle",
        ),
        Benchmark(
            "models",
            "Figure 7: kuka_kr_z5, kuka_kr_y5, puma560 reaching a target turned 90 deg about z",
            run_models,
            format_models,
            "plot_models",
        ),
        Benchmark(
            "peers",
            "ikpy (position only, full pose) beside FABRIK and CCD on the 6- and 7-DOF arms",
            run_peers,
            format_peers,
            None,
        ),
        Benchmark(
            "rates",
            "success, iterations and solve time per shipped robot, method and settings (the "
            "README's Measured tables; 300 FK targets per robot)",
            run_rates,
            format_rates,
            None,
        ),
        Benchmark(
            "speed",
            "what one solve() costs on ur5: compiled and plain-Python paths, ikpy, a traced drag, "
            "solve_batch throughput and compile times (300 FK targets; the README's speed table)",
            run_speed,
            format_speed,
            None,
        ),
        Benchmark(
            "motion",
            "the smoother-motion claim: joint travel per iteration, largest joint step, tip path "
            "over the straight line, FABRIK vs CCD on Table 1's targets and 4 arms",
            run_motion,
            format_motion,
            "plot_motion",
        ),
        Benchmark(
            "experiment",
            "the app's experiment runner: both methods on the SCARA rings and FK targets of "
            "puma560 and iiwa7, Table 1 and histograms per robot, CSV per run",
            run_experiment_bench,
            format_experiment,
            "plot_experiment",
        ),
        Benchmark(
            "ccd-variants",
            "the CCD variants a reader would try to reproduce Table 1's CCD 11.66 (base-first "
            "sweep, classic aim, each joint update counted) beside the paper, SCARA and arms",
            run_ccd_variants,
            format_ccd_variants,
            "plot_ccd_variants",
        ),
    )
}
