"""Dual Quaternion FABRIK (the paper's Algorithm 1 and 2), batch-first.

One iteration on ``N`` targets at once:

* **Pre-iteration** (eq. 17-19): the joint frames come from the joint rotations by the DQ
  forward kinematics; each joint's line vectors are read from DQ translations (eq. 18) and
  projected on the joint's plane (eq. 19) inside :func:`~dqfabrik._kernels.aim`.
* **Forward reaching** (eq. 20-27): the end effector is put on the target (eq. 21) and the
  chain hangs from it. From the last joint to the first, each joint turns about its own axis so
  that the part of the chain above it (joint origins and the base frame) lies as close as it can
  to where it was; the base leaves its place. The joint's new relative rotation is checked
  against its limits (eq. 32-33: here the joint's own angle is clamped, see ``Limits``).
* **Backward reaching** (eq. 28-31): the base goes back to its place (eq. 28) with the joint
  rotations of the forward stage; from the first joint to the last, each joint turns about its
  own axis so that the part below it (joint origins and the tip) lies as close as it can to
  where the forward stage put it, within its limits (stage 2 limits).
* **Orientation** (Algorithm 2, eq. 34-38): the wrist joints turn in turn so that the end
  effector's frame points the target's way (swing), and about their own axes (twist).

Closing the paper's gaps:

* Eq. (22)-(24) aim each joint at the next joint only. On real arms the next joint's origin is
  often on the current axis (a shoulder) or off to the side (an offset), and aiming it tells the
  joint nothing or the wrong thing. Each joint here aligns *all* the points it moves (joint
  origins and the tip, or the base frame) with where they should go, the rotation about its
  axis that does this best in least squares (:func:`~dqfabrik._kernels.aim`); with one point
  it is eq. (24) exactly.
* Eq. (24) is normalised, and zero-length and antiparallel line vectors are handled there.
* Eq. (21) for position-only targets translates the chain; for full-pose targets it moves the
  whole end-effector frame onto the target.
* Beyond the paper, optional (``fold_orientation=True``, the default): the target's whole frame
  is carried through both stages (the paper's future work, "combine [orientation] in the main
  position algorithm"): the backward stage aligns the tip's frame points too, and no separate
  orientation stage runs. With ``fold_orientation=False`` the paper's method runs as written:
  position passes over the position joints, grouped by direction of rotation (steps 1-8), then
  Algorithm 2 on the wrist.
"""

from __future__ import annotations

import numpy as np

from . import dq
from ._context import Context, Recorder, axis_groups, wrist_joints
from ._kernels import aim, frame_points, rotate_about_frame, zconj, zmul

__all__ = ["fabrik_iteration"]


def _forward(
    ctx: Context,
    z: np.ndarray,
    frames: np.ndarray,
    target: np.ndarray,
    joints: list[int],
    full_pose: bool,
) -> np.ndarray:
    """Stage 1 over ``joints`` (descending); updates ``z`` in place, returns the hanging frames."""
    axes = ctx.chain.axes
    n = ctx.dof
    old = dq.translation(frames[:, :n])
    base_pts = ctx.base_points()
    # Eq. (20)-(21): remember the base b; put the end effector on the target.
    if full_pose:
        move = dq.mul(target, dq.conj(frames[:, n]))
    else:
        move = dq.from_translation(dq.translation(target) - dq.translation(frames[:, n]))
    hang = dq.mul(move[:, None, :], frames)
    base = move
    for j in sorted(joints, reverse=True):
        frame_j = hang[:, j]
        axis_w = dq.qrotate(frame_j[:, :4], axes[j])
        origin = dq.translation(frame_j)
        # Points above joint j: joint origins 0..j-1 and the base frame's points.
        src = np.concatenate(
            [dq.translation(hang[:, :j]), dq.transform_point(base[:, None, :], base_pts)], axis=1
        )
        dst = np.concatenate([old[:, :j], np.broadcast_to(base_pts, (len(z), 4, 3))], axis=1)
        rho = aim(origin, axis_w, src, dst, 1.0)
        # Turning the upper part by rho about the axis is turning joint j by rho^-1.
        new = ctx.limits.clamp(zmul(z[:, j], zconj(rho)), j)
        delta = zmul(new, zconj(z[:, j]))
        z[:, j] = new
        move_j = rotate_about_frame(frame_j, axes[j], zconj(delta))
        hang[:, :j] = dq.mul(move_j[:, None, :], hang[:, :j])
        base = dq.mul(move_j, base)
    return hang


def _backward(
    ctx: Context, z: np.ndarray, goal: np.ndarray, joints: list[int], full_pose: bool
) -> np.ndarray:
    """Stage 2 over ``joints`` (ascending) toward the forward stage's frames ``goal``."""
    axes = ctx.chain.axes
    n = ctx.dof
    frames = ctx.frames(z)  # eq. (28): the base back at b, with the forward stage's rotations
    goal_pts = dq.translation(goal)
    if full_pose:
        goal_pts = np.concatenate([goal_pts, frame_points(goal[:, n], ctx.scale)[:, 1:]], axis=1)
    for j in sorted(joints):
        frame_j = frames[:, j]
        axis_w = dq.qrotate(frame_j[:, :4], axes[j])
        origin = dq.translation(frame_j)
        src = dq.translation(frames[:, j + 1 :])
        if full_pose:
            src = np.concatenate([src, frame_points(frames[:, n], ctx.scale)[:, 1:]], axis=1)
        rho = aim(origin, axis_w, src, goal_pts[:, j + 1 :], 1.0)
        new = ctx.limits.clamp(zmul(z[:, j], rho), j)  # eq. (29) with the stage 2 limit
        delta = zmul(new, zconj(z[:, j]))
        z[:, j] = new
        move_j = rotate_about_frame(frame_j, axes[j], delta)  # eq. (30)-(31)
        frames[:, j:] = dq.mul(move_j[:, None, :], frames[:, j:])
    return frames


def _orientation(ctx: Context, z: np.ndarray, frames: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Algorithm 2 on the wrist joints: swing and twist the end effector toward the target's
    orientation, each joint about its own axis, position left to the position passes.

    The paper's pointing vector (eq. 35-36) runs from joint j to the end effector; with the
    tip on the wrist's axes it has no length, and the paper adds an imaginary distance along x.
    Here the end effector's three axes, scaled to ``ctx.scale``, are the pointing vectors, all
    attached at joint j: their best alignment is the swing, and when one of them lies along the
    joint axis (``|u| = 0``, eq. 38) the others still give the twist.
    """
    axes = ctx.chain.axes
    n = ctx.dof
    want = frame_points(target, ctx.scale)
    want = want[:, 1:] - want[:, :1]
    for j in wrist_joints(ctx.chain):
        frame_j = frames[:, j]
        axis_w = dq.qrotate(frame_j[:, :4], axes[j])
        origin = dq.translation(frame_j)
        have = frame_points(frames[:, n], ctx.scale)
        have = have[:, 1:] - have[:, :1]
        rho = aim(origin, axis_w, origin[:, None] + have, origin[:, None] + want, 1.0)
        new = ctx.limits.clamp(zmul(z[:, j], rho), j)
        delta = zmul(new, zconj(z[:, j]))
        z[:, j] = new
        move_j = rotate_about_frame(frame_j, axes[j], delta)  # eq. (37)
        frames[:, j:] = dq.mul(move_j[:, None, :], frames[:, j:])
    return frames


def fabrik_iteration(
    ctx: Context,
    z: np.ndarray,
    target: np.ndarray,
    record: Recorder | None = None,
) -> np.ndarray:
    """One DQ-FABRIK iteration for every row; updates ``z (N, dof, 2)`` in place.

    ``target (N, 8)``: unit DQs in the base frame. Returns the frames ``(N, dof + 1, 8)`` after
    the iteration. ``record`` (single solves only) is called after each stage.
    """
    folded = ctx.orientation and ctx.fold_orientation
    paper_orientation = ctx.orientation and not ctx.fold_orientation
    if paper_orientation:
        wrist = set(wrist_joints(ctx.chain).tolist())
        position_joints = [j for j in range(ctx.dof) if j not in wrist] or list(range(ctx.dof))
        passes = axis_groups(ctx.chain, np.array(position_joints))
    else:
        passes = [list(range(ctx.dof))]
    frames = ctx.frames(z)
    for joints in passes:
        hang = _forward(ctx, z, frames, target, joints, folded)
        if record is not None:
            record("forward", hang, None)
        frames = _backward(ctx, z, hang, joints, folded)
        if record is not None:
            record("backward", frames, z)
    if paper_orientation:
        frames = _orientation(ctx, z, frames, target)
        if record is not None:
            record("orientation", frames, z)
    return frames
