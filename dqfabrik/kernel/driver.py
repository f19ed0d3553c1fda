"""The solve loop around the methods: start, iterate, stop, restart (the paper's post-iteration
and the gaps around it), for one target; and the loop over many targets.

Gaps in the paper, closed here:

* **Stopping.** A target already within tolerance gets 0 iterations. An iteration's *score*
  is the larger of position error over ``tol`` and orientation error over its tolerance (as
  ``|sin(angle/2)|`` against ``sin(tol/2)``: no trigonometry); 1 or less has converged.
* **Stalls and singular configurations.** An attempt (or its refine phase) that has not
  improved its best score by 1 % for ``patience`` iterations has stalled. Near the base and
  at full stretch the one-joint aims degrade but never divide by zero (:func:`~.joints.aim`),
  and this rule ends what does not progress.
* **Restarts.** A stalled target restarts from a random configuration inside the limits (as
  TRAC-IK does), drawn from the seed and the target's own bits only (:mod:`.random`), so that
  a batch gives each target its own ``solve``'s answer, up to ``max_attempts`` and the budget.
* **Unreachable targets.** A target farther from the first joint than the summed link
  lengths gets one attempt only (the arm stretches toward it). The answer is always the best
  configuration over all attempts, so an unreachable target ends as close as the arm got,
  with finite errors and ``converged`` false.
* **Refine** (optional, beyond the paper): takes over an attempt once the score is under
  ``refine_near``, after ``slow_patience`` iterations that each kept more than ``slow_ratio``
  of the score, or at a stall (:mod:`.refine`).
"""

from __future__ import annotations

import math

import numpy as np

from ._compile import kernel, prange
from .algebra import fk, pose_errors, translation
from .ccd import ccd_sweep
from .fabrik import fabrik_iteration
from .joints import angle_of, clamp, pair_of
from .layout import SCRATCH_ELEMENTS, Scratch, TraceCtx, element_views
from .random import target_key, uniform
from .refine import pseudo_inverse_step, refine_step, transpose_step
from .targets import OK, parse_target
from .trace import REFINE, RESTART, START, STEP, set_damping, step_row

FABRIK, CCD, DLS, PSEUDO_INVERSE, JACOBIAN_TRANSPOSE = 0, 1, 2, 3, 4
"""Method codes (:class:`dqfabrik.options.Method` in order)."""


def _plain_scratch(ws: Scratch) -> Scratch:
    return element_views(ws, SCRATCH_ELEMENTS)


@kernel(alloc=True, plain=_plain_scratch)
def scratch(n):
    """The arrays one solve of an ``n``-joint chain works in: views of one zeroed buffer per
    type (four allocations, not 33: a single solve's call makes them). In plain Python the
    arrays read element by element come as memoryviews (:func:`.layout.element_views`)."""
    f = np.zeros(4 * 8 * (n + 1) + 4 * 8 + 3 * 9 + 3 * 3 * (n + 8) + 3 * n + 3 * 12 + 6
                 + 2 * 6 * n + 6 + (6 + n) * (n + 1) + n + 8)  # fmt: skip
    c = np.zeros(3 * n, dtype=np.complex128)
    ints = np.zeros(n + 11, dtype=np.int64)
    ident = f[4 * 8 * (n + 1) + 8 : 4 * 8 * (n + 1) + 16]
    ident[0] = 1.0
    o = 0
    frames, o = rows_of(f, o, n + 1, 8)
    shape, o = rows_of(f, o, n + 1, 8)
    rowf, o = rows_of(f, o, n + 1, 8)
    trial_frames, o = rows_of(f, o, n + 1, 8)
    base, o = f[o : o + 8], o + 8
    o += 8  # ident
    tmp, o = f[o : o + 8], o + 8
    conj, o = f[o : o + 8], o + 8
    m, o = rows_of(f, o, 3, 3)
    old, o = rows_of(f, o, n + 8, 3)
    pts, o = rows_of(f, o, n + 8, 3)
    goal, o = rows_of(f, o, n + 8, 3)
    axes_b, o = rows_of(f, o, n, 3)
    have, o = rows_of(f, o, 4, 3)
    want, o = rows_of(f, o, 4, 3)
    wpts, o = rows_of(f, o, 4, 3)
    vsrc, o = rows_of(f, o, 3, 3)
    vdst, o = rows_of(f, o, 3, 3)
    aim, o = rows_of(f, o, 2, 3)
    jac, o = rows_of(f, o, 6, n)
    jac2, o = rows_of(f, o, 6, n)
    res, o = f[o : o + 6], o + 6
    lin_a, o = rows_of(f, o, 6 + n, n)
    lin_y, o = f[o : o + 6 + n], o + 6 + n
    step, o = f[o : o + n], o + n
    tgt = f[o : o + 8]
    return Scratch(
        frames, shape, rowf, trial_frames, base, ident, tmp, conj, m, old, pts, goal, axes_b,
        have, want, wpts, vsrc, vdst, aim, jac, jac2, res, lin_a, lin_y, step,
        c[0:n], c[n : 2 * n], c[2 * n : 3 * n], np.zeros(n, dtype=np.bool_),
        ints[0 : n + 8], tgt, ints[n + 8 : n + 11],
    )  # fmt: skip


@kernel(alloc=True)  # it returns an array: counted (see _compile)
def rows_of(buf, offset, rows, cols):
    """A ``(rows, cols)`` view of ``buf`` from ``offset``, and the offset after it."""
    end = offset + rows * cols
    return buf[offset:end].reshape((rows, cols)), end


@kernel(inline=True)
def score_of(frames, tgt, st):
    """The larger of the position and orientation errors in tolerances (1: converged)."""
    n = frames.shape[0] - 1
    p, s = pose_errors(frames[n], tgt)
    out = p / st.tol
    if st.orientation:
        out = max(out, s / st.half_sin_tol)
    return out


@kernel
def solve_core(tb, st, raw, q0, seed, tr, qout, limout, stats, errs, ws):
    """Solve one target as given (``raw``: 3, 8 or 16 floats) from ``q0 (dof,)`` (rad, inside
    the limits: the caller checks it).

    Writes the answer's joint angles to ``qout``, its joints on a limit to ``limout``,
    ``stats`` (iterations, attempts, converged, the trace row of the answer, trace rows) and
    ``errs`` (position error in m, orientation error in rad). Returns the target's status
    (:mod:`.targets`; only ``OK`` is solved).
    """
    n = tb.axes.shape[0]
    z, best_z, frames = ws.z, ws.best_z, ws.frames
    tgt = ws.tgt
    status = parse_target(raw, tgt, ws.m)  # the target as a unit DQ, or why not
    if status != OK:
        return status
    has_ori = 1.0 if raw.shape[0] != 3 else 0.0
    rows = ws.rows
    rows[0] = rows[1] = rows[2] = 0
    tc = TraceCtx(tr, st.trace, rows, q0, tgt, has_ori, tb.lim)
    key = target_key(seed, raw)

    # The start: q0's pairs, inside the limits.
    for j in range(n):
        z[j] = clamp(pair_of(q0[j]), j, tb.lim)
    fk(z, tb.axes, tb.offsets, frames)
    sc = score_of(frames, tgt, st)
    for j in range(n):
        best_z[j] = z[j]
    best_score = attempt_best = prev_score = sc
    stall = slow = 0
    refining = False
    lam = st.refine_damping
    iters, attempts = 0, 1
    done = sc <= 1.0
    tt = translation(tgt)
    d0, d1, d2 = tt[0] - tb.shoulder[0], tt[1] - tb.shoulder[1], tt[2] - tb.shoulder[2]
    out_of_reach = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) > st.reach + st.tol
    max_attempts = 1 if out_of_reach else st.max_attempts
    answer = 0
    step_row(tc, START, frames, ws.ident, z)

    while not done and iters < st.max_iter:
        tc.rows[1] = iters + 1
        tc.rows[2] = attempts - 1
        if refining or st.method == DLS:  # one damped least-squares step
            used = lam
            lam = refine_step(z, tgt, lam, tb, st, ws)  # the next step's damping
            step_row(tc, REFINE if refining else STEP, frames, ws.ident, z)
            set_damping(tc, used)  # the row shows the damping its step used
        elif st.method == FABRIK:
            fabrik_iteration(z, tgt, tb, st, ws, tc)
        elif st.method == CCD:
            ccd_sweep(z, tgt, tb, st, ws, tc)
        else:  # the other Jacobian methods
            if st.method == PSEUDO_INVERSE:
                pseudo_inverse_step(z, tgt, tb, st, ws)
            else:
                transpose_step(z, tgt, tb, st, ws)
            step_row(tc, STEP, frames, ws.ident, z)
        iters += 1

        # Post-iteration (lines 1.53-1.56): the error, the answer so far, stalls, refine.
        sc = score_of(frames, tgt, st)
        if sc < best_score:
            best_score = sc
            for j in range(n):
                best_z[j] = z[j]
            answer = tc.rows[0] - 1
        done = sc <= 1.0
        improved = sc < 0.99 * attempt_best
        attempt_best = min(attempt_best, sc)
        stall = 0 if improved else stall + 1
        slow = slow + 1 if sc > st.slow_ratio * prev_score else 0
        prev_score = sc
        if st.refine and st.method <= CCD and not refining and not done:
            if sc < st.refine_near or slow >= st.slow_patience or stall >= st.patience:
                refining = True
                lam = st.refine_damping
                stall = 0
                attempt_best = sc

        if stall >= st.patience and not done:
            if attempts < max_attempts and iters < st.max_iter:
                for j in range(n):  # a restart: seeded, inside the limits
                    u = uniform(key, attempts * n + j)
                    z[j] = clamp(pair_of(tb.samp[j, 0] + (tb.samp[j, 1] - tb.samp[j, 0]) * u),
                                 j, tb.lim)  # fmt: skip
                fk(z, tb.axes, tb.offsets, frames)
                sc = score_of(frames, tgt, st)
                attempts += 1
                refining = False
                stall = slow = 0
                attempt_best = prev_score = sc
                tc.rows[1] = iters
                tc.rows[2] = attempts - 1
                step_row(tc, RESTART, frames, ws.ident, z)
            else:
                done = True

    # The answer: the best configuration over all attempts.
    fk(best_z, tb.axes, tb.offsets, frames)
    pos, half_sin = pose_errors(frames[n], tgt)
    for j in range(n):
        qout[j] = angle_of(best_z[j], j, q0[j], tb.lim)
        limout[j] = on_limit(best_z[j], j, tb.lim)
    stats[0] = iters
    stats[1] = attempts
    stats[2] = 1 if score_of(frames, tgt, st) <= 1.0 else 0
    stats[3] = answer
    stats[4] = tc.rows[0]
    errs[0] = pos
    errs[1] = 2.0 * math.asin(min(max(half_sin, 0.0), 1.0)) * has_ori
    return OK


@kernel
def on_limit(zj, j, lim):
    """Whether joint ``j`` is on (within 1e-9 of) one of its limits."""
    r = zj.real * lim[j, 1] + zj.imag * lim[j, 2]
    return lim[j, 0] > 0.5 and abs(r) <= lim[j, 3] + 1e-9


@kernel(entry=True)
def solve_one(tb, st, raw, q0, seed, tr, qout, limout, stats, errs):
    """One target (``solve``): see :func:`solve_core`."""
    return solve_core(tb, st, raw, q0, seed, tr, qout, limout, stats, errs, scratch(q0.shape[0]))


@kernel(entry=True, parallel=True)
def solve_many(tb, st, raw, q0, seed, tr, qout, limout, stats, errs, status, parts):
    """Every target (``solve_batch``), in ``parts`` runs of consecutive targets (in parallel
    when compiled: numba gives each thread a few runs); ``status (N,)`` gets each target's
    status. ``tr``: an empty trace (none is kept)."""
    n_targets = raw.shape[0]
    size = (n_targets + parts - 1) // parts
    for c in prange(parts):
        solve_run(tb, st, raw, q0, seed, tr, qout, limout, stats, errs, status,
                  scratch(q0.shape[1]), c * size, min((c + 1) * size, n_targets))  # fmt: skip


@kernel
def solve_run(tb, st, raw, q0, seed, tr, qout, limout, stats, errs, status, ws, lo, hi):
    """Targets ``lo..hi`` one after the other, in one scratch ``ws``. A function of its own,
    compiled without reference counting (see :mod:`._compile`): the rows it hands
    :func:`solve_core` are views of arrays every thread shares, and counting references to
    them from two threads at once made the cores wait for each other."""
    for i in range(lo, hi):
        status[i] = solve_core(
            tb, st, raw[i], q0[i], seed, tr, qout[i], limout[i], stats[i], errs[i], ws
        )
