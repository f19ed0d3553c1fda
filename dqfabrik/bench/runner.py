"""Timed solver runs and their summaries.

Two ways to time, always named in the output:

* ``solve`` timing (:func:`run_each`): one :func:`dqfabrik.solve` call per target, each timed
  with ``time.perf_counter`` (one untimed warm-up call first). Solve ``i`` is seeded with
  ``seed=i``, so that the restarts of different targets are independent draws (as they are
  in a batch); with one seed for all, every stalled target would restart from the same
  configuration. "ms per solve" is the mean of
  these calls and "ms per iteration" their total time over their total iterations. This is
  what the paper's per-solve MATLAB times compare with.
* ``solve_batch`` timing (:func:`run_batch`): one vectorised :func:`dqfabrik.solve_batch`
  call over all targets; "batch ms per target" is its wall time over the number of targets
  (throughput, not latency).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .. import solve, solve_batch, warmup
from ..chain import Chain
from ..options import PRESETS, Method
from .report import Progress
from .verify import Check

__all__ = ["SETTINGS", "Run", "run_batch", "run_each", "summarize"]

SETTINGS: dict[str, dict] = {
    name: {"refine": o.refine, "fold_orientation": o.fold_orientation}
    for name, o in PRESETS.items()
}
"""The presets' stages beyond the paper by name (:data:`dqfabrik.options.PRESETS`): the paper's
method alone, and the library's default."""
PAPER_METHODS = (Method.FABRIK.value, Method.CCD.value)
"""The two methods the paper compares."""
JACOBIAN_METHODS = (Method.DLS.value, Method.PSEUDO_INVERSE.value, Method.JACOBIAN_TRANSPOSE.value)
"""The Jacobian methods the paper names beside them."""


def methods_for(setting: str) -> tuple[str, ...]:
    """The methods measured in ``setting``: the Jacobian methods once, in the default (the
    paper's stages change FABRIK and CCD alone)."""
    return PAPER_METHODS + (JACOBIAN_METHODS if setting == "default" else ())


@dataclass
class Run:
    """The outcome of one solver over ``N`` targets.

    ``seconds`` is ``(N,)`` per-solve wall times for :func:`run_each`, ``None`` for a batch;
    ``wall`` is the total wall time (s). ``traces`` holds the traces when asked for.
    """

    q: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    attempts: np.ndarray
    seconds: np.ndarray | None
    wall: float
    traces: list | None = None

    def __len__(self) -> int:
        return int(self.q.shape[0])


def run_each(
    chain: Chain,
    targets: np.ndarray,
    *,
    method: str,
    q0: np.ndarray | None = None,
    warm_start: bool = False,
    trace: bool = False,
    progress: Progress | None = None,
    warm_up: bool = True,
    **options,
) -> Run:
    """One timed :func:`dqfabrik.solve` per target.

    ``warm_start``: each solve starts from the previous solve's ``q`` (the first from ``q0``).
    Solve ``i`` gets ``seed=i`` (its restarts' seed).
    """
    n = len(targets)
    q = np.zeros((n, chain.dof))
    iterations = np.zeros(n, dtype=np.int64)
    converged = np.zeros(n, dtype=bool)
    attempts = np.zeros(n, dtype=np.int64)
    seconds = np.zeros(n)
    traces = [] if trace else None
    if warm_up and n:
        warmup()  # steady timings: the compiled path from the first solve (if it compiles)
        solve(chain, targets[0], method=method, q0=q0, **options)
    start_q = q0
    clock = time.perf_counter
    t_all = clock()
    for i in range(n):
        t = clock()
        res = solve(chain, targets[i], method=method, q0=start_q, trace=trace, seed=i, **options)
        seconds[i] = clock() - t
        q[i] = res.q
        iterations[i] = res.iterations
        converged[i] = res.converged
        attempts[i] = res.attempts
        if trace:
            traces.append(res.trace)
        if warm_start:
            start_q = res.q
        if progress is not None:
            progress.update()
    return Run(q, iterations, converged, attempts, seconds, clock() - t_all, traces)


def run_batch(chain: Chain, targets: np.ndarray, *, method: str, **options) -> Run:
    """One timed :func:`dqfabrik.solve_batch` over all targets."""
    warmup()
    t = time.perf_counter()
    res = solve_batch(chain, targets, method=method, **options)
    wall = time.perf_counter() - t
    return Run(res.q, res.iterations, res.converged, res.attempts, None, wall)


def summarize(run: Run, check: Check, timed: Run | None = None) -> dict:
    """The figures of one row: iterations, times, success (by the yourdfpy ``check``).

    ``run`` gives iterations and success; the times come from ``timed`` (a :func:`run_each`
    on some of the targets) or, if ``run`` itself has per-solve times, from ``run``. A batch
    ``run`` also gives ``batch_ms_per_target``.
    """
    it = run.iterations
    out = {
        "n_targets": len(run),
        "mean_iterations": round(float(it.mean()), 4),
        "median_iterations": float(np.median(it)),
        "max_iterations": int(it.max()),
        "success_rate": round(float(check.success.mean()), 6),
        "solver_converged_rate": round(float(run.converged.mean()), 6),
        "fk_disagreements": int(np.sum(check.success != run.converged)),
        "restarted_rate": round(float(np.mean(run.attempts > 1)), 6),
        "max_position_error_m": float(check.position_error.max()),
        "ms_per_solve": None,
        "median_ms_per_solve": None,
        "ms_per_iteration": None,
        "timed_solves": 0,
        "batch_ms_per_target": None,
    }
    if run.seconds is None:
        out["batch_ms_per_target"] = round(1e3 * run.wall / max(len(run), 1), 4)
    source = run if run.seconds is not None else timed
    if source is not None and source.seconds is not None and len(source):
        out["ms_per_solve"] = round(1e3 * float(source.seconds.mean()), 4)
        out["median_ms_per_solve"] = round(1e3 * float(np.median(source.seconds)), 4)
        total_it = int(source.iterations.sum())
        if total_it:
            out["ms_per_iteration"] = round(1e3 * float(source.seconds.sum()) / total_it, 4)
        out["timed_solves"] = len(source)
    return out
