"""Dual Quaternion cyclic coordinate descent, the baseline the paper compares against.

One iteration is one sweep from the last joint to the first. Each joint turns about its own
axis by the angle that best aligns the end effector with the target: its position, and with
orientation control its frame's three axis points as well (the same least-squares aim as
FABRIK's, :func:`~dqfabrik._kernels.aim`, so that the comparison is between the two
strategies and not between two kernels). Each turn is clamped to the joint's limits. This is
the optimal-angle CCD of Wang and Chen (1991) written with dual quaternions; it uses no
trigonometric function inside the iteration either.

The paper does not say how its DQ CCD sweeps or aims, so two variants a reader would try are
options (numpy only; the defaults are the above):

* ``ccd_order="base-first"``: the sweep runs from the first joint to the last. A turn then
  moves the joints still to come, so their origins and axes are turned with the tip.
* ``ccd_aim="classic"``: textbook CCD: each joint turns the joint-to-tip line onto the
  joint-to-target line in its plane (eq. 5, 19, 24 with the one point). Without orientation
  control this *is* the least-squares aim (one point), so it changes nothing there. With
  orientation control the tip has no single line to aim: the position joints aim the tip
  point only, and the wrist joints (the ones Algorithm 2 turns) aim the tip frame's axes at
  the target frame's, as Algorithm 2 does.
"""

from __future__ import annotations

import numpy as np

from . import dq
from ._context import Context, Recorder
from ._kernels import aim, frame_points, turn_matrix, turn_points, turn_vectors
from ._trace import aim_pair

__all__ = ["CCD_AIMS", "CCD_ORDERS", "ccd_iteration"]

CCD_ORDERS = ("tip-first", "base-first")
CCD_AIMS = ("least-squares", "classic")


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
    base_first = ctx.ccd_order == "base-first"
    classic = ctx.ccd_aim == "classic" and ctx.orientation
    zero = np.zeros((len(z), 3))
    for j in range(n) if base_first else reversed(range(n)):
        if classic and j in ctx.wrist:  # the tip frame's axes, from the tip (Algorithm 2)
            rho = aim(zero, axes[:, j], have[:, 1:] - have[:, :1], want[:, 1:] - want[:, :1])
        elif classic:  # the joint-to-tip line only
            rho = aim(origins[:, j], axes[:, j], have[:, :1], want[:, :1])
        else:
            rho = aim(origins[:, j], axes[:, j], have, want)
        new = ctx.limits.clamp(z[:, j] * rho, j)
        turn = new * np.conj(z[:, j])
        if by_joint:
            pair = aim_pair(origins[:, j], axes[:, j], have, want)  # the tip first
        z[:, j] = new
        rot = turn_matrix(axes[:, j], turn)
        have = turn_points(origins[:, j], rot, have)
        if base_first:  # the joints still to come ride along
            origins[:, j + 1 :] = turn_points(origins[:, j], rot, origins[:, j + 1 :])
            axes[:, j + 1 :] = turn_vectors(rot, axes[:, j + 1 :])
        if by_joint:
            record.joint("sweep", ctx.frames(z), z, joint=j, turn=turn, aim=pair)
    frames = ctx.frames(z)
    if record is not None:
        record("sweep", frames, z)
    return frames
