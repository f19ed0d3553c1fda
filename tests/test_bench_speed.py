"""``dqfabrik bench speed`` (small run: no compile-time subprocesses, no ikpy)."""

from __future__ import annotations

import json

from dqfabrik.bench.speed import format_speed, run_speed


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
