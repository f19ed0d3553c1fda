"""Original (point) FABRIK on a chain's joint positions, and how far its answer is from
anything the real joints can do: the lesson's "why the paper needed dual quaternions".

Aristidou and Lasenby's FABRIK moves joint positions as points on lines, keeping the link
lengths, and ignores the joints' axes; "the algorithm alone is not suitable for an industrial
robot" (the paper). :func:`point_fabrik` runs it (the kernel's
:func:`dqfabrik.kernel.point_fabrik.point_fabrik`); :func:`joint_mismatch` says, per joint,
the turn the point chain asks of it against the turn the joint can make.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import dq, kernel
from .chain import Chain
from .errors import DQFabrikError

__all__ = ["JointMismatch", "PointResult", "joint_mismatch", "point_fabrik"]

ALONG_AXIS = 0.1
"""A link whose direction is within asin(0.1) (5.7 degrees) of its joint's axis lies along it:
its own turn says nothing of the joint's (see :func:`joint_mismatch`)."""


@dataclass(frozen=True)
class PointResult:
    """Point FABRIK's answer (base frame, metres).

    Attributes:
        points: ``(dof + 1, 3)`` the joint origins and the tip at the end.
        lengths: ``(dof,)`` the link lengths it kept (between consecutive joint origins and
            from the last joint to the tip).
        iterations: forward + backward passes made.
        converged: the tip within ``tol`` of the target.
        position_error: tip to target (m).
        trace: ``(iterations + 1, dof + 1, 3)`` the points at the start and after each
            iteration, or None.
    """

    points: np.ndarray
    lengths: np.ndarray
    iterations: int
    converged: bool
    position_error: float
    trace: np.ndarray | None


def point_fabrik(
    chain: Chain,
    target: np.ndarray,
    *,
    q0: np.ndarray | None = None,
    tol: float = 1e-3,
    max_iter: int = 300,
    trace: bool = True,
) -> PointResult:
    """Original FABRIK from the joint positions of ``q0`` (rad; default the chain's default
    start) toward ``target``: a ``(3,)`` position or the origin of a ``(4, 4)`` pose."""
    t = np.asarray(target, dtype=float)
    if t.shape == (4, 4):
        t = t[:3, 3]
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise DQFabrikError(f"target must be a finite (3,) position or (4, 4) pose, got {t.shape}")
    q = chain.default_q() if q0 is None else chain.check_q(q0, "q0")
    if q.shape != (chain.dof,):
        raise DQFabrikError(f"q0 must have shape ({chain.dof},), got shape {q.shape}")
    if not (isinstance(max_iter, int) and max_iter >= 0) or not (tol > 0):
        raise DQFabrikError("tol must be > 0 and max_iter an integer >= 0")
    pts = np.ascontiguousarray(dq.translation(chain.frames(q)))
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    rows = max_iter + 1 if trace else 0
    tr = np.zeros((rows, chain.dof + 1, 3))
    t0, t1, t2 = (float(x) for x in t)
    iters, _ = kernel.call(
        "point_fabrik", pts, lengths, t0, t1, t2, float(tol), int(max_iter), tr,
        np.empty((chain.dof, 3)),
    )  # fmt: skip
    err = float(np.linalg.norm(pts[-1] - t))
    return PointResult(
        points=pts,
        lengths=lengths,
        iterations=int(iters),
        converged=err <= tol,
        position_error=err,
        trace=tr[: int(iters) + 1].copy() if trace else None,
    )


@dataclass(frozen=True)
class JointMismatch:
    """Per joint, what the point chain asks of it and what it can do (base frame, rad).

    The joints are fitted to the point chain from the base up: joint ``j`` is compared after
    joints ``0 .. j - 1`` have made the part of their turns their axes allow (``fitted_q``),
    so a turn a parent joint already made is not asked of its children again.

    Attributes:
        axis_angle: ``(dof,)`` the angle between the axis of the turn that would carry the
            joint's link (its origin to the next point) from where the fitted arm has it to
            where the point chain puts it, and the joint's own axis: 0 when the joint could
            make that turn by itself; NaN where the link has no length or need not turn.
        turn: ``(dof,)`` that turn's angle (0 where the link already points the right way).
        reachable_turn: ``(dof,)`` the part the joint can make: the turn about its own axis
            between the link's two directions projected on the joint's plane; for a link along
            the axis (:data:`ALONG_AXIS`), the turn that brings the rest of the arm nearest
            the point chain.
        needed_q: ``(dof,)`` the joint angle that turn asks for.
        over_limit: ``(dof,)`` how far ``needed_q`` lies outside the joint's limits (0 inside).
        fitted_q: ``(dof,)`` every joint at its ``needed_q`` (the limits not applied).
        tip_gap: how far the fitted arm's tip is from the point chain's (m): what remains of
            the point chain's answer that no turn of the real joints, made base first, gives.
    """

    axis_angle: np.ndarray
    turn: np.ndarray
    reachable_turn: np.ndarray
    needed_q: np.ndarray
    over_limit: np.ndarray
    fitted_q: np.ndarray
    tip_gap: float


def joint_mismatch(chain: Chain, q: np.ndarray, points: np.ndarray) -> JointMismatch:
    """How far the point chain ``points (dof + 1, 3)`` (base frame, m) is from what the arm,
    starting at ``q (dof,)`` (rad), can do: joint by joint from the base, the turn each link
    needs against its joint's axis, and the limit the joint would break."""
    q = chain.check_q(q, "q")
    points = np.asarray(points, dtype=float)
    n = chain.dof
    if points.shape != (n + 1, 3) or not np.all(np.isfinite(points)):
        raise DQFabrikError(f"points must be finite with shape ({n + 1}, 3), got {points.shape}")
    out = {k: np.full(n, np.nan) for k in ("axis_angle", "reachable_turn")}
    turn = np.zeros(n)
    needed = q.copy()
    over = np.zeros(n)
    fitted = q.copy()
    for j in range(n):
        frames = chain.frames(fitted)  # the arm after the joints before j made their turns
        origins = dq.translation(frames)
        a = chain.axes_in_base(frames)[j]
        u = origins[j + 1] - origins[j]
        v = points[j + 1] - points[j]
        nu, nv = np.linalg.norm(u), np.linalg.norm(v)
        if nu > 1e-9 and nv > 1e-9:  # a link of no length (a spherical wrist's) has no turn
            u, v = u / nu, v / nv
            w = np.cross(u, v)
            sin, cos = np.linalg.norm(w), float(u @ v)
            turn[j] = np.arctan2(sin, cos)
            if sin > 1e-9:
                out["axis_angle"][j] = np.arccos(min(1.0, abs(float(w @ a)) / sin))
            # The part the joint can make: the turn about its own axis between the link's
            # two directions projected on the joint's plane. A link that lies (nearly) along
            # the axis, as a base joint's often does, gives that projection no direction to
            # trust; its joint is fitted instead by the turn that brings all the arm's points
            # beyond it nearest the point chain's (least squares, each relative to its own
            # joint point: t = atan2(sum a.(p x c), sum p.c) over the projections).
            pu, pv = u - (u @ a) * a, v - (v @ a) * a
            if np.linalg.norm(pu) > ALONG_AXIS and np.linalg.norm(pv) > ALONG_AXIS:
                step = math.atan2(float(np.cross(pu, pv) @ a), float(pu @ pv))
            else:
                p = origins[j + 1 :] - origins[j]
                c = points[j + 1 :] - points[j]
                p, c = p - np.outer(p @ a, a), c - np.outer(c @ a, a)
                y, x = float(np.sum(np.cross(p, c) @ a)), float(np.sum(p * c))
                step = math.atan2(y, x) if math.hypot(x, y) > 1e-12 else math.nan
            if math.isfinite(step):
                out["reachable_turn"][j] = step
                needed[j] = fitted[j] + step
                fitted[j] = needed[j]
        over[j] = max(chain.lower[j] - needed[j], needed[j] - chain.upper[j], 0.0)
    gap = float(np.linalg.norm(dq.translation(chain.frames(fitted)[-1]) - points[-1]))
    return JointMismatch(
        axis_angle=out["axis_angle"], turn=turn, reachable_turn=out["reachable_turn"],
        needed_q=needed, over_limit=over, fitted_q=fitted, tip_gap=gap,
    )  # fmt: skip
