"""Trace rows: what a traced solve records after each stage, or after each joint's turn.

The trace is a tuple of preallocated arrays with one row per step (``dqfabrik.result.Trace``
names them): frames ``(R, dof + 1, 8)``, base pose ``(R, 8)``, integers ``(R, 4)``
(iteration, stage code, attempt, joint), errors ``(R, 2)`` (m, rad), joint angles
``(R, dof)``, turn ``(R,)`` (rad), aimed points ``(R, 2, 3)`` and damping ``(R,)`` (m).
Stage codes are :class:`dqfabrik.options.Stage`'s positions. Rows past the arrays' end are
not written (the caller sizes them for the budget).
"""

from __future__ import annotations

import math

from ._compile import kernel
from .algebra import pose_errors
from .joints import angle_of, turn_angle

NO_TRACE, STAGES, JOINTS = 0, 1, 2
"""Trace modes: none, a row per stage (``trace=True``), a row per joint turn (``"joint"``)."""

# Stage codes: the positions of dqfabrik.options.Stage's members (a test checks they agree).
START, FORWARD, BACKWARD, ORIENTATION, FORWARD_POSE, BACKWARD_POSE, SWEEP, REFINE, RESTART, STEP = (
    range(10)
)


@kernel(inline=True)
def stage_row(tc, stage, frames, base, config, z):
    """A row after a stage (``trace=True``); ``config`` False for a chain that is no
    configuration (a FABRIK forward stage's, whose base has left its place: its joint angles
    are NaN)."""
    if tc.mode == STAGES:
        write_row(tc, stage, frames, base, config, z, -1, complex(1.0, 0.0), tc.tr[6][0])


@kernel(inline=True)
def joint_row(tc, stage, frames, base, config, z, joint, turn, aim):
    """A row after one joint's turn (``trace="joint"``): ``joint`` (-1 for a step that is no
    single joint's turn), its turn as a pair, and ``aim (2, 3)``: the point it turned and
    where it aimed it."""
    if tc.mode == JOINTS:
        write_row(tc, stage, frames, base, config, z, joint, turn, aim)


@kernel(inline=True)
def step_row(tc, stage, frames, base, z):
    """A row that both trace modes keep: the start, a refine step, a restart."""
    if tc.mode != NO_TRACE:
        write_row(tc, stage, frames, base, True, z, -1, complex(1.0, 0.0), tc.tr[6][0])


@kernel
def write_row(tc, stage, frames, base, config, z, joint, turn, aim):
    """Append a row to ``tc.tr`` at ``tc.rows[0]`` (iteration ``tc.rows[1]``, attempt
    ``tc.rows[2]``)."""
    t_frames, t_base, t_int, t_err, t_q, t_turn, t_aim, t_damp = tc.tr
    nrow = tc.rows[0]
    if nrow >= t_int.shape[0]:
        return
    n = z.shape[0]
    for r in range(n + 1):
        for k in range(8):
            t_frames[nrow, r, k] = frames[r, k]
    for k in range(8):
        t_base[nrow, k] = base[k]
    t_int[nrow, 0] = tc.rows[1]
    t_int[nrow, 1] = stage
    t_int[nrow, 2] = tc.rows[2]
    t_int[nrow, 3] = joint
    p, s = pose_errors(frames[n], tc.tgt)
    t_err[nrow, 0] = p
    t_err[nrow, 1] = 2.0 * math.asin(min(max(s, 0.0), 1.0)) * tc.has_ori
    for j in range(n):
        t_q[nrow, j] = angle_of(z[j], j, tc.q0[j], tc.lim) if config else math.nan
    t_turn[nrow] = math.nan if joint < 0 else turn_angle(turn)
    for k in range(2):
        for i in range(3):
            t_aim[nrow, k, i] = math.nan if joint < 0 else aim[k, i]
    t_damp[nrow] = math.nan
    tc.rows[0] = nrow + 1


@kernel(inline=True)
def set_damping(tc, lam):
    """The damping (m) of the step the last row records (refine and ``"dls"``)."""
    if tc.mode != NO_TRACE and tc.rows[0] > 0:
        tc.tr[7][tc.rows[0] - 1] = lam


# A candidate point counts as aimable when it lies this far off the joint's axis: at least
# 1 um, and at least this fraction of the farthest candidate's distance (a 2 mm offset beside
# a 1 m arm says little about the turn).
MIN_OFF_AXIS = 1e-6
REL_OFF_AXIS = 0.05


@kernel
def keep_aim(o0, o1, o2, a0, a1, a2, src, dst, order, count, aim):
    """``aim (2, 3)`` = the point a joint-level row shows the joint turning, and where it
    aimed it: the first of the candidate rows ``order[:count]`` of ``src``/``dst``."""
    row = aimed_row(o0, o1, o2, a0, a1, a2, src, order, count)
    for i in range(3):
        aim[0, i] = src[row, i]
        aim[1, i] = dst[row, i]


@kernel
def aimed_row(o0, o1, o2, a0, a1, a2, src, order, count):
    """Which of the candidate rows ``order[:count]`` of ``src`` (in order of preference, the
    neighbour first) a joint-level row shows as the point the joint turned: the first that
    lies off the joint's axis line (a point on it has no direction in the joint's plane and
    tells nothing about the turn); the first candidate if none does."""
    far = 0.0
    for i in range(count):
        far = max(far, off_axis(o0, o1, o2, a0, a1, a2, src, order[i]))
    need = max(MIN_OFF_AXIS, REL_OFF_AXIS * far)
    for i in range(count):
        if off_axis(o0, o1, o2, a0, a1, a2, src, order[i]) > need:
            return order[i]
    return order[0]


@kernel
def off_axis(o0, o1, o2, a0, a1, a2, pts, row):
    """Distance of ``pts[row]`` from the axis line (origin ``o``, unit axis ``a``)."""
    p0, p1, p2 = pts[row, 0] - o0, pts[row, 1] - o1, pts[row, 2] - o2
    along = p0 * a0 + p1 * a1 + p2 * a2
    q0, q1, q2 = p0 - along * a0, p1 - along * a1, p2 - along * a2
    return math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
