"""``dqfabrik bench speed`` (small run: no compile-time subprocesses, no ikpy)."""

from __future__ import annotations

import json

import numpy as np

from dqfabrik.bench.speed import _orders, format_speed, run_speed


def test_speed_bench_rows_and_json():
    """Every row is there (compiled, plain Python, the option rows) with success judged by
    yourdfpy, the compiled batch equals solve() one by one, and the table prints and
    serialises."""
    data, _ = run_speed(n=6, batch=48, peers=False, compile_times=False, progress=False)
    kinds = {(r["solver"], r["path"], r["targets"]) for r in data["rows"]}
    for method in ("fabrik", "ccd"):
        for path in ("compiled", "plain"):
            for targets in ("position", "pose", "drag (pose, trace)"):
                assert (method, path, targets) in kinds
    assert all(0.0 <= r["success_rate"] <= 1.0 for r in data["rows"])
    assert any(r["path"] == "compiled" and "back_to_back_median_ms" in r for r in data["rows"])
    assert data["batch_equals_solve_one_by_one"] is True
    options = {r["targets"]: r for r in data["rows"] if "x_default" in r}
    assert "pose, trace='joint'" in options and "pose, ccd_order='base-first'" in options
    text = format_speed(data)
    assert "solves/s" in text and "back to back" in text and "TRAC-IK" in text
    json.dumps(data)


def test_each_solver_follows_each_other_about_equally_often():
    """What runs just before a call sets its cost (a peer's solve evicts the kernel from the
    caches), so the interleaving is a seeded permutation per target: over 300 targets each of
    five solvers comes right after each other one (or first in a row) in a fair share of the
    rows. A rotation of one order put the compiled FABRIK call after ikpy's in every row."""
    orders = _orders(5, 300, 2026)
    assert orders.shape == (300, 5)
    assert all(sorted(row) == list(range(5)) for row in orders)
    np.testing.assert_array_equal(orders, _orders(5, 300, 2026))  # seeded
    follows = np.zeros((5, 5), dtype=int)  # follows[a, b]: a called right after b
    for row in orders:
        for before, after in zip(row[:-1], row[1:]):
            follows[after, before] += 1
    # 300 rows, 4 neighbours per row: each ordered pair about 60 times (binomial, sd 7).
    off = follows[~np.eye(5, dtype=bool)]
    assert off.min() >= 35 and off.max() <= 85, follows
