"""The compiled single-target solver: numba kernels that do what :mod:`dqfabrik.solver` does.

Imported only by :mod:`dqfabrik._fast` (never at ``import dqfabrik``: numba costs 0.2-0.3 s to
import and a cold compile takes 10-40 s). The numpy code in ``solver``, ``fabrik``, ``ccd``,
``refine`` and ``_kernels`` is the reference: every function here is a plain-loop transcription
of one of them for a single target (same formulas, same order of steps, same stopping and
restart rules), and ``tests/test_jit.py`` checks target by target that both give the same
iterations, attempts, convergence, joint angles (1e-9 rad) and trace rows. Floating-point
results differ from numpy's in the last bits (sums in another order), nothing more.

Every option is a runtime value (the ``iopt``/``fopt`` arrays), so one compile serves all
options; the signatures are explicit, so a call with other types raises ``TypeError`` (the
caller then uses numpy) instead of compiling.

Packed constants of a (chain, options) pair (built by ``_fast.Pack``):

* ``axes (dof, 3)``, ``offsets (dof + 1, 8)``: the chain.
* ``lim (dof, 8)``: limited, mid (re, im), cos_half, sin_half, mid_angle, lower, upper
  (:class:`~dqfabrik._kernels.Limits`).
* ``samp (dof, 2)``: the restart sampling range.
* ``passes (P, dof + 1)``: each pass's joint count, then its joints.
* ``wrist (W,)``: Algorithm 2's joints.
* ``fopt``: scale, tol, half_sin_tol, reach, shoulder (3), aim_rel, min_damping, residual_damping,
  accept_margin.
* ``iopt``: method (0 FABRIK, 1 CCD), orientation, fold_orientation, refine, max_iter,
  max_attempts, patience, slow_patience.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from numba import njit, prange

# Stage codes of trace rows (``_fast.STAGES`` names them).
START, FORWARD, BACKWARD, ORIENT, FORWARD_POSE, BACKWARD_POSE, SWEEP, REFINE, RESTART = range(9)

# Statuses: 0 solved; otherwise the input is refused and the numpy path says why.
OK, BAD_TARGET, BAD_Q0 = 0, 1, 2

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_ONE = np.uint64(1)

SLOW_RATIO = 0.8
REFINE_NEAR = 20.0
REFINE_DAMPING = 0.05

_opts = dict(cache=True, nogil=True, error_model="numpy", boundscheck=False)


# ------------------------------------------------------------------------- random (splitmix64)


@njit(**_opts)
def mix(x):
    """The splitmix64 finaliser (as :func:`dqfabrik._random._mix`)."""
    x = x ^ (x >> _S30)
    x = x * _M1
    x = x ^ (x >> _S27)
    x = x * _M2
    return x ^ (x >> _S31)


@njit(**_opts)
def target_key(seed, raw):
    """The restart key of one target as given (``_random.target_keys``)."""
    bits = raw.view(np.uint64)
    h = mix(seed + _GOLDEN)
    for i in range(bits.shape[0]):
        h = mix((h ^ bits[i]) + _GOLDEN)
    return h


@njit(**_opts)
def uniform(key, k):
    """Sample ``k`` of ``key`` in [0, 1) (``_random.uniforms``)."""
    x = mix(key + (np.uint64(k) + _ONE) * _GOLDEN)
    return float(x >> _S11) * (2.0**-53)


# ------------------------------------------------------------------------- algebra, one pose


@njit(**_opts)
def qmul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


@njit(**_opts)
def dqmul(a, b, out):
    """``out = a (.) b`` for ``(8,)`` DQs (eq. 7); ``out`` may not alias ``a`` or ``b``."""
    r = qmul(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3])
    d1 = qmul(a[0], a[1], a[2], a[3], b[4], b[5], b[6], b[7])
    d2 = qmul(a[4], a[5], a[6], a[7], b[0], b[1], b[2], b[3])
    for k in range(4):
        out[k] = r[k]
        out[4 + k] = d1[k] + d2[k]


@njit(**_opts)
def translation(a):
    """``2 q_d q_r*`` (eq. 16) of a unit DQ ``(8,)``, as a 3-tuple."""
    t = qmul(a[4], a[5], a[6], a[7], a[0], -a[1], -a[2], -a[3])
    return 2.0 * t[1], 2.0 * t[2], 2.0 * t[3]


@njit(**_opts)
def cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(**_opts)
def qrotate(w, u0, u1, u2, v0, v1, v2):
    """Rotate ``v`` by the unit quaternion ``(w, u)``."""
    t0, t1, t2 = cross(u0, u1, u2, v0, v1, v2)
    t0, t1, t2 = 2.0 * t0, 2.0 * t1, 2.0 * t2
    c0, c1, c2 = cross(u0, u1, u2, t0, t1, t2)
    return v0 + w * t0 + c0, v1 + w * t1 + c1, v2 + w * t2 + c2


@njit(**_opts)
def quat_matrix(q, m):
    """Rotation matrix ``m (3, 3)`` of the unit quaternion ``q[:4]``."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    m[0, 0] = 1 - 2 * (y * y + z * z)
    m[0, 1] = 2 * (x * y - w * z)
    m[0, 2] = 2 * (x * z + w * y)
    m[1, 0] = 2 * (x * y + w * z)
    m[1, 1] = 1 - 2 * (x * x + z * z)
    m[1, 2] = 2 * (y * z - w * x)
    m[2, 0] = 2 * (x * z - w * y)
    m[2, 1] = 2 * (y * z + w * x)
    m[2, 2] = 1 - 2 * (x * x + y * y)


@njit(**_opts)
def fk(z, axes, offsets, frames):
    """Joint frames and tip ``frames (dof + 1, 8)`` from half-angle pairs (``Chain``'s FK)."""
    n = z.shape[0]
    for j in range(n):
        r0 = z[j].real
        s = z[j].imag
        r1, r2, r3 = s * axes[j, 0], s * axes[j, 1], s * axes[j, 2]
        o = offsets[j]
        b0, b1, b2, b3 = qmul(o[0], o[1], o[2], o[3], r0, r1, r2, r3)
        b4, b5, b6, b7 = qmul(o[4], o[5], o[6], o[7], r0, r1, r2, r3)
        out = frames[j]
        if j == 0:
            out[0], out[1], out[2], out[3] = b0, b1, b2, b3
            out[4], out[5], out[6], out[7] = b4, b5, b6, b7
        else:
            a = frames[j - 1]
            r = qmul(a[0], a[1], a[2], a[3], b0, b1, b2, b3)
            d1 = qmul(a[0], a[1], a[2], a[3], b4, b5, b6, b7)
            d2 = qmul(a[4], a[5], a[6], a[7], b0, b1, b2, b3)
            for k in range(4):
                out[k] = r[k]
                out[4 + k] = d1[k] + d2[k]
    dqmul(frames[n - 1], offsets[n], frames[n])


@njit(**_opts)
def pose_errors(tip, tgt):
    """Position error (m) and ``|sin(angle / 2)|`` of the orientation error."""
    a = translation(tip)
    b = translation(tgt)
    pos = math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)
    r = qmul(tip[0], -tip[1], -tip[2], -tip[3], tgt[0], tgt[1], tgt[2], tgt[3])
    return pos, math.sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3])


@njit(**_opts)
def frame_points(pose, scale, out, row, m):
    """Origin and three axis points of ``pose`` into ``out[row : row + 4]``."""
    t = translation(pose)
    quat_matrix(pose, m)
    for i in range(3):
        out[row, i] = t[i]
    for k in range(3):
        for i in range(3):
            out[row + 1 + k, i] = t[i] + scale * m[i, k]


@njit(**_opts)
def points(frames, axes, scale, pts, axes_b, m):
    """``Context.points``: base frame points, joint origins, tip and its axis points; axes."""
    n = axes.shape[0]
    for i in range(4):
        for k in range(3):
            pts[i, k] = 0.0
    pts[1, 0] = scale
    pts[2, 1] = scale
    pts[3, 2] = scale
    for j in range(n + 1):
        t = translation(frames[j])
        pts[4 + j, 0] = t[0]
        pts[4 + j, 1] = t[1]
        pts[4 + j, 2] = t[2]
    quat_matrix(frames[n], m)
    for k in range(3):
        for i in range(3):
            pts[5 + n + k, i] = pts[4 + n, i] + scale * m[i, k]
    for j in range(n):
        f = frames[j]
        v = qrotate(f[0], f[1], f[2], f[3], axes[j, 0], axes[j, 1], axes[j, 2])
        axes_b[j, 0] = v[0]
        axes_b[j, 1] = v[1]
        axes_b[j, 2] = v[2]


# ------------------------------------------------------------------------------ joint moves


@njit(**_opts)
def aim(o0, o1, o2, a0, a1, a2, src, dst, lo, hi, rel):
    """``_kernels.aim`` for rows ``lo..hi`` of ``src``/``dst``: the half-angle pair about the
    axis line (origin ``o``, unit axis ``a``) that best carries ``src`` onto ``dst``."""
    m00 = m01 = m02 = m10 = m11 = m12 = m20 = m21 = m22 = 0.0
    size = 0.0
    for k in range(lo, hi):
        p0, p1, p2 = src[k, 0] - o0, src[k, 1] - o1, src[k, 2] - o2
        d0, d1, d2 = dst[k, 0] - o0, dst[k, 1] - o1, dst[k, 2] - o2
        m00 += p0 * d0
        m01 += p0 * d1
        m02 += p0 * d2
        m10 += p1 * d0
        m11 += p1 * d1
        m12 += p1 * d2
        m20 += p2 * d0
        m21 += p2 * d1
        m22 += p2 * d2
        size += math.sqrt((p0 * p0 + p1 * p1 + p2 * p2) * (d0 * d0 + d1 * d1 + d2 * d2))
    ma0 = m00 * a0 + m01 * a1 + m02 * a2
    ma1 = m10 * a0 + m11 * a1 + m12 * a2
    ma2 = m20 * a0 + m21 * a1 + m22 * a2
    c = m00 + m11 + m22 - (a0 * ma0 + a1 * ma1 + a2 * ma2)
    s = a0 * (m12 - m21) + a1 * (m20 - m02) + a2 * (m01 - m10)
    h = cmath.sqrt(complex(c, s))
    r = abs(h)
    if r > 1e-30 and math.hypot(c, s) > rel * size:
        return h / r
    return complex(1.0, 0.0)


@njit(**_opts)
def clamp(zj, j, lim):
    """``Limits.clamp`` for one joint."""
    mid = complex(lim[j, 1], lim[j, 2])
    r = zj * mid.conjugate()
    if r.real < 0:
        r = -r
    if lim[j, 0] > 0.5 and r.real < lim[j, 3]:
        return complex(lim[j, 3], math.copysign(lim[j, 4], r.imag)) * mid
    return r * mid


@njit(**_opts)
def turn_matrix(a0, a1, a2, h, m):
    """``_kernels.turn_matrix``: rotation ``m (3, 3)`` by pair ``h`` about unit axis ``a``."""
    c = h.real * h.real - h.imag * h.imag
    s = 2.0 * h.real * h.imag
    k = 1.0 - c
    m[0, 0] = c + k * a0 * a0
    m[0, 1] = -s * a2 + k * a0 * a1
    m[0, 2] = s * a1 + k * a0 * a2
    m[1, 0] = s * a2 + k * a1 * a0
    m[1, 1] = c + k * a1 * a1
    m[1, 2] = -s * a0 + k * a1 * a2
    m[2, 0] = -s * a1 + k * a2 * a0
    m[2, 1] = s * a0 + k * a2 * a1
    m[2, 2] = c + k * a2 * a2


@njit(**_opts)
def turn_rows(m, o0, o1, o2, pts, lo, hi):
    """Rows ``lo..hi`` of ``pts`` turned by ``m`` about the point ``o``."""
    for k in range(lo, hi):
        p0, p1, p2 = pts[k, 0] - o0, pts[k, 1] - o1, pts[k, 2] - o2
        pts[k, 0] = p0 * m[0, 0] + p1 * m[0, 1] + p2 * m[0, 2] + o0
        pts[k, 1] = p0 * m[1, 0] + p1 * m[1, 1] + p2 * m[1, 2] + o1
        pts[k, 2] = p0 * m[2, 0] + p1 * m[2, 1] + p2 * m[2, 2] + o2


@njit(**_opts)
def turn_vecs(m, vecs, lo, hi):
    """Rows ``lo..hi`` of ``vecs`` turned by ``m``."""
    for k in range(lo, hi):
        p0, p1, p2 = vecs[k, 0], vecs[k, 1], vecs[k, 2]
        vecs[k, 0] = p0 * m[0, 0] + p1 * m[0, 1] + p2 * m[0, 2]
        vecs[k, 1] = p0 * m[1, 0] + p1 * m[1, 1] + p2 * m[1, 2]
        vecs[k, 2] = p0 * m[2, 0] + p1 * m[2, 1] + p2 * m[2, 2]


# ------------------------------------------------------------------------------ the solver


@njit(**_opts)
def angle_of(zj, j, near, lim):
    """``Limits.angles`` for one joint."""
    mid = complex(lim[j, 1], lim[j, 2])
    r = zj * mid.conjugate()
    if r.real < 0:
        r = -r
    q = lim[j, 5] + 2.0 * math.atan2(r.imag, r.real)
    lower, upper = lim[j, 6], lim[j, 7]
    if lim[j, 0] > 0.5:
        return min(max(q, lower), upper)
    two_pi = 2.0 * np.pi
    w = q + two_pi * np.rint((near - q) / two_pi)
    if w < lower:
        w = w + two_pi * math.ceil((lower - w) / two_pi)
    if w > upper:
        w = w - two_pi * math.ceil((w - upper) / two_pi)
    return w


@njit(**_opts)
def parse_target(raw, tgt, m):
    """The target as given (3, 8 or 16 floats) into the unit DQ ``tgt``; a status."""
    size = raw.shape[0]
    for i in range(size):
        if not np.isfinite(raw[i]):
            return BAD_TARGET
    if size == 3:
        tgt[:] = 0.0
        tgt[0] = 1.0
        for i in range(3):
            tgt[5 + i] = 0.5 * raw[i]
    elif size == 8:
        nr = math.sqrt(raw[0] ** 2 + raw[1] ** 2 + raw[2] ** 2 + raw[3] ** 2)
        dot = raw[0] * raw[4] + raw[1] * raw[5] + raw[2] * raw[6] + raw[3] * raw[7]
        if abs(nr - 1.0) > 1e-6 or abs(dot) > 1e-6:
            return BAD_TARGET
        for i in range(8):
            tgt[i] = raw[i] / nr
        rd = tgt[0] * tgt[4] + tgt[1] * tgt[5] + tgt[2] * tgt[6] + tgt[3] * tgt[7]
        for i in range(4):
            tgt[4 + i] = tgt[4 + i] - rd * tgt[i]
    else:
        for i in range(3):
            for k in range(3):
                m[i, k] = raw[4 * i + k]
        err = 0.0
        for i in range(3):
            for k in range(3):
                dot = m[i, 0] * m[k, 0] + m[i, 1] * m[k, 1] + m[i, 2] * m[k, 2]
                err = max(err, abs(dot - (1.0 if i == k else 0.0)))
        det = (
            m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
            - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
            + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
        )
        last = max(abs(raw[12]), abs(raw[13]), abs(raw[14]), abs(raw[15] - 1.0))
        if err > 1e-6 or det < 0 or last > 1e-9:
            return BAD_TARGET
        # dq.quat_from_matrix: the largest of the four pivots.
        c0 = 1 + m[0, 0] + m[1, 1] + m[2, 2]
        c1 = 1 + m[0, 0] - m[1, 1] - m[2, 2]
        c2 = 1 - m[0, 0] + m[1, 1] - m[2, 2]
        c3 = 1 - m[0, 0] - m[1, 1] + m[2, 2]
        k = 0
        best = c0
        if c1 > best:
            k, best = 1, c1
        if c2 > best:
            k, best = 2, c2
        if c3 > best:
            k, best = 3, c3
        s = math.sqrt(max(best, 1e-12))
        d21 = m[2, 1] - m[1, 2]
        d02 = m[0, 2] - m[2, 0]
        d10 = m[1, 0] - m[0, 1]
        s01 = m[0, 1] + m[1, 0]
        s02 = m[0, 2] + m[2, 0]
        s12 = m[1, 2] + m[2, 1]
        ss = s * s
        if k == 0:
            q0, q1, q2, q3 = ss, d21, d02, d10
        elif k == 1:
            q0, q1, q2, q3 = d21, ss, s01, s02
        elif k == 2:
            q0, q1, q2, q3 = d02, s01, ss, s12
        else:
            q0, q1, q2, q3 = d10, s02, s12, ss
        two_s = 2 * s
        q0, q1, q2, q3 = q0 / two_s, q1 / two_s, q2 / two_s, q3 / two_s
        nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0, q1, q2, q3 = q0 / nq, q1 / nq, q2 / nq, q3 / nq
        if q0 < 0:
            q0, q1, q2, q3 = -q0, -q1, -q2, -q3
        d = qmul(0.0, raw[3], raw[7], raw[11], q0, q1, q2, q3)
        tgt[0], tgt[1], tgt[2], tgt[3] = q0, q1, q2, q3
        for i in range(4):
            tgt[4 + i] = 0.5 * d[i]
    t = translation(tgt)
    if max(abs(t[0]), abs(t[1]), abs(t[2])) > 1e6:
        return BAD_TARGET
    return OK


@njit(**_opts)
def score_of(frames, tgt, fopt, orient):
    n = frames.shape[0] - 1
    p, s = pose_errors(frames[n], tgt)
    out = p / fopt[1]
    if orient:
        out = max(out, s / fopt[2])
    return out


@njit(**_opts)
def record(tr, nrow, stage, frames, base, config, it, att, z, q0, lim, tgt, has_ori):
    """Append a trace row (``solver._TraceRows.add`` and ``_finish_trace`` in one)."""
    t_frames, t_base, t_int, t_err, t_q = tr
    if nrow >= t_int.shape[0]:
        return nrow
    n = z.shape[0]
    t_frames[nrow] = frames
    t_base[nrow] = base
    t_int[nrow, 0] = it
    t_int[nrow, 1] = stage
    t_int[nrow, 2] = att
    p, s = pose_errors(frames[n], tgt)
    t_err[nrow, 0] = p
    t_err[nrow, 1] = 2.0 * math.asin(min(max(s, 0.0), 1.0)) * has_ori
    for j in range(n):
        t_q[nrow, j] = angle_of(z[j], j, q0[j], lim) if config else np.nan
    return nrow + 1


@njit(**_opts)
def damped_step(jac, res, lam, rows, n, a, y, step):
    """``J^T (J J^T + lam^2 I)^-1 res`` as the least-squares solution of
    ``[J; lam I] x = [res; 0]`` by Householder QR (``refine._damped_step``)."""
    size = rows + n
    for r in range(size):
        for c in range(n):
            if r < rows:
                a[r, c] = jac[r, c]
            else:
                a[r, c] = lam if r - rows == c else 0.0
        y[r] = res[r] if r < rows else 0.0
    for k in range(n):
        norm = 0.0
        for r in range(k, size):
            norm += a[r, k] * a[r, k]
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[k, k] >= 0 else norm
        a[k, k] -= alpha  # the Householder vector v is a[k:, k] now
        vv = 0.0
        for r in range(k, size):
            vv += a[r, k] * a[r, k]
        for c in range(k + 1, n):
            dot = 0.0
            for r in range(k, size):
                dot += a[r, k] * a[r, c]
            f = 2.0 * dot / vv
            for r in range(k, size):
                a[r, c] -= f * a[r, k]
        dot = 0.0
        for r in range(k, size):
            dot += a[r, k] * y[r]
        f = 2.0 * dot / vv
        for r in range(k, size):
            y[r] -= f * a[r, k]
        a[k, k] = alpha
    for c in range(n - 1, -1, -1):
        acc = y[c]
        for cc in range(c + 1, n):
            acc -= a[c, cc] * step[cc]
        step[c] = acc / a[c, c]


@njit(**_opts)
def weighted_cost(frames, tgt, scale, orient):
    n = frames.shape[0] - 1
    p, s = pose_errors(frames[n], tgt)
    cost = p * p
    if orient:
        cost = cost + (2.0 * scale * s) ** 2
    return cost


@njit(**_opts)
def solve_core(
    axes, offsets, lim, samp, passes, wrist, fopt, iopt,
    raw, q0, seed, trace, tr, qout, limout, stats, errs, ws,
):  # fmt: skip
    """Solve one target; returns the number of trace rows written (``-1 - status`` if the
    input is refused). ``qout``, ``limout`` ``(dof,)``; ``stats``: iterations, attempts,
    converged, answer row; ``errs``: position and orientation error."""
    n = axes.shape[0]
    method, orient, fold, refine = iopt[0], iopt[1] != 0, iopt[2] != 0, iopt[3] != 0
    max_iter, max_attempts, patience, slow_patience = iopt[4], iopt[5], iopt[6], iopt[7]
    scale, tol, reach, rel = fopt[0], fopt[1], fopt[3], fopt[7]
    has_ori = 1.0 if raw.shape[0] != 3 else 0.0
    folded = orient and fold

    # Scratch: carved out of the workspace (solve_many gives each thread one), no allocation.
    wsf, wsc, wsb = ws
    f8 = (n + 1) * 8
    p3 = (n + 8) * 3
    o = 0
    frames = wsf[o : o + f8].reshape((n + 1, 8))
    o += f8
    shape = wsf[o : o + f8].reshape((n + 1, 8))
    o += f8
    rowf = wsf[o : o + f8].reshape((n + 1, 8))
    o += f8
    trial_frames = wsf[o : o + f8].reshape((n + 1, 8))
    o += f8
    tgt = wsf[o : o + 8]
    base = wsf[o + 8 : o + 16]
    ident = wsf[o + 16 : o + 24]
    tmp = wsf[o + 24 : o + 32]
    conj_tip = wsf[o + 32 : o + 40]
    o += 40
    m = wsf[o : o + 9].reshape((3, 3))
    o += 9
    old = wsf[o : o + p3].reshape((n + 8, 3))
    o += p3
    pts = wsf[o : o + p3].reshape((n + 8, 3))
    o += p3
    goal = wsf[o : o + p3].reshape((n + 8, 3))
    o += p3
    axes_b = wsf[o : o + 3 * n].reshape((n, 3))
    o += 3 * n
    have = wsf[o : o + 12].reshape((4, 3))
    want = wsf[o + 12 : o + 24].reshape((4, 3))
    wpts = wsf[o + 24 : o + 36].reshape((4, 3))
    o += 36
    jac = wsf[o : o + 6 * n].reshape((6, n))
    o += 6 * n
    jac2 = wsf[o : o + 6 * n].reshape((6, n))
    o += 6 * n
    res = wsf[o : o + 6]
    o += 6
    lin_a = wsf[o : o + (6 + n) * n].reshape((6 + n, n))
    o += (6 + n) * n
    lin_y = wsf[o : o + 6 + n]
    o += 6 + n
    step = wsf[o : o + n]
    z = wsc[0:n]
    trial = wsc[n : 2 * n]
    best_z = wsc[2 * n : 3 * n]
    blocked = wsb[0:n]
    ident[:] = 0.0
    ident[0] = 1.0

    status = parse_target(raw, tgt, m)
    if status != OK:
        return -1 - status
    for j in range(n):
        if not np.isfinite(q0[j]) or q0[j] < lim[j, 6] - 1e-9 or q0[j] > lim[j, 7] + 1e-9:
            return -1 - BAD_Q0
    key = target_key(seed, raw)
    for j in range(n):
        z[j] = clamp(complex(math.cos(0.5 * q0[j]), math.sin(0.5 * q0[j])), j, lim)

    fk(z, axes, offsets, frames)
    sc = score_of(frames, tgt, fopt, orient)
    best_z[:] = z
    best_score = sc
    attempt_best = sc
    prev_score = sc
    stall = 0
    slow = 0
    refining = False
    lam = REFINE_DAMPING
    iters = 0
    attempts = 1
    done = sc <= 1.0
    tt = translation(tgt)
    dist = math.sqrt((tt[0] - fopt[4]) ** 2 + (tt[1] - fopt[5]) ** 2 + (tt[2] - fopt[6]) ** 2)
    far_limit = 1 if dist > reach + tol else max_attempts
    nrow = 0
    answer = 0
    if trace:
        nrow = record(tr, nrow, START, frames, ident, True, 0, 0, z, q0, lim, tgt, has_ori)

    while not done and iters < max_iter:
        it_now = iters + 1
        att_now = attempts - 1
        if not refining:
            if method == 0:
                # ---------------------------------------------------------------- FABRIK
                fk(z, axes, offsets, frames)
                for p in range(passes.shape[0]):
                    count = passes[p, 0]
                    # Stage 1 (eq. 20-27): hang the chain from the target.
                    points(frames, axes, scale, old, axes_b, m)
                    if folded:
                        for k in range(8):
                            conj_tip[k] = frames[n, k] if k == 0 or k == 4 else -frames[n, k]
                        dqmul(tgt, conj_tip, base)  # the move
                    else:
                        ft = translation(frames[n])
                        base[:] = 0.0
                        base[0] = 1.0
                        for i in range(3):
                            base[5 + i] = 0.5 * (tt[i] - ft[i])
                    mt = translation(base)
                    for r in range(n + 8):
                        v = qrotate(
                            base[0], base[1], base[2], base[3], old[r, 0], old[r, 1], old[r, 2]
                        )
                        pts[r, 0] = v[0] + mt[0]
                        pts[r, 1] = v[1] + mt[1]
                        pts[r, 2] = v[2] + mt[2]
                    for j in range(n):
                        v = qrotate(
                            base[0], base[1], base[2], base[3],
                            axes_b[j, 0], axes_b[j, 1], axes_b[j, 2],
                        )  # fmt: skip
                        axes_b[j, 0], axes_b[j, 1], axes_b[j, 2] = v[0], v[1], v[2]
                    for idx in range(count, 0, -1):
                        j = passes[p, idx]
                        o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
                        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
                        rho = aim(o0, o1, o2, a0, a1, a2, pts, old, 0, 4 + j, rel)
                        new = clamp(z[j] * rho.conjugate(), j, lim)
                        turn = new.conjugate() * z[j]
                        z[j] = new
                        turn_matrix(a0, a1, a2, turn, m)
                        turn_rows(m, o0, o1, o2, pts, 0, 4 + j)
                        turn_vecs(m, axes_b, 0, j)
                    goal[:, :] = pts
                    if trace:
                        dqmul(base, frames[n], tmp)  # the hanging tip
                        fk(z, axes, offsets, shape)
                        for k in range(8):
                            conj_tip[k] = shape[n, k] if k == 0 or k == 4 else -shape[n, k]
                        dqmul(tmp, conj_tip, base)
                        for r in range(n + 1):
                            dqmul(base, shape[r], rowf[r])
                        stage = FORWARD_POSE if folded else FORWARD
                        nrow = record(
                            tr, nrow, stage, rowf, base, False, it_now, att_now,
                            z, q0, lim, tgt, has_ori,
                        )  # fmt: skip
                    # Stage 2 (eq. 28-31): the base back in place, toward the goal points.
                    fk(z, axes, offsets, frames)
                    points(frames, axes, scale, pts, axes_b, m)
                    end = 8 + n if folded else 5 + n
                    for idx in range(1, count + 1):
                        j = passes[p, idx]
                        o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
                        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
                        rho = aim(o0, o1, o2, a0, a1, a2, pts, goal, 5 + j, end, rel)
                        new = clamp(z[j] * rho, j, lim)
                        turn = new * z[j].conjugate()
                        z[j] = new
                        turn_matrix(a0, a1, a2, turn, m)
                        turn_rows(m, o0, o1, o2, pts, 5 + j, end)
                        turn_vecs(m, axes_b, j + 1, n)
                    fk(z, axes, offsets, frames)
                    if trace:
                        stage = BACKWARD_POSE if folded else BACKWARD
                        nrow = record(
                            tr, nrow, stage, frames, ident, True, it_now, att_now,
                            z, q0, lim, tgt, has_ori,
                        )  # fmt: skip
                if orient:
                    # Algorithm 2 (eq. 34-38) on the wrist joints.
                    points(frames, axes, scale, pts, axes_b, m)
                    frame_points(tgt, scale, wpts, 0, m)
                    for k in range(3):
                        for i in range(3):
                            have[k, i] = pts[5 + n + k, i] - pts[4 + n, i]
                            want[k, i] = wpts[k + 1, i] - wpts[0, i]
                    for idx in range(wrist.shape[0]):
                        j = wrist[idx]
                        a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
                        rho = aim(0.0, 0.0, 0.0, a0, a1, a2, have, want, 0, 3, rel)
                        new = clamp(z[j] * rho, j, lim)
                        turn = new * z[j].conjugate()
                        z[j] = new
                        turn_matrix(a0, a1, a2, turn, m)
                        turn_vecs(m, have, 0, 3)
                        turn_vecs(m, axes_b, j + 1, n)
                    fk(z, axes, offsets, frames)
                    if trace:
                        nrow = record(
                            tr, nrow, ORIENT, frames, ident, True, it_now, att_now,
                            z, q0, lim, tgt, has_ori,
                        )  # fmt: skip
            else:
                # ------------------------------------------------------------------- CCD
                fk(z, axes, offsets, frames)
                points(frames, axes, scale, pts, axes_b, m)
                if orient:
                    frame_points(frames[n], scale, have, 0, m)
                    frame_points(tgt, scale, want, 0, m)
                    kk = 4
                else:
                    for i in range(3):
                        have[0, i] = pts[4 + n, i]
                        want[0, i] = tt[i]
                    kk = 1
                for j in range(n - 1, -1, -1):
                    o0, o1, o2 = pts[4 + j, 0], pts[4 + j, 1], pts[4 + j, 2]
                    a0, a1, a2 = axes_b[j, 0], axes_b[j, 1], axes_b[j, 2]
                    rho = aim(o0, o1, o2, a0, a1, a2, have, want, 0, kk, rel)
                    new = clamp(z[j] * rho, j, lim)
                    turn = new * z[j].conjugate()
                    z[j] = new
                    turn_matrix(a0, a1, a2, turn, m)
                    turn_rows(m, o0, o1, o2, have, 0, kk)
                fk(z, axes, offsets, frames)
                if trace:
                    nrow = record(
                        tr, nrow, SWEEP, frames, ident, True, it_now, att_now,
                        z, q0, lim, tgt, has_ori,
                    )  # fmt: skip
        else:
            # ------------------------------------------------------ refine (refine.dls_step)
            fk(z, axes, offsets, frames)
            cost = weighted_cost(frames, tgt, scale, orient)
            points(frames, axes, scale, pts, axes_b, m)
            tip0, tip1, tip2 = pts[4 + n, 0], pts[4 + n, 1], pts[4 + n, 2]
            for j in range(n):
                lin = cross(
                    axes_b[j, 0], axes_b[j, 1], axes_b[j, 2],
                    tip0 - pts[4 + j, 0], tip1 - pts[4 + j, 1], tip2 - pts[4 + j, 2],
                )  # fmt: skip
                for i in range(3):
                    jac[i, j] = lin[i]
                    jac[3 + i, j] = axes_b[j, i] * scale
            res[0], res[1], res[2] = tt[0] - tip0, tt[1] - tip1, tt[2] - tip2
            f = frames[n]
            rq = qmul(tgt[0], tgt[1], tgt[2], tgt[3], f[0], -f[1], -f[2], -f[3])
            sign = -1.0 if rq[0] < 0 else 1.0
            for i in range(3):
                res[3 + i] = 2.0 * sign * rq[1 + i] * scale
            rows = 6 if orient else 3
            damped_step(jac, res, lam, rows, n, lin_a, lin_y, step)
            anyb = False
            for j in range(n):
                mid = complex(lim[j, 1], lim[j, 2])
                r = z[j] * mid.conjugate()
                if r.real < 0:
                    r = -r
                side = 0.0
                if lim[j, 0] > 0.5 and r.real <= lim[j, 3] + 1e-9:
                    side = np.sign(r.imag)
                blocked[j] = side * step[j] > 0
                anyb = anyb or blocked[j]
            if anyb:
                for i in range(rows):
                    for j in range(n):
                        jac2[i, j] = 0.0 if blocked[j] else jac[i, j]
                damped_step(jac2, res, lam, rows, n, lin_a, lin_y, step)
                for j in range(n):
                    if blocked[j]:
                        step[j] = 0.0
            for j in range(n):
                st = min(max(step[j], -0.5), 0.5)
                inc = complex(1.0, 0.5 * st)
                trial[j] = clamp(z[j] * (inc / abs(inc)), j, lim)
            fk(trial, axes, offsets, trial_frames)
            if weighted_cost(trial_frames, tgt, scale, orient) < cost * (1.0 - fopt[10]):
                z[:] = trial
                frames[:, :] = trial_frames
                lam = lam * 0.3
            else:
                lam = lam * 4.0
            lam = min(max(lam, max(fopt[8], fopt[9] * math.sqrt(cost))), 1e3)
            if trace:
                nrow = record(
                    tr, nrow, REFINE, frames, ident, True, it_now, att_now,
                    z, q0, lim, tgt, has_ori,
                )  # fmt: skip
        iters += 1

        # ------------------------------------------------------ bookkeeping (solver._bookkeep)
        sc = score_of(frames, tgt, fopt, orient)
        better = sc < best_score
        if better:
            best_score = sc
            best_z[:] = z
        done = sc <= 1.0
        improved = sc < 0.99 * attempt_best
        attempt_best = min(attempt_best, sc)
        stall = 0 if improved else stall + 1
        slow = slow + 1 if sc > SLOW_RATIO * prev_score else 0
        prev_score = sc
        if refine and not refining and not done:
            if sc < REFINE_NEAR or slow >= slow_patience or stall >= patience:
                refining = True
                lam = REFINE_DAMPING
                stall = 0
                attempt_best = sc
        if trace and better:
            answer = nrow - 1

        # ------------------------------------------------------------------------ restarts
        if stall >= patience and not done:
            if attempts < far_limit and iters < max_iter:
                for j in range(n):
                    u = uniform(key, attempts * n + j)
                    q = samp[j, 0] + (samp[j, 1] - samp[j, 0]) * u
                    z[j] = clamp(complex(math.cos(0.5 * q), math.sin(0.5 * q)), j, lim)
                fk(z, axes, offsets, frames)
                sc = score_of(frames, tgt, fopt, orient)
                attempts += 1
                refining = False
                stall = 0
                slow = 0
                attempt_best = sc
                prev_score = sc
                if trace:
                    nrow = record(
                        tr, nrow, RESTART, frames, ident, True, iters, attempts - 1,
                        z, q0, lim, tgt, has_ori,
                    )  # fmt: skip
            else:
                done = True

    # ----------------------------------------------------------------------------- result
    fk(best_z, axes, offsets, frames)
    pos, half_sin = pose_errors(frames[n], tgt)
    for j in range(n):
        qout[j] = angle_of(best_z[j], j, q0[j], lim)
        mid = complex(lim[j, 1], lim[j, 2])
        r = best_z[j] * mid.conjugate()
        limout[j] = lim[j, 0] > 0.5 and abs(r.real) <= lim[j, 3] + 1e-9
    stats[0] = iters
    stats[1] = attempts
    stats[2] = 1 if score_of(frames, tgt, fopt, orient) <= 1.0 else 0
    stats[3] = answer
    errs[0] = pos
    errs[1] = 2.0 * math.asin(min(max(half_sin, 0.0), 1.0)) * has_ori
    return nrow


@njit(**_opts)
def workspace(n):
    """Scratch arrays for :func:`solve_core` on a ``n``-joint chain."""
    f8 = (n + 1) * 8
    p3 = (n + 8) * 3
    size = 4 * f8 + 40 + 9 + 3 * p3 + 3 * n + 36 + 12 * n + 6 + (6 + n) * n + 6 + n + n
    return np.empty(size), np.empty(3 * n, dtype=np.complex128), np.zeros(n, dtype=np.bool_)


_PACK = "f8[:, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], i8[:, ::1], i8[::1], f8[::1], i8[::1]"
_TRACE = "Tuple((f8[:, :, ::1], f8[:, ::1], i8[:, ::1], f8[:, ::1], f8[:, ::1]))"
CHUNK = 16  # targets per parallel work item (one workspace each)


@njit(
    f"i8({_PACK}, f8[::1], f8[::1], u8, b1, {_TRACE}, f8[::1], b1[::1], i8[::1], f8[::1])",
    **_opts,
)
def solve_one(
    axes, offsets, lim, samp, passes, wrist, fopt, iopt,
    raw, q0, seed, trace, tr, qout, limout, stats, errs,
):  # fmt: skip
    """One target (``solve``): see :func:`solve_core`."""
    return solve_core(
        axes, offsets, lim, samp, passes, wrist, fopt, iopt,
        raw, q0, seed, trace, tr, qout, limout, stats, errs, workspace(axes.shape[0]),
    )  # fmt: skip


@njit(
    f"i8({_PACK}, f8[:, ::1], f8[:, ::1], u8, f8[:, ::1], b1[:, ::1], i8[:, ::1], f8[:, ::1])",
    parallel=True,
    **_opts,
)
def solve_many(
    axes, offsets, lim, samp, passes, wrist, fopt, iopt,
    raw, q0, seed, qout, limout, stats, errs,
):  # fmt: skip
    """Every target in parallel (``solve_batch``), in chunks of ``CHUNK`` targets that share
    one workspace; returns the number of refused targets."""
    n_targets = raw.shape[0]
    n = axes.shape[0]
    n_chunks = (n_targets + CHUNK - 1) // CHUNK
    bad = np.zeros(n_chunks, dtype=np.int64)
    for c in prange(n_chunks):
        ws = workspace(n)
        tr = (
            np.empty((0, n + 1, 8)),
            np.empty((0, 8)),
            np.empty((0, 3), dtype=np.int64),
            np.empty((0, 2)),
            np.empty((0, n)),
        )
        for i in range(c * CHUNK, min((c + 1) * CHUNK, n_targets)):
            rows = solve_core(
                axes, offsets, lim, samp, passes, wrist, fopt, iopt,
                raw[i], q0[i], seed, False, tr, qout[i], limout[i], stats[i], errs[i], ws,
            )  # fmt: skip
            if rows < 0:
                bad[c] += 1
    return bad.sum()
