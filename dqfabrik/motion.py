"""How much an arm moves on its way to a solution: motion figures of one solve, from its trace.

The paper says DQ FABRIK "provided smooth poses in each iteration and does not cause any
excessive movement" while DQ CCD "tend[s] to produce an excessive movement at the beginning"
(its Figure 5), without a number. The figures here make that measurable. They follow the
configurations at the end of each iteration (what Figure 5 draws), in the attempt that holds
the answer, from that attempt's start to the answer's iteration:

* joint travel per iteration: ``sum_j |q_j(i) - q_j(i - 1)|`` (rad), and its total;
* the largest single-iteration change of any joint (rad), and which joint;
* the direct joint distance ``sum_j |q_j(end) - q_j(start)|`` (rad): the travel needed to go
  straight in joint space; total travel over it is the excess (1 = no detour);
* the tip's path length over the iterations (m) against the straight line from the start tip
  to the target: their ratio is 1 for a tip that heads straight for the target.

Choices where the claim leaves gaps: a restart jumps to a random configuration, which no arm
would execute, so only the answer's attempt counts (the share of restarted solves is reported
beside); a continuous joint (no limits) counts its change the short way round, a limited one
(even with a range over a full turn, as UR-style +-2 pi joints) the change of its angle.
Plain numpy functions over :class:`~dqfabrik.result.Trace` (``trace=True`` or ``"joint"``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import dq
from .chain import Chain
from .errors import DQFabrikError
from .result import Trace

__all__ = ["Motion", "iteration_configurations", "motion", "summarize_motions"]


@dataclass(frozen=True)
class Motion:
    """Motion figures of one solve (``K`` iterations in the answer's attempt).

    Attributes:
        q: ``(K + 1, dof)`` configuration at the attempt's start and after each iteration (rad).
        tip: ``(K + 1, 3)`` tip positions of those configurations (m, base frame).
        iteration: ``(K + 1,)`` the trace's iteration numbers of those rows.
        travel: ``(K,)`` joint travel of each iteration, ``sum_j |dq_j|`` (rad).
        step: ``(K, dof)`` each joint's change in each iteration (rad, signed).
        max_step: the largest ``|dq_j|`` of any joint in any iteration (rad); 0 if ``K = 0``.
        max_step_joint: the joint of ``max_step`` (-1 if ``K = 0``).
        direct: ``sum_j |q_j(end) - q_j(start)|`` (rad).
        tip_path: the tip's path length over the iterations (m).
        straight: the distance from the start tip to the target (m).
        restarted: whether the answer's attempt is a restart (not the start from ``q0``).
    """

    q: np.ndarray
    tip: np.ndarray
    iteration: np.ndarray
    travel: np.ndarray
    step: np.ndarray
    max_step: float
    max_step_joint: int
    direct: float
    tip_path: float
    straight: float
    restarted: bool

    @property
    def iterations(self) -> int:
        return int(self.travel.shape[0])

    @property
    def total_travel(self) -> float:
        """Joint travel over all iterations (rad)."""
        return float(self.travel.sum())

    @property
    def travel_ratio(self) -> float:
        """Total travel over the direct joint distance (NaN when that is 0)."""
        return self.total_travel / self.direct if self.direct > 1e-12 else float("nan")

    @property
    def tip_path_ratio(self) -> float:
        """Tip path over the straight line to the target (NaN when the start is on it)."""
        return self.tip_path / self.straight if self.straight > 1e-12 else float("nan")


def iteration_configurations(trace: Trace) -> np.ndarray:
    """Row indices of the configurations Figure 5 draws: the answer's attempt's first row and
    the last configuration row of each of its iterations, up to the answer row.

    A FABRIK forward stage is no configuration (its base has moved); every iteration ends in
    one (a backward, orientation, sweep or refine row).
    """
    answer = int(trace.answer)
    attempt = trace.attempt[answer]
    rows = np.flatnonzero(trace.attempt[: answer + 1] == attempt)
    config = ~np.isnan(trace.q[rows]).any(axis=1)
    rows = rows[config]
    first = rows[:1]
    rest = rows[1:]
    it = trace.iteration[rest]
    # the last row of each iteration (rows are in order)
    last = np.append(it[1:] != it[:-1], True) if rest.size else np.zeros(0, dtype=bool)
    return np.concatenate([first, rest[last]])


def motion(chain: Chain, trace: Trace, target: np.ndarray) -> Motion:
    """The :class:`Motion` of a solve of ``chain`` toward ``target`` (``(3,)``, ``(8,)`` or
    ``(4, 4)`` in the base frame) from its ``trace``."""
    if not isinstance(trace, Trace):
        raise DQFabrikError(f"trace must be a dqfabrik.Trace, got {type(trace).__name__}")
    if trace.q.shape[1:] != (chain.dof,):
        raise DQFabrikError(
            f"trace has {trace.q.shape[1]} joints, chain has {chain.dof}; pass the solve's chain"
        )
    goal = _target_position(target)
    rows = iteration_configurations(trace)
    q = trace.q[rows]
    tip = dq.translation(trace.frames[rows, -1])
    full_turn = ~(np.isfinite(chain.lower) & np.isfinite(chain.upper))  # continuous joints
    step = np.diff(q, axis=0)
    step = np.where(full_turn, (step + np.pi) % (2 * np.pi) - np.pi, step)
    mag = np.abs(step)
    travel = mag.sum(axis=1)
    if mag.size:
        k = int(np.argmax(mag))
        max_step, max_joint = float(mag.flat[k]), k % chain.dof
    else:
        max_step, max_joint = 0.0, -1
    direct_step = q[-1] - q[0]
    direct_step = np.where(full_turn, (direct_step + np.pi) % (2 * np.pi) - np.pi, direct_step)
    return Motion(
        q=q,
        tip=tip,
        iteration=trace.iteration[rows],
        travel=travel,
        step=step,
        max_step=max_step,
        max_step_joint=max_joint,
        direct=float(np.abs(direct_step).sum()),
        tip_path=float(np.linalg.norm(np.diff(tip, axis=0), axis=1).sum()),
        straight=float(np.linalg.norm(goal - tip[0])),
        restarted=bool(trace.attempt[rows[0]] > 0),
    )


def _target_position(target: np.ndarray) -> np.ndarray:
    arr = np.asarray(target, dtype=float)
    if arr.shape == (3,):
        return arr
    if arr.shape == (8,):
        return dq.translation(arr)
    if arr.shape == (4, 4):
        return arr[:3, 3]
    raise DQFabrikError(f"target must have shape (3,), (8,) or (4, 4), got shape {arr.shape}")


def summarize_motions(motions: Sequence[Motion], profile: int = 10) -> dict:
    """JSON-ready means and medians over solves, and the mean travel of iterations
    ``1..profile`` (over the solves that have that iteration).

    Solves with no iteration (started on the target) are left out of every figure; ratios
    leave out the solves whose denominator is 0.
    """
    moving = [m for m in motions if m.iterations > 0]
    if not moving:
        return {"solves": len(motions), "moving_solves": 0}
    total = np.array([m.total_travel for m in moving])
    per_it = np.array([m.total_travel / m.iterations for m in moving])
    first = np.array([m.travel[0] for m in moving])
    biggest = np.array([m.max_step for m in moving])
    travel_ratio = np.array([m.travel_ratio for m in moving])
    tip_ratio = np.array([m.tip_path_ratio for m in moving])
    first_share = first / np.maximum(total, 1e-12)
    prof_mean, prof_n = [], []
    for i in range(profile):
        vals = [m.travel[i] for m in moving if m.iterations > i]
        prof_mean.append(round(float(np.mean(vals)), 5) if vals else None)
        prof_n.append(len(vals))

    def stats(x: np.ndarray, digits: int = 4) -> dict:
        x = x[np.isfinite(x)]
        if not x.size:
            return {"mean": None, "median": None, "p90": None}
        return {
            "mean": round(float(x.mean()), digits),
            "median": round(float(np.median(x)), digits),
            "p90": round(float(np.percentile(x, 90)), digits),
        }

    return {
        "solves": len(motions),
        "moving_solves": len(moving),
        "restarted_rate": round(float(np.mean([m.restarted for m in moving])), 4),
        "mean_iterations": round(float(np.mean([m.iterations for m in moving])), 3),
        "total_travel_rad": stats(total),
        "travel_per_iteration_rad": stats(per_it),
        "first_iteration_travel_rad": stats(first),
        "first_iteration_share": stats(first_share),
        "max_step_rad": stats(biggest),
        "travel_over_direct": stats(travel_ratio),
        "tip_path_over_straight": stats(tip_ratio),
        "profile_mean_travel_rad": prof_mean,
        "profile_solves": prof_n,
    }
