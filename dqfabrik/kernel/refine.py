"""The Jacobian methods on the whole chain: the ``refine`` stage (beyond the paper) and the
``"dls"``, ``"pseudo-inverse"`` and ``"jacobian-transpose"`` methods (the paper's "Inverse
Jacobian" family), sharing one Jacobian, one residual and one damped least-squares solve.

Refine:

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


@kernel(inline=True)
def refine_step(z, tgt, lam, tb, st, ws):
    """One damped least-squares step on ``z (dof,)`` with damping ``lam`` (m); returns the
    next damping. Leaves the frames in ``ws.frames``. This is the ``refine`` stage and the
    ``"dls"`` method.

    The step is ``J^T (J J^T + lam^2 I)^-1 r`` for the tip's geometric Jacobian ``J`` (base
    frame) and pose residual ``r``; joints on a limit that the step would push further are
    held. It is taken only if it lowers the cost (``lam`` then shrinks), else ``lam`` grows
    (Levenberg-Marquardt). The smallest damping is ``min_damping``, or ``residual_damping``
    times the pose error if larger: a step along a direction the arm can barely move in grows
    as residual / lam^2 and is mostly rounding noise far from the target.
    """
    cost, rows = jacobian(z, tgt, tb, st, ws)
    least_squares_step(z, lam, rows, tb, ws)
    trial_pose(z, tb, ws)
    if weighted_cost(ws.trial_frames, tgt, st.scale, st.orientation) < cost * (
        1.0 - st.accept_margin
    ):
        accept(z, ws)
        lam = lam * 0.3
    else:
        lam = lam * 4.0
    return min(max(lam, max(st.min_damping, st.residual_damping * math.sqrt(cost))), 1e3)


@kernel(inline=True)
def pseudo_inverse_step(z, tgt, tb, st, ws):
    """One step of the pseudo-inverse (Newton-Raphson) method: ``J^+ r``, always taken.

    ``J^+`` is computed as the damped step with a damping of ``PINV_DAMPING`` (1 um): the
    pseudo-inverse away from singular configurations, and finite at them, where the
    undamped method's step would be unbounded. Each joint's step is capped at 0.5 rad and
    clamped to its limits, as in the refine stage.
    """
    _, rows = jacobian(z, tgt, tb, st, ws)
    least_squares_step(z, PINV_DAMPING, rows, tb, ws)
    trial_pose(z, tb, ws)
    accept(z, ws)


@kernel(inline=True)
def transpose_step(z, tgt, tb, st, ws):
    """One step of the Jacobian-transpose method: ``alpha J^T r``, always taken, with the step
    length ``alpha = (r . J J^T r) / |J J^T r|^2`` that minimises the linearised error along
    ``J^T r`` (Buss 2004). Caps and limits as in the refine stage."""
    n = z.shape[0]
    _, rows = jacobian(z, tgt, tb, st, ws)
    jac, res, step = ws.jac, ws.res, ws.step
    for j in range(n):
        g = 0.0
        for i in range(rows):
            g += jac[i, j] * res[i]
        step[j] = g
    num = 0.0
    den = 0.0
    for i in range(rows):
        jg = 0.0
        for j in range(n):
            jg += jac[i, j] * step[j]
        num += res[i] * jg
        den += jg * jg
    alpha = num / den if den > 1e-300 else 0.0
    for j in range(n):
        step[j] = alpha * step[j]
    trial_pose(z, tb, ws)
    accept(z, ws)


PINV_DAMPING = 1e-6
"""m: the pseudo-inverse method's damping, negligible beside any link length."""


@kernel(inline=True)
def jacobian(z, tgt, tb, st, ws):
    """The tip's geometric Jacobian ``ws.jac (6, dof)`` (linear ``a x (tip - o)``; angular
    ``a`` times ``scale``) and pose residual ``ws.res`` (position error; rotation vector of
    tip -> target, approximately, times ``scale``) in the base frame, from the frames of
    ``z`` in ``ws.frames`` (the driver keeps them current). Returns the weighted cost and how
    many rows count (6 with orientation, else 3)."""
    n = z.shape[0]
    jac, res, m = ws.jac, ws.res, ws.m
    cost = weighted_cost(ws.frames, tgt, st.scale, st.orientation)
    points(ws.frames, tb.axes, st.scale, ws.pts, ws.axes_b, m)
    tip0, tip1, tip2 = ws.pts[4 + n, 0], ws.pts[4 + n, 1], ws.pts[4 + n, 2]
    for j in range(n):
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
    return cost, 6 if st.orientation else 3


@kernel(inline=True)
def least_squares_step(z, lam, rows, tb, ws):
    """``ws.step``: the damped least-squares step for ``ws.jac``, ``ws.res``; joints on a
    limit that it would push further are held and the step solved again without them."""
    n = z.shape[0]
    jac, res, step = ws.jac, ws.res, ws.step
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


@kernel(inline=True)
def trial_pose(z, tb, ws):
    """``ws.trial``: ``z`` turned by ``ws.step`` (rad, each capped at 0.5), clamped to the
    limits; ``ws.trial_frames`` its frames. A turn of ``dq`` is the unit pair
    ``(1, dq/2) / |.|``: no trigonometry."""
    n = z.shape[0]
    for j in range(n):
        s = min(max(ws.step[j], -0.5), 0.5)
        r = math.sqrt(1.0 + 0.25 * s * s)
        ws.trial[j] = clamp(cmul(z[j], complex(1.0 / r, 0.5 * s / r)), j, tb.lim)
    fk(ws.trial, tb.axes, tb.offsets, ws.trial_frames)


@kernel(inline=True)
def accept(z, ws):
    """Take the trial: ``z`` and ``ws.frames`` become ``ws.trial`` and its frames."""
    for j in range(z.shape[0]):
        z[j] = ws.trial[j]
    copy_rows(ws.trial_frames, ws.frames)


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
    condition number, and with it rounding near singular configurations).

    Column ``k``'s reflection reads only rows ``k .. rows + k``: the rows of ``lam I`` below
    ``rows + k`` are still zero in that column (each reflection fills in one more), and
    leaving out those zeros changes no bit of the answer."""
    size = rows + n
    for r in range(size):
        for c in range(n):
            if r < rows:
                a[r, c] = jac[r, c]
            else:
                a[r, c] = lam if r - rows == c else 0.0
        y[r] = res[r] if r < rows else 0.0
    for k in range(n):
        end = rows + k + 1
        norm = 0.0
        for r in range(k, end):
            v = a[r, k]
            norm += v * v
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[k, k] >= 0 else norm
        a[k, k] -= alpha  # the Householder vector v is a[k:end, k] now
        vv = 0.0
        for r in range(k, end):
            v = a[r, k]
            vv += v * v
        for c in range(k + 1, n):
            dot = 0.0
            for r in range(k, end):
                dot += a[r, k] * a[r, c]
            f = 2.0 * dot / vv
            for r in range(k, end):
                a[r, c] = a[r, c] - f * a[r, k]
        dot = 0.0
        for r in range(k, end):
            dot += a[r, k] * y[r]
        f = 2.0 * dot / vv
        for r in range(k, end):
            y[r] = y[r] - f * a[r, k]
        a[k, k] = alpha
    for c in range(n - 1, -1, -1):
        acc = y[c]
        for cc in range(c + 1, n):
            acc -= a[c, cc] * step[cc]
        step[c] = acc / a[c, c]
