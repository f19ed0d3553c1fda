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
  position algorithm"): the forward stage hangs the chain from the target pose, every joint
  takes part, and the backward stage aligns the tip's frame points too; Algorithm 2 then still
  turns the wrist. Measured on the shipped 6- and 7-DOF arms (300 FK targets each, full pose):
  without refine it converged on 92-98 % against 95.7-97.7 % for the paper's passes; with
  refine both reach 100 %, in 8.5-17.5 mean iterations against 9.2-17.9.
  It is on by default beside refine; with refine off, the paper's passes do better. With
  ``fold_orientation=False`` the paper's method runs as written: position passes over the
  position joints only, grouped by direction of rotation (steps 1-8), then Algorithm 2 on the
  wrist.
"""

from __future__ import annotations

import numpy as np

from . import dq
from ._context import Context, Recorder
from ._kernels import aim, frame_points, turn_matrix, turn_points, turn_vectors
from ._trace import aim_pair

__all__ = ["fabrik_iteration"]


def _forward(
    ctx: Context,
    z: np.ndarray,
    frames: np.ndarray,
    target: np.ndarray,
    joints: tuple[int, ...],
    full_pose: bool,
    record: Recorder | None = None,
    stage: str = "forward",
) -> tuple[np.ndarray, np.ndarray]:
    """Stage 1 over ``joints`` (descending); updates ``z`` in place.

    Returns the points of the hanging chain (layout of :meth:`Context.points`) and the pose of
    its end effector. A joint-level ``record`` gets the chain put on the target, then a row
    per joint.
    """
    n = ctx.dof
    old, axes = ctx.points(frames)
    # Eq. (20)-(21): remember the base b; put the end effector on the target.
    if full_pose:
        move = dq.mul(target, dq.conj(frames[:, n]))
    else:
        move = dq.from_translation(dq.translation(target) - dq.translation(frames[:, n]))
    pts = dq.transform_point(move[:, None, :], old)
    axes = dq.qrotate(move[:, None, :4], axes)
    by_joint = record is not None and record.joints
    hanging_tip = dq.mul(move, frames[:, n])
    if by_joint:
        record.joint(stage, dq.mul(move[:, None, :], frames), None, move, joint=-1)
    for j in sorted(joints, reverse=True):
        origin = pts[:, 4 + j]
        axis = axes[:, j]
        up = slice(0, 4 + j)  # the base frame's points and joint origins 0..j-1
        rho = aim(origin, axis, pts[:, up], old[:, up])
        # Turning the part above joint j by rho about its axis is turning joint j by rho^-1.
        new = ctx.limits.clamp(z[:, j] * np.conj(rho), j)
        turn = np.conj(new) * z[:, j]
        if by_joint:
            # The upper neighbour first, then on toward the base frame's points.
            order = [*range(3 + j, 3, -1), 0, 1, 2, 3]
            pair = aim_pair(origin, axis, pts[:, order], old[:, order])
            delta = new * np.conj(z[:, j])
        z[:, j] = new
        rot = turn_matrix(axis, turn)
        pts[:, up] = turn_points(origin, rot, pts[:, up])
        axes[:, :j] = turn_vectors(rot, axes[:, :j])
        if by_joint:
            fr, base = _hanging(ctx, z, hanging_tip)
            record.joint(stage, fr, None, base, joint=j, turn=delta, aim=pair)
    return pts, hanging_tip


def _hanging(ctx: Context, z: np.ndarray, tip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frames ``(N, dof + 1, 8)`` and base pose ``(N, 8)`` of the chain of rotations ``z``
    hanging from a tip at pose ``tip (N, 8)`` (the forward stage's chain)."""
    shape = ctx.frames(z)
    base = dq.mul(tip, dq.conj(shape[:, -1]))
    return dq.mul(base[:, None, :], shape), base


def _backward(
    ctx: Context,
    z: np.ndarray,
    goal: np.ndarray,
    joints: tuple[int, ...],
    full_pose: bool,
    record: Recorder | None = None,
    stage: str = "backward",
) -> np.ndarray:
    """Stage 2 over ``joints`` (ascending) toward the forward stage's points ``goal``; a
    joint-level ``record`` gets the chain with its base back in place, then a row per joint."""
    n = ctx.dof
    frames = ctx.frames(z)  # eq. (28): the base back at b, with the forward stage's rotations
    pts, axes = ctx.points(frames)
    end = 8 + n if full_pose else 5 + n  # the tip's frame points only when orientation counts
    by_joint = record is not None and record.joints
    if by_joint:
        record.joint(stage, frames, z, joint=-1)
    for j in sorted(joints):
        origin = pts[:, 4 + j]
        axis = axes[:, j]
        down = slice(5 + j, end)  # joint origins j+1.., the tip (and its frame points)
        rho = aim(origin, axis, pts[:, down], goal[:, down])
        new = ctx.limits.clamp(z[:, j] * rho, j)  # eq. (29) with the stage 2 limit
        turn = new * np.conj(z[:, j])
        if by_joint:
            pair = aim_pair(origin, axis, pts[:, down], goal[:, down])  # the lower neighbour first
        z[:, j] = new
        rot = turn_matrix(axis, turn)
        pts[:, down] = turn_points(origin, rot, pts[:, down])  # eq. (30)-(31)
        axes[:, j + 1 :] = turn_vectors(rot, axes[:, j + 1 :])
        if by_joint:
            record.joint(stage, ctx.frames(z), z, joint=j, turn=turn, aim=pair)
    return ctx.frames(z)


def _orientation(
    ctx: Context,
    z: np.ndarray,
    frames: np.ndarray,
    target: np.ndarray,
    record: Recorder | None = None,
) -> np.ndarray:
    """Algorithm 2 on the wrist joints: swing and twist the end effector toward the target's
    orientation, each joint about its own axis, position left to the position passes.

    The paper's pointing vector (eq. 35-36) runs from joint j to the end effector; with the
    tip on the wrist's axes it has no length, and the paper adds an imaginary distance along x.
    Here the end effector's three axes, scaled to ``ctx.scale``, are the pointing vectors, all
    attached at joint j: their best alignment is the swing, and when one of them lies along the
    joint axis (``|u| = 0``, eq. 38) the others still give the twist. A joint-level
    ``record`` gets a row per joint.
    """
    n = ctx.dof
    pts, axes = ctx.points(frames)
    have = pts[:, 5 + n :] - pts[:, 4 + n : 5 + n]
    want = frame_points(target, ctx.scale)
    want = want[:, 1:] - want[:, :1]
    zero = np.zeros((len(z), 3))
    by_joint = record is not None and record.joints
    tip = pts[:, 4 + n]
    for j in ctx.wrist:
        axis = axes[:, j]
        rho = aim(zero, axis, have, want)
        new = ctx.limits.clamp(z[:, j] * rho, j)
        turn = new * np.conj(z[:, j])
        if by_joint:
            # The frame axis farthest from the joint's axis first, drawn from the tip.
            off = np.linalg.norm(np.cross(have, axis[:, None, :]), axis=-1)
            order = np.argsort(-off, axis=1, kind="stable")[:, :, None]
            t = tip[:, None, :]
            src = t + np.take_along_axis(have, order, axis=1)
            dst = t + np.take_along_axis(want, order, axis=1)
            pair = aim_pair(tip, axis, src, dst)
        z[:, j] = new  # eq. (37)
        rot = turn_matrix(axis, turn)
        have = turn_vectors(rot, have)
        axes[:, j + 1 :] = turn_vectors(rot, axes[:, j + 1 :])
        if by_joint:
            fr = ctx.frames(z)
            tip = dq.translation(fr[:, n])
            record.joint("orientation", fr, z, joint=j, turn=turn, aim=pair)
    return ctx.frames(z)


def fabrik_iteration(
    ctx: Context,
    z: np.ndarray,
    target: np.ndarray,
    record: Recorder | None = None,
) -> np.ndarray:
    """One DQ-FABRIK iteration for every row; updates ``z (N, dof)`` in place.

    ``target (N, 8)``: unit DQs in the base frame. Returns the frames ``(N, dof + 1, 8)`` after
    the iteration. ``record`` (single solves only) is called after each stage, or with
    ``record.joints`` after each joint's turn.
    """
    folded = ctx.orientation and ctx.fold_orientation
    # Beyond the paper, the folded passes are named stages of their own in the trace.
    fwd, bwd = ("forward-pose", "backward-pose") if folded else ("forward", "backward")
    frames = ctx.frames(z)
    for joints in ctx.passes:
        goal, hanging_tip = _forward(ctx, z, frames, target, joints, folded, record, fwd)
        if record is not None:
            # The hanging chain is the chain of the new rotations, moved so its tip stays put.
            shape = ctx.frames(z)
            base = dq.mul(hanging_tip, dq.conj(shape[:, -1]))
            record(fwd, dq.mul(base[:, None, :], shape), None, base)
        frames = _backward(ctx, z, goal, joints, folded, record, bwd)
        if record is not None:
            record(bwd, frames, z)
    if ctx.orientation:
        frames = _orientation(ctx, z, frames, target, record)
        if record is not None:
            record("orientation", frames, z)
    return frames
