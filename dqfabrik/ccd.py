"""Dual Quaternion cyclic coordinate descent, the baseline the paper compares against.

One iteration is one sweep from the last joint to the first. Each joint turns about its own
axis by the angle that best aligns the end effector with the target: its position, and with
orientation control its frame's three axis points as well (the same least-squares aim as
FABRIK's, :func:`~dqfabrik._kernels.aim`, so that the comparison is between the two
strategies and not between two kernels). Each turn is clamped to the joint's limits. This is
the optimal-angle CCD of Wang and Chen (1991) written with dual quaternions; it uses no
trigonometric function inside the iteration either.
"""

from __future__ import annotations

import numpy as np

from . import dq
from ._context import Context, Recorder
from ._kernels import aim, frame_points, rotate_about_frame, zconj, zmul

__all__ = ["ccd_iteration"]


def ccd_iteration(
    ctx: Context,
    z: np.ndarray,
    target: np.ndarray,
    record: Recorder | None = None,
) -> np.ndarray:
    """One CCD sweep for every row; updates ``z (N, dof, 2)`` in place, returns the frames."""
    axes = ctx.chain.axes
    n = ctx.dof
    frames = ctx.frames(z)
    if ctx.orientation:
        want = frame_points(target, ctx.scale)
    else:
        want = dq.translation(target)[:, None, :]
    for j in reversed(range(n)):
        frame_j = frames[:, j]
        axis_w = dq.qrotate(frame_j[:, :4], axes[j])
        origin = dq.translation(frame_j)
        if ctx.orientation:
            have = frame_points(frames[:, n], ctx.scale)
        else:
            have = dq.translation(frames[:, n])[:, None, :]
        rho = aim(origin, axis_w, have, want, 1.0)
        new = ctx.limits.clamp(zmul(z[:, j], rho), j)
        delta = zmul(new, zconj(z[:, j]))
        z[:, j] = new
        move_j = rotate_about_frame(frame_j, axes[j], delta)
        frames[:, j:] = dq.mul(move_j[:, None, :], frames[:, j:])
    if record is not None:
        record("sweep", frames, z)
    return frames
