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
from .rates import format_rates, run_rates
from .speed import format_speed, run_speed
from .targets import ArmTargets, ScaraDatabase, arm_targets, scara_database

__all__ = [
    "BENCHMARKS",
    "CCD_FORMULATION",
    "PAPER_TABLE1",
    "ArmTargets",
    "Benchmark",
    "ScaraDatabase",
    "arm_targets",
    "model_target",
    "run_circle",
    "run_figure4",
    "run_models",
    "run_peers",
    "run_rates",
    "run_speed",
    "run_table1",
    "scara_database",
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
            "what one solve() costs on ur5: compiled and numpy paths, ikpy, a traced drag, "
            "solve_batch throughput and compile times (300 FK targets; the README's speed table)",
            run_speed,
            format_speed,
            None,
        ),
    )
}
