"""The optional ``refine`` stage: damped least squares on the whole chain at once.

Not in the paper. FABRIK and CCD move one joint at a time, so near a solution they close the
error by a roughly constant factor per iteration, and with orientation the position and
orientation terms can hold each other in place. When the main method stalls, a few
Levenberg-Marquardt steps on the pose error (position, and orientation scaled by the frame
length) take every joint at once. Each step is one iteration in the counts and a ``refine``
row in the trace; ``refine=False`` switches it off for the paper-only method.

The step works on the same half-angle pairs as the main methods: a joint turns by ``dq`` as the
unit pair ``(1, dq/2) / |.|`` (a turn of ``2 atan(dq/2)``, equal to ``dq`` to third order), so
this stage needs no trigonometric function either.
"""

from __future__ import annotations

import numpy as np

from . import dq
from ._context import Context
from ._kernels import pose_errors

__all__ = ["ACCEPT_MARGIN", "MIN_DAMPING", "RESIDUAL_DAMPING", "dls_step"]

# The smallest damping (m): MIN_DAMPING, or RESIDUAL_DAMPING times the weighted pose error if
# larger. A step along a direction the arm can barely move in (a singular value under the
# damping) changes with rounding in the last bits of the Jacobian as residual / damping^2; with
# a smaller floor the numpy and compiled paths part ways in refine phases stuck far from the
# target (near-base targets), and the step there is mostly noise anyway. Near the target the
# floor is far below the link lengths, so away from singularities the step is Gauss-Newton's.
# (A damping that scales with the residual is a standard Levenberg-Marquardt choice.)
MIN_DAMPING = 1e-4
RESIDUAL_DAMPING = 0.1
ACCEPT_MARGIN = 1e-12


def _jacobian(ctx: Context, frames: np.ndarray) -> np.ndarray:
    """Geometric Jacobian ``(N, 6, dof)`` of the tip (linear; angular) in the base frame."""
    n = ctx.dof
    axes_w = ctx.chain.axes_in_base(frames)
    origins = dq.translation(frames[:, :n])
    tip = dq.translation(frames[:, n])
    lin = dq.cross(axes_w, tip[:, None, :] - origins)
    return np.concatenate([lin, axes_w], axis=-1).transpose(0, 2, 1)


def _pose_residual(ctx: Context, frames: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``(N, 6)``: position error and the rotation vector (approx.) taking tip to target."""
    tip = frames[:, ctx.dof]
    dp = dq.translation(target) - dq.translation(tip)
    rel = dq.qmul(target[:, :4], dq.qconj(tip[:, :4]))  # base-frame rotation tip -> target
    rel = np.where(rel[:, :1] < 0, -rel, rel)
    return np.concatenate([dp, 2.0 * rel[:, 1:]], axis=-1)


def _damped_step(jac: np.ndarray, res: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """``J^T (J J^T + lam^2 I)^-1 res`` per row, as the least-squares solution of
    ``[J; lam I] x = [res; 0]`` by QR (the normal matrix would square the condition number,
    and with it the effect of rounding near singular configurations)."""
    n_rows, rows, dof = jac.shape
    aug = np.concatenate([jac, lam[:, None, None] * np.eye(dof)], axis=1)
    rhs = np.concatenate([res, np.zeros((n_rows, dof))], axis=1)
    q, r = np.linalg.qr(aug)
    qtb = np.matmul(q.transpose(0, 2, 1), rhs[..., None])
    return np.linalg.solve(r, qtb)[..., 0]


def dls_step(
    ctx: Context, z: np.ndarray, target: np.ndarray, lam: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One Levenberg-Marquardt trial per row, with damping ``lam (N,)`` (m).

    Returns the new ``z``, its frames and the new damping: a step that lowers the weighted
    squared pose error is taken and the damping relaxed; otherwise the row keeps its ``z`` and
    the damping grows.
    """
    frames = ctx.frames(z)
    cost = weighted_cost(ctx, frames, target)
    jac = _jacobian(ctx, frames)
    res = _pose_residual(ctx, frames, target)
    rows = 6 if ctx.orientation else 3
    weight = np.array([1.0, 1.0, 1.0, ctx.scale, ctx.scale, ctx.scale])[:rows]
    jac = jac[:, :rows] * weight[None, :, None]
    res = res[:, :rows] * weight
    step = _damped_step(jac, res, lam)
    # A joint on a limit that the step pushes outward cannot follow: solve again without it,
    # so the other joints do not count on its motion.
    blocked = ctx.limits.side(z) * step > 0
    if np.any(blocked):
        step = _damped_step(jac * ~blocked[:, None, :], res, lam) * ~blocked
    step = np.clip(step, -0.5, 0.5)
    inc = 1.0 + 0.5j * step
    trial = ctx.limits.clamp(z * (inc / np.abs(inc)))
    trial_frames = ctx.frames(trial)
    trial_cost = weighted_cost(ctx, trial_frames, target)
    # A step must lower the cost by more than rounding can (ACCEPT_MARGIN, relative): at a
    # stationary point a trial that changes nothing but the last bits is refused, the same way
    # on the numpy and the compiled path.
    better = trial_cost < cost * (1.0 - ACCEPT_MARGIN)
    z_out = np.where(better[:, None], trial, z)
    frames_out = np.where(better[:, None, None], trial_frames, frames)
    lam_out = np.where(better, lam * 0.3, lam * 4.0)
    floor = np.maximum(MIN_DAMPING, RESIDUAL_DAMPING * np.sqrt(cost))
    return z_out, frames_out, np.clip(lam_out, floor, 1e3)


def weighted_cost(ctx: Context, frames: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``|dp|^2 + (scale * 2 sin(angle/2))^2`` per row (orientation term only if controlled)."""
    pos, half_sin = pose_errors(frames[:, ctx.dof], target)
    cost = pos**2
    if ctx.orientation:
        cost = cost + (2.0 * ctx.scale * half_sin) ** 2
    return cost
