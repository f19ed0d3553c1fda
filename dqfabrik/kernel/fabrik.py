"""Dual Quaternion FABRIK: the paper's Algorithm 1 (forward and backward reaching) and
Algorithm 2 (orientation control), one target at a time.

Read beside the paper:

* **Pre-iteration** (eq. 17-19, lines 1.1-1.7): the joint frames ``Q_0^j`` come from the joint
  rotations by forward kinematics (:func:`~.algebra.fk`, eq. 13); the line vectors (eq. 18)
  are the points the joints carry, projected on each joint's plane (eq. 19) inside
  :func:`~.joints.aim`.
* **Stage 1, forward reaching** (eq. 20-27, lines 1.15-1.33): remember the base ``b``; put
  the end effector on the target (eq. 21); from the last joint to the first, turn each joint
  about its own axis so that the part of the chain above it lies as close as it can to where
  it was (eq. 22-27); the base leaves its place.
* **Stage 2, backward reaching** (eq. 28-31, lines 1.34-1.52): the base back at ``b``
  (eq. 28) with the forward stage's joint angles; from the first joint to the last, turn each
  joint so that the part below it lies as close as it can to where stage 1 put it.
* **Joint limits** in both stages (eq. 32-33): :func:`~.joints.clamp` after every turn.
* **Several directions of rotation** (steps 1-8): the paper's method runs one
  forward/backward pass per group of parallel position joints (``tables.passes``), then
  Algorithm 2 on the wrist.
* **Algorithm 2** (eq. 34-38, lines 2.0-2.24): the wrist joints turn in turn so that the end
  effector's frame points the target's way (swing), and about their own axes (twist).

Gaps closed here (each also said where it is made):

* Eq. (22)-(24) aim each joint at the next joint's origin only; on real arms that origin is
  often on the joint's axis (a shoulder) or beside it (an offset), which tells the joint
  nothing or the wrong thing. Each joint aligns *all* the points it carries (joint origins,
  the base frame's or the tip's points) in least squares; with one point this is eq. (24).
* Eq. (21) for a position-only target translates the chain; for a full pose it moves the
  whole end-effector frame onto the target.
* Beyond the paper, optional (``fold_orientation``): the target's whole frame is carried
  through both stages (the paper's future work, "combine [orientation] in the main position
  algorithm"); every joint takes part; the trace names these stages ``forward-pose`` and
  ``backward-pose``.
"""

from __future__ import annotations

from ._compile import kernel
from .algebra import (
    copy_rows,
    dqmul,
    fk,
    frame_points,
    points,
    qrotate,
    set_translation,
    translation,
)
from .joints import aim as aim_turn
from .joints import cconj, clamp, cmul, turn_joint, turn_matrix, turn_rows, turn_vecs
from .trace import (
    BACKWARD,
    BACKWARD_POSE,
    FORWARD,
    FORWARD_POSE,
    JOINTS,
    ORIENTATION,
    STAGES,
    joint_row,
    keep_aim,
    stage_row,
)


@kernel(inline=True)
def fabrik_iteration(z, tgt, tb, st, ws, tc):
    """One DQ-FABRIK iteration on the joint pairs ``z (dof,)`` toward the unit DQ ``tgt``,
    from their frames in ``ws.frames`` (eq. 17, which the driver keeps current); leaves the
    new frames there."""
    folded = st.orientation and st.fold
    for p in range(tb.passes.shape[0]):
        forward_stage(z, tgt, tb.passes[p], folded, tb, st, ws, tc)
        backward_stage(z, tb.passes[p], folded, tb, st, ws, tc)
    if st.orientation:
        orientation_stage(z, tgt, tb, st, ws, tc)


@kernel(inline=True)
def forward_stage(z, tgt, joints, folded, tb, st, ws, tc):
    """Stage 1 over ``joints`` (count, then the joints; run last to first), from the frames in
    ``ws.frames``. Leaves in ``ws.goal`` the points of the chain hanging from the target (the
    layout of :func:`~.algebra.points`): where stage 2 aims."""
    n = z.shape[0]
    stage = FORWARD_POSE if folded else FORWARD
    old, pts, axes_b, move, m = ws.old, ws.pts, ws.axes_b, ws.base, ws.m
    points(ws.frames, tb.axes, st.scale, old, axes_b, m)
    # Eq. (20)-(21): the base b stays in ws.frames; the end effector goes onto the target.
    tip = ws.frames[n]
    if folded:  # the whole frame: move = tgt tip*
        ws.conj[0], ws.conj[1], ws.conj[2], ws.conj[3] = tip[0], -tip[1], -tip[2], -tip[3]
        ws.conj[4], ws.conj[5], ws.conj[6], ws.conj[7] = tip[4], -tip[5], -tip[6], -tip[7]
        dqmul(tgt, ws.conj, move)
    else:  # the origin only: a translation
        tt, ft = translation(tgt), translation(tip)
        set_translation(tt[0] - ft[0], tt[1] - ft[1], tt[2] - ft[2], move)
    mt = translation(move)
    w, x, y, z_ = move[0], move[1], move[2], move[3]
    for r in range(n + 8):
        v = qrotate(w, x, y, z_, old[r, 0], old[r, 1], old[r, 2])
        pts[r, 0], pts[r, 1], pts[r, 2] = v[0] + mt[0], v[1] + mt[1], v[2] + mt[2]
    for j in range(n):
        v = qrotate(w, x, y, z_, axes_b[j, 0], axes_b[j, 1], axes_b[j, 2])
        axes_b[j, 0], axes_b[j, 1], axes_b[j, 2] = v[0], v[1], v[2]
    dqmul(move, tip, ws.tmp)  # the hanging chain's tip, fixed for the stage
    if tc.mode == JOINTS:  # the chain put on the target (eq. 21), before any joint turns
        hanging(z, tb, ws)
        joint_row(tc, stage, ws.rowf, ws.base, False, z, -1, complex(1.0, 0.0), ws.aim)
    for idx in range(joints[0], 0, -1):
        j = joints[idx]
        o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
        # Eq. (22)-(24): the turn about joint j's axis that puts the part above it (the base
        # frame's points and joint origins 0..j-1) back where it was.
        rho = aim_turn(o0, o1, o2, a0, a1, a2, pts, old, 0, 4 + j)
        if tc.mode == JOINTS:  # shown: the upper neighbour first, on toward the base frame
            count = 0
            for r in range(3 + j, 3, -1):
                ws.order[count] = r
                count += 1
            for r in range(4):
                ws.order[count] = r
                count += 1
            keep_aim(o0, o1, o2, a0, a1, a2, pts, old, ws.order, count, ws.aim)
        # Eq. (25)-(27): turning the part above j by rho is turning joint j by rho*; clamped
        # to its limits (eq. 32-33, the joint's own angle).
        old_zj = z[j]
        new = clamp(cmul(z[j], cconj(rho)), j, tb.lim)
        turn = cmul(cconj(new), z[j])
        z[j] = new
        turn_matrix(a0, a1, a2, turn, m)
        turn_rows(m, o0, o1, o2, pts, 0, 4 + j)
        turn_vecs(m, axes_b, 0, j)
        if tc.mode == JOINTS:
            hanging(z, tb, ws)
            joint_row(tc, stage, ws.rowf, ws.base, False, z, j, cmul(new, cconj(old_zj)), ws.aim)
    copy_rows(pts, ws.goal)
    if tc.mode == STAGES:
        hanging(z, tb, ws)
        stage_row(tc, stage, ws.rowf, ws.base, False, z)


@kernel(inline=True)
def hanging(z, tb, ws):
    """``ws.rowf``: the frames of the chain of rotations ``z`` hanging from the tip pose
    ``ws.tmp`` (the forward stage's chain, for the trace); ``ws.base``: where its base is."""
    n = z.shape[0]
    fk(z, tb.axes, tb.offsets, ws.shape)
    s = ws.shape[n]
    ws.conj[0], ws.conj[1], ws.conj[2], ws.conj[3] = s[0], -s[1], -s[2], -s[3]
    ws.conj[4], ws.conj[5], ws.conj[6], ws.conj[7] = s[4], -s[5], -s[6], -s[7]
    dqmul(ws.tmp, ws.conj, ws.base)
    for r in range(n + 1):
        dqmul(ws.base, ws.shape[r], ws.rowf[r])


@kernel(inline=True)
def backward_stage(z, joints, folded, tb, st, ws, tc):
    """Stage 2 over ``joints`` (first to last) toward the points ``ws.goal``; leaves the new
    frames in ``ws.frames``."""
    n = z.shape[0]
    stage = BACKWARD_POSE if folded else BACKWARD
    pts, axes_b, goal, m = ws.pts, ws.axes_b, ws.goal, ws.m
    # Eq. (28): the base back at b, with the forward stage's joint angles.
    fk(z, tb.axes, tb.offsets, ws.frames)
    points(ws.frames, tb.axes, st.scale, pts, axes_b, m)
    end = 8 + n if folded else 5 + n  # the tip's frame points only when the frame counts
    if tc.mode == JOINTS:
        joint_row(tc, stage, ws.frames, ws.ident, True, z, -1, complex(1.0, 0.0), ws.aim)
    for idx in range(1, joints[0] + 1):
        j = joints[idx]
        o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
        # Eq. (22)-(24) again, toward the goal: the part below joint j (origins j+1.., the
        # tip and, with the frame, its axis points).
        rho = aim_turn(o0, o1, o2, a0, a1, a2, pts, goal, 5 + j, end)
        if tc.mode == JOINTS:  # shown: the lower neighbour first
            count = 0
            for r in range(5 + j, end):
                ws.order[count] = r
                count += 1
            keep_aim(o0, o1, o2, a0, a1, a2, pts, goal, ws.order, count, ws.aim)
        turn = turn_joint(z, j, rho, tb.lim)  # eq. (29) with the stage 2 limit
        turn_matrix(a0, a1, a2, turn, m)
        turn_rows(m, o0, o1, o2, pts, 5 + j, end)  # eq. (30)-(31)
        turn_vecs(m, axes_b, j + 1, n)
        if tc.mode == JOINTS:
            fk(z, tb.axes, tb.offsets, ws.frames)
            joint_row(tc, stage, ws.frames, ws.ident, True, z, j, turn, ws.aim)
    fk(z, tb.axes, tb.offsets, ws.frames)
    stage_row(tc, stage, ws.frames, ws.ident, True, z)


@kernel(inline=True)
def orientation_stage(z, tgt, tb, st, ws, tc):
    """Algorithm 2 on the wrist joints: swing and twist the end effector toward the target's
    orientation, each joint about its own axis; leaves the new frames in ``ws.frames``.

    Gap in the paper: its pointing vector (eq. 35-36) runs from joint j to the end effector,
    and with the tip on the wrist's axes it has no length (the paper adds an imaginary
    distance along x, line 2.4). Here the end effector's three axes, scaled to ``scale``, are
    the pointing vectors, all attached at the joint: their best alignment is the swing, and
    when one of them lies along the joint's axis (``|u| = 0``, eq. 38) the others still give
    the twist. The fixed rotation between the last joint and the tip is part of the tip's
    frame, so it is in the target the wrist aims at.
    """
    n = z.shape[0]
    pts, axes_b, have, want, m = ws.pts, ws.axes_b, ws.have, ws.want, ws.m
    points(ws.frames, tb.axes, st.scale, pts, axes_b, m)
    frame_points(tgt, st.scale, ws.wpts, 0, m)
    for k in range(3):
        for i in range(3):
            have[k, i] = pts[5 + n + k, i] - pts[4 + n, i]  # eq. (35): the tip's axes
            want[k, i] = ws.wpts[k + 1, i] - ws.wpts[0, i]  # eq. (36): the target's
    t0, t1, t2 = pts[4 + n, 0], pts[4 + n, 1], pts[4 + n, 2]
    for idx in range(tb.wrist.shape[0]):
        j = tb.wrist[idx]
        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
        rho = aim_turn(0.0, 0.0, 0.0, a0, a1, a2, have, want, 0, 3)  # eq. (24), (38)
        if tc.mode == JOINTS:
            wrist_aim(t0, t1, t2, a0, a1, a2, ws)
        turn = turn_joint(z, j, rho, tb.lim)  # eq. (37)
        turn_matrix(a0, a1, a2, turn, m)
        turn_vecs(m, have, 0, 3)
        turn_vecs(m, axes_b, j + 1, n)
        if tc.mode == JOINTS:
            fk(z, tb.axes, tb.offsets, ws.frames)
            t0, t1, t2 = translation(ws.frames[n])
            joint_row(tc, ORIENTATION, ws.frames, ws.ident, True, z, j, turn, ws.aim)
    fk(z, tb.axes, tb.offsets, ws.frames)
    stage_row(tc, ORIENTATION, ws.frames, ws.ident, True, z)


@kernel
def wrist_aim(t0, t1, t2, a0, a1, a2, ws):
    """``ws.aim`` for a wrist joint's row: the end of one of the tip's frame axes, drawn from
    the tip ``t`` (the axis farthest from the joint's first), and where the target frame's
    axis would put it."""
    for k in range(3):
        ws.vsrc[k, 0] = t0 + ws.have[k, 0]
        ws.vsrc[k, 1] = t1 + ws.have[k, 1]
        ws.vsrc[k, 2] = t2 + ws.have[k, 2]
        ws.vdst[k, 0] = t0 + ws.want[k, 0]
        ws.vdst[k, 1] = t1 + ws.want[k, 1]
        ws.vdst[k, 2] = t2 + ws.want[k, 2]
        ws.order[k] = k
    # Farthest from the axis first (a stable sort of three).
    for i in range(1, 3):
        k = i
        while k > 0 and _off(ws, ws.order[k], a0, a1, a2) > _off(ws, ws.order[k - 1], a0, a1, a2):
            ws.order[k], ws.order[k - 1] = ws.order[k - 1], ws.order[k]
            k -= 1
    keep_aim(t0, t1, t2, a0, a1, a2, ws.vsrc, ws.vdst, ws.order, 3, ws.aim)


@kernel
def _off(ws, k, a0, a1, a2):
    """|have_k x a|: how far the tip's axis ``k`` lies off the joint's axis."""
    h0, h1, h2 = ws.have[k, 0], ws.have[k, 1], ws.have[k, 2]
    c0, c1, c2 = h1 * a2 - h2 * a1, h2 * a0 - h0 * a2, h0 * a1 - h1 * a0
    return c0 * c0 + c1 * c1 + c2 * c2
