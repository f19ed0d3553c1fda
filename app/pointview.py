"""Point FABRIK beside DQ FABRIK: what the lesson draws and says of it. No viser import.

Aristidou and Lasenby's original FABRIK moves the joint positions as points and ignores the
joints' axes; the paper's dual-quaternion form exists because "the algorithm alone is not
suitable for an industrial robot". The lesson runs both from the same start pose and target,
steps them together by iteration, and says per joint how far the point chain on screen is
from what the real joint can do (:func:`dqfabrik.points.joint_mismatch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import dqfabrik
from dqfabrik.points import JointMismatch, PointResult, joint_mismatch

from .traceview import MOVED_MIN, beside

__all__ = ["POINT_COLOR", "PointsShown", "points_shown", "points_text", "solve_points"]

POINT_COLOR = (20, 20, 20)
"""RGB of the point chain in the scene and of its name in the panel."""


@dataclass(frozen=True)
class PointsShown:
    """Point FABRIK at one step of the lesson (base frame, metres, radians).

    Attributes:
        points: ``(dof + 1, 3)`` its joint points and tip after ``iteration`` iterations.
        iteration, iterations: the iteration shown and the run's last.
        converged: the run met the target. error: the shown points' tip to the target (m).
        tol: the tolerance the run was held to (m): the error is shown with the decimals
            that tell it from it (:func:`app.traceview.beside`).
        mismatch: per joint, the shown points against the real joints from the start pose.
        joint_names: the chain's joints, base first.
    """

    points: np.ndarray
    iteration: int
    iterations: int
    converged: bool
    error: float
    mismatch: JointMismatch
    joint_names: tuple[str, ...]
    tol: float = 0.0


def solve_points(chain: dqfabrik.Chain, target: np.ndarray, q0: np.ndarray, tol: float,
                 max_iter: int) -> PointResult:  # fmt: skip
    """Point FABRIK from the joint positions of ``q0`` (rad) to ``target``'s position (a
    ``(4, 4)`` pose, base frame), traced, with the lesson's tolerance (m) and budget."""
    return dqfabrik.point_fabrik(
        chain, target, q0=q0, tol=float(tol), max_iter=int(max_iter), trace=True
    )


def points_shown(
    chain: dqfabrik.Chain,
    result: PointResult,
    q0: np.ndarray,
    target: np.ndarray,
    iteration: int,
    tol: float = 0.0,
) -> PointsShown:
    """Point FABRIK's state after ``iteration`` iterations (clamped to its run) and how far it
    is from the arm that starts at ``q0``; ``tol`` (m): the tolerance it was held to."""
    k = int(min(max(int(iteration), 0), result.iterations))
    pts = np.asarray(result.trace[k], dtype=float)
    err = float(np.linalg.norm(pts[-1] - np.asarray(target, dtype=float)[:3, 3]))
    return PointsShown(
        points=pts,
        iteration=k,
        iterations=result.iterations,
        converged=result.converged,
        error=err,
        mismatch=joint_mismatch(chain, q0, pts),
        joint_names=tuple(chain.joint_names),
        tol=float(tol),
    )


def _its(n: int) -> str:
    return f"{n} iteration" + ("" if n == 1 else "s")


def _deg(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{math.degrees(x):.1f}"


def points_text(shown: PointsShown, dq_iterations: int | None) -> tuple[str, list[list[str]]]:
    """The panel's paragraph (markdown, ``**bold**`` only) and table rows (joint, link turn,
    its axis off the joint's, beyond the limit; degrees) for ``shown``. ``dq_iterations``:
    DQ FABRIK's iterations on the same target (None if it did not converge)."""
    m = shown.mismatch
    # A link that turns less than MOVED_MIN is not asked to turn: its axis would be noise.
    asked = np.isfinite(m.axis_angle) & (m.turn >= MOVED_MIN)
    axis = np.where(asked, m.axis_angle, np.nan)
    head = (
        f"**Point FABRIK** (joint positions moved as points, link lengths kept, no joint axes "
        f"or limits), after iteration {shown.iteration}/{shown.iterations}: its tip is "
        f"{beside(shown.error * 1e3, shown.tol * 1e3, 1)} mm from the target."
    )
    if shown.iteration == shown.iterations:
        if shown.converged:
            head += f" It met the target in {_its(shown.iterations)}"
            head += (
                f"; DQ FABRIK, turning each joint about its axis, in {_its(dq_iterations)}."
                if dq_iterations is not None
                else "; DQ FABRIK did not meet it from the same start."
            )
        else:
            head += f" It did not meet the target in {_its(shown.iterations)}."
    if not asked.any():
        body = " Its points are the arm's own: nothing is asked of the joints yet."
    else:
        worst = int(np.nanargmax(axis))
        if axis[worst] < MOVED_MIN:
            body = (
                " Every link's turn from the start pose to these points is about its own "
                "joint's axis: the real joints can make them."
            )
        else:
            body = (
                " To carry the arm from the start pose to these points, base first, each "
                "joint would have to turn its link about an axis off its own by the angle in "
                f"the table: the most is {shown.joint_names[worst]}, "
                f"{math.degrees(axis[worst]):.1f}°."
            )
        over = np.flatnonzero(m.over_limit > 1e-9)
        if over.size:
            body += (
                " The part of the turn its axis allows would take "
                + ", ".join(
                    f"{shown.joint_names[j]} {math.degrees(m.over_limit[j]):.1f}°" for j in over
                )
                + " past its limit."
            )
        body += (
            f" Fitting the arm to these points joint by joint from the base, each joint turned "
            f"about its own axis toward its link's point, leaves the arm's tip "
            f"{m.tip_gap * 1e3:.1f} mm from point FABRIK's tip."
        )
    rows = [
        [name, _deg(m.turn[j]), _deg(axis[j]), _deg(m.over_limit[j])]
        for j, name in enumerate(shown.joint_names)
    ]
    return head + body, rows
