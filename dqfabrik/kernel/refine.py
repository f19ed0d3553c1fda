"""The optional ``refine`` stage (beyond the paper): damped least squares on the whole chain.

FABRIK and CCD move one joint at a time, so near a solution they close the error by a roughly
constant factor per iteration, and with orientation the position and orientation passes can
hold each other in place. When the main method slows down or stalls, Levenberg-Marquardt
steps on the pose error (position, and orientation weighed by the frame points' ``scale``)
turn every joint at once. Each step is one iteration and a ``refine`` row in the trace;
``refine=False`` is the paper's method.

A joint turns by ``dq`` as the unit pair ``(1, dq/2) / |.|`` (a turn of ``2 atan(dq/2)``,
``dq`` to third order), so this stage needs no trigonometric function either.
"""

from __future__ import annotations

import math

from ._compile import kernel
from .algebra import copy_rows, cross, fk, points, pose_errors, qmul, translation
from .joints import clamp, cmul, limit_side


@kernel
def refine_step(z, tgt, lam, tb, st, ws):
    """One damped least-squares step on ``z (dof,)`` with damping ``lam`` (m); returns the
    next damping. Leaves the frames in ``ws.frames``.

    The step is ``J^T (J J^T + lam^2 I)^-1 r`` for the tip's geometric Jacobian ``J`` (base
    frame) and pose residual ``r``; joints on a limit that the step would push further are
    held. It is taken only if it lowers the cost (``lam`` then shrinks), else ``lam`` grows.
    The smallest damping is ``min_damping``, or ``residual_damping`` times the pose error if
    larger: a step along a direction the arm can barely move in grows as residual / lam^2 and
    is mostly rounding noise far from the target.
    """
    n = z.shape[0]
    jac, res, step, m = ws.jac, ws.res, ws.step, ws.m
    fk(z, tb.axes, tb.offsets, ws.frames)
    cost = weighted_cost(ws.frames, tgt, st.scale, st.orientation)
    points(ws.frames, tb.axes, st.scale, ws.pts, ws.axes_b, m)
    tip0, tip1, tip2 = ws.pts[4 + n, 0], ws.pts[4 + n, 1], ws.pts[4 + n, 2]
    for j in range(n):  # the Jacobian: linear a x (tip - o), angular a (times scale)
        a0, a1, a2 = ws.axes_b[j, 0], ws.axes_b[j, 1], ws.axes_b[j, 2]
        lin = cross(a0, a1, a2, tip0 - ws.pts[4 + j, 0], tip1 - ws.pts[4 + j, 1],
                    tip2 - ws.pts[4 + j, 2])  # fmt: skip
        for i in range(3):
            jac[i, j] = lin[i]
            jac[3 + i, j] = ws.axes_b[j, i] * st.scale
    tt = translation(tgt)
    res[0], res[1], res[2] = tt[0] - tip0, tt[1] - tip1, tt[2] - tip2
    f = ws.frames[n]
    rq = qmul(tgt[0], tgt[1], tgt[2], tgt[3], f[0], -f[1], -f[2], -f[3])  # tip -> target
    sign = -1.0 if rq[0] < 0 else 1.0
    for i in range(3):
        res[3 + i] = 2.0 * sign * rq[1 + i] * st.scale
    rows = 6 if st.orientation else 3
    damped_step(jac, res, lam, rows, n, ws.lin_a, ws.lin_y, step)
    any_blocked = False
    for j in range(n):
        ws.blocked[j] = limit_side(z[j], j, tb.lim) * step[j] > 0
        any_blocked = any_blocked or ws.blocked[j]
    if any_blocked:  # again without the joints that a limit holds
        for i in range(rows):
            for j in range(n):
                ws.jac2[i, j] = 0.0 if ws.blocked[j] else jac[i, j]
        damped_step(ws.jac2, res, lam, rows, n, ws.lin_a, ws.lin_y, step)
        for j in range(n):
            if ws.blocked[j]:
                step[j] = 0.0
    for j in range(n):
        s = min(max(step[j], -0.5), 0.5)
        r = math.sqrt(1.0 + 0.25 * s * s)
        ws.trial[j] = clamp(cmul(z[j], complex(1.0 / r, 0.5 * s / r)), j, tb.lim)
    fk(ws.trial, tb.axes, tb.offsets, ws.trial_frames)
    if weighted_cost(ws.trial_frames, tgt, st.scale, st.orientation) < cost * (
        1.0 - st.accept_margin
    ):
        for j in range(n):
            z[j] = ws.trial[j]
        copy_rows(ws.trial_frames, ws.frames)
        lam = lam * 0.3
    else:
        lam = lam * 4.0
    return min(max(lam, max(st.min_damping, st.residual_damping * math.sqrt(cost))), 1e3)


@kernel
def weighted_cost(frames, tgt, scale, orient):
    """Squared position error, plus the orientation error as a distance at ``scale`` (m^2)."""
    n = frames.shape[0] - 1
    p, s = pose_errors(frames[n], tgt)
    cost = p * p
    if orient:
        cost = cost + (2.0 * scale * s) * (2.0 * scale * s)
    return cost


@kernel
def damped_step(jac, res, lam, rows, n, a, y, step):
    """``step = J^T (J J^T + lam^2 I)^-1 res`` as the least-squares solution of
    ``[J; lam I] x = [res; 0]`` by Householder QR (the normal equations would square the
    condition number, and with it rounding near singular configurations)."""
    size = rows + n
    for r in range(size):
        for c in range(n):
            if r < rows:
                a[r, c] = jac[r, c]
            else:
                a[r, c] = lam if r - rows == c else 0.0
        y[r] = res[r] if r < rows else 0.0
    for k in range(n):  # float(): see algebra.fk
        norm = 0.0
        for r in range(k, size):
            v = float(a[r, k])
            norm += v * v
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[k, k] >= 0 else norm
        a[k, k] -= alpha  # the Householder vector v is a[k:, k] now
        vv = 0.0
        for r in range(k, size):
            v = float(a[r, k])
            vv += v * v
        for c in range(k + 1, n):
            dot = 0.0
            for r in range(k, size):
                dot += float(a[r, k]) * float(a[r, c])
            f = 2.0 * dot / vv
            for r in range(k, size):
                a[r, c] = float(a[r, c]) - f * float(a[r, k])
        dot = 0.0
        for r in range(k, size):
            dot += float(a[r, k]) * float(y[r])
        f = 2.0 * dot / vv
        for r in range(k, size):
            y[r] = float(y[r]) - f * float(a[r, k])
        a[k, k] = alpha
    for c in range(n - 1, -1, -1):
        acc = float(y[c])
        for cc in range(c + 1, n):
            acc -= float(a[c, cc]) * float(step[cc])
        step[c] = acc / float(a[c, c])
