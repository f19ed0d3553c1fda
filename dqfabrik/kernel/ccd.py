"""Dual Quaternion cyclic coordinate descent, the baseline the paper compares against.

One iteration is one sweep over the joints. Each joint turns about its own axis by the angle
that best aligns the end effector with the target: its position, and with orientation control
its frame's three axis points too, in least squares (:func:`~.joints.aim`, the same aim as
FABRIK's, so that the comparison is between the two strategies, not two kernels). Each turn
is clamped to the joint's limits. This is the optimal-angle CCD of Wang and Chen (1991) in
dual quaternions, with no trigonometric function inside the iteration.

The paper does not say how its DQ CCD sweeps or aims, so the variants a reader would try are
settings (``ccd_order``, ``ccd_aim``):

* ``"tip-first"`` (default) sweeps from the last joint to the first; ``"base-first"`` from
  the first to the last, and then a turn also carries the joints still to come.
* ``"least-squares"`` (default) aims all the tip's points at once; ``"classic"`` is textbook
  CCD: each joint turns the joint-to-tip line onto the joint-to-target line in its plane
  (eq. 5, 19, 24 with one point), and with orientation control the wrist joints (Algorithm
  2's) aim the tip frame's axes at the target's. Without orientation the two are the same.
"""

from __future__ import annotations

from ._compile import kernel
from .algebra import fk, frame_points, points, translation
from .joints import aim, turn_joint, turn_matrix, turn_rows, turn_vecs
from .trace import JOINTS, SWEEP, joint_row, keep_aim, stage_row


@kernel(inline=True)
def ccd_sweep(z, tgt, tb, st, ws, tc):
    """One CCD sweep on the joint pairs ``z (dof,)``, from their frames in ``ws.frames`` (the
    driver keeps them current); leaves the new frames there."""
    n = z.shape[0]
    pts, axes_b, have, want, m = ws.pts, ws.axes_b, ws.have, ws.want, ws.m
    points(ws.frames, tb.axes, st.scale, pts, axes_b, m)
    if st.orientation:  # the tip's frame points and the target's
        frame_points(ws.frames[n], st.scale, have, 0, m)
        frame_points(tgt, st.scale, want, 0, m)
        kk = 4
    else:  # the tip and the target only
        tt = translation(tgt)
        for i in range(3):
            have[0, i] = pts[4 + n, i]
            want[0, i] = tt[i]
        kk = 1
    classic = st.classic and st.orientation
    for step in range(n):
        j = step if st.base_first else n - 1 - step
        o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
        if classic and tb.is_wrist[j]:  # the tip frame's axes, drawn from the tip
            for k in range(3):
                for i in range(3):
                    ws.vsrc[k, i] = have[k + 1, i] - have[0, i]
                    ws.vdst[k, i] = want[k + 1, i] - want[0, i]
            rho = aim(0.0, 0.0, 0.0, a0, a1, a2, ws.vsrc, ws.vdst, 0, 3)
        elif classic:  # the joint-to-tip line only
            rho = aim(o0, o1, o2, a0, a1, a2, have, want, 0, 1)
        else:
            rho = aim(o0, o1, o2, a0, a1, a2, have, want, 0, kk)
        if tc.mode == JOINTS:  # shown: the tip first
            for k in range(kk):
                ws.order[k] = k
            keep_aim(o0, o1, o2, a0, a1, a2, have, want, ws.order, kk, ws.aim)
        turn = turn_joint(z, j, rho, tb.lim)
        turn_matrix(a0, a1, a2, turn, m)
        turn_rows(m, o0, o1, o2, have, 0, kk)
        if st.base_first:  # the joints still to come ride along
            turn_rows(m, o0, o1, o2, pts, 5 + j, 4 + n)
            turn_vecs(m, axes_b, j + 1, n)
        if tc.mode == JOINTS:
            fk(z, tb.axes, tb.offsets, ws.frames)
            joint_row(tc, SWEEP, ws.frames, ws.ident, True, z, j, turn, ws.aim)
    fk(z, tb.axes, tb.offsets, ws.frames)
    stage_row(tc, SWEEP, ws.frames, ws.ident, True, z)
