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
from ._kernels import aim, frame_points, turn_matrix, turn_points
from ._trace import aim_pair

__all__ = ["ccd_iteration"]


def ccd_iteration(
    ctx: Context,
    z: np.ndarray,
    target: np.ndarray,
    record: Recorder | None = None,
) -> np.ndarray:
    """One CCD sweep for every row; updates ``z (N, dof)`` in place, returns the frames.

    ``record`` (single solves only) gets the sweep's row, or with ``record.joints`` a row per
    joint's turn.
    """
    n = ctx.dof
    frames = ctx.frames(z)
    origins = dq.translation(frames[:, :n])
    axes = ctx.chain.axes_in_base(frames)  # a sweep from the tip never moves joints above j
    if ctx.orientation:
        have, want = frame_points(frames[:, n], ctx.scale), frame_points(target, ctx.scale)
    else:
        have = dq.translation(frames[:, n])[:, None, :]
        want = dq.translation(target)[:, None, :]
    by_joint = record is not None and record.joints
    for j in reversed(range(n)):
        rho = aim(origins[:, j], axes[:, j], have, want)
        new = ctx.limits.clamp(z[:, j] * rho, j)
        turn = new * np.conj(z[:, j])
        if by_joint:
            pair = aim_pair(origins[:, j], axes[:, j], have, want)  # the tip first
        z[:, j] = new
        have = turn_points(origins[:, j], turn_matrix(axes[:, j], turn), have)
        if by_joint:
            record.joint("sweep", ctx.frames(z), z, joint=j, turn=turn, aim=pair)
    frames = ctx.frames(z)
    if record is not None:
        record("sweep", frames, z)
    return frames
