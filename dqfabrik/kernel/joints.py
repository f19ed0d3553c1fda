"""One joint's move: the aim about its axis (eq. 5, 19, 22-24), its limits (eq. 32-33), and
the turn of the points it carries.

A joint's angle ``theta`` is kept as its half-angle pair ``z = cos(theta/2) + i sin(theta/2)``
(the scalar and axis parts of eq. 15), so that aiming, clamping and turning need no
trigonometric function.
"""

from __future__ import annotations

import math

from ._compile import kernel

AIM_REL = 1e-9
"""An aim whose sums are under this fraction of the points' sizes carries no information."""


@kernel
def aim(o0, o1, o2, a0, a1, a2, src, dst, lo, hi):
    """The half-angle pair of the turn about the axis line (origin ``o``, unit axis ``a``)
    that best carries rows ``lo..hi`` of ``src`` onto the same rows of ``dst``.

    It maximises ``sum_k (R p_k') . d_k'`` where ``p``, ``d`` are the points relative to the
    origin and ``'`` is the part perpendicular to the axis: the plane projection of eq. (19)
    and (23). With one point this is eq. (24), the rotation from the first line vector to the
    second, ``[u . v, u x v]`` (eq. 5), normalised; with several it is its least-squares
    generalisation, which the calibration run found a literal eq. (24) needs on real arms
    (the next joint's origin often lies on the current axis, or beside it).

    All the sums come from ``M = sum_k p_k d_k^T``: ``sum p'.d' = tr M - a^T M a`` (the
    cosine part) and ``sum a . (p' x d') = a . vee(M - M^T)`` (the sine part), so the
    projections need not be formed.

    Gaps in the paper, closed here: eq. (24) is not normalised (the pair is divided by its
    length); a zero-length or on-axis line vector has no direction in the plane (it adds
    nothing to the sums); and when no point carries information (the sums are under
    ``AIM_REL`` of the points' sizes, or zero), or the line vectors are exactly antiparallel
    with nothing else to decide, the joint keeps its angle: the identity.
    """
    m00 = m01 = m02 = m10 = m11 = m12 = m20 = m21 = m22 = 0.0
    pp = dd = 0.0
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
        pp += p0 * p0 + p1 * p1 + p2 * p2
        dd += d0 * d0 + d1 * d1 + d2 * d2
    ma0 = m00 * a0 + m01 * a1 + m02 * a2
    ma1 = m10 * a0 + m11 * a1 + m12 * a2
    ma2 = m20 * a0 + m21 * a1 + m22 * a2
    c = m00 + m11 + m22 - (a0 * ma0 + a1 * ma1 + a2 * ma2)  # |.| cos(angle)
    s = a0 * (m12 - m21) + a1 * (m20 - m02) + a2 * (m01 - m10)  # |.| sin(angle)
    return half_angle(c, s, math.sqrt(pp * dd))


@kernel
def half_angle(c, s, size):
    """The unit pair of half the angle of ``(c, s)``, or the identity when ``(c, s)`` is
    under ``AIM_REL * size`` (no information). Square roots only: the same bits compiled
    and in plain Python."""
    r = math.sqrt(c * c + s * s)
    if r <= 1e-300 or r <= AIM_REL * size:
        return complex(1.0, 0.0)
    # cos(a/2) = sqrt((1 + cos a) / 2); sin(a/2) = sin a / (2 cos(a/2)), or from the other
    # side when cos(a/2) is small (a near pi): sin(a/2) = sqrt((1 - cos a) / 2).
    cos_a = c / r
    if cos_a > -0.5:
        h0 = math.sqrt(0.5 * (1.0 + cos_a))
        return complex(h0, 0.5 * (s / r) / h0)
    # Exactly antiparallel line vectors (s = +-0, a gap in the paper): a half turn, to the
    # side of the sign of s's zero, as the principal square root of c + i s takes it.
    h1 = math.copysign(math.sqrt(0.5 * (1.0 - cos_a)), s)
    return complex(0.5 * (s / r) / h1, h1)


@kernel
def cmul(a, b):
    """The product of two complex numbers (half-angle pairs compose by it)."""
    ar, ai, br, bi = float(a.real), float(a.imag), float(b.real), float(b.imag)  # see fk
    return complex(ar * br - ai * bi, ar * bi + ai * br)


@kernel
def cconj(a):
    """The conjugate pair: the opposite turn."""
    return complex(a.real, -a.imag)


@kernel
def offset_from_mid(zj, j, lim):
    """Joint ``j``'s pair relative to the middle of its range, with a non-negative real part."""
    r = cmul(zj, complex(lim[j, 1], -lim[j, 2]))
    if r.real < 0:
        return complex(-r.real, -r.imag)
    return r


@kernel
def clamp(zj, j, lim):
    """Joint ``j``'s pair ``zj`` moved inside its limits.

    An angle lies inside a range under a full turn exactly when its offset from the range's
    middle, as a pair with non-negative real part, has a real part at least the cosine of a
    quarter of the range (``lim[j, 3]``). Gap in the paper: eq. (32)-(33) clamp the relative
    rotation between neighbouring frames, which is not a rotation about one axis when the
    neighbours' axes differ; the joint's own angle is clamped instead, to the nearer limit.
    """
    r = offset_from_mid(zj, j, lim)
    mid = complex(lim[j, 1], lim[j, 2])
    if lim[j, 0] > 0.5 and r.real < lim[j, 3]:
        return cmul(complex(lim[j, 3], math.copysign(lim[j, 4], r.imag)), mid)
    return cmul(r, mid)


@kernel
def limit_side(zj, j, lim):
    """+1 if joint ``j`` is on (within 1e-9 of) its upper limit, -1 on its lower, else 0."""
    r = offset_from_mid(zj, j, lim)
    if lim[j, 0] > 0.5 and r.real <= lim[j, 3] + 1e-9:
        return 1.0 if r.imag > 0 else (-1.0 if r.imag < 0 else 0.0)
    return 0.0


@kernel
def angle_of(zj, j, near, lim):
    """Joint ``j``'s angle (rad) from its pair (one ``atan2``, for reporting only).

    A joint with a range under a full turn gets the angle inside it; the others get the
    representative ``q + 2 pi k`` nearest ``near`` (the start), moved inside a finite range
    of a full turn or more (UR-style +-2 pi joints).
    """
    r = offset_from_mid(zj, j, lim)
    q = lim[j, 5] + 2.0 * math.atan2(r.imag, r.real)
    lower, upper = lim[j, 6], lim[j, 7]
    if lim[j, 0] > 0.5:
        return min(max(q, lower), upper)
    two_pi = 2.0 * math.pi
    w = q + two_pi * math.floor((near - q) / two_pi + 0.5)
    if w < lower:
        w = w + two_pi * math.ceil((lower - w) / two_pi)
    if w > upper:
        w = w - two_pi * math.ceil((w - upper) / two_pi)
    return w


@kernel
def pair_of(q):
    """The half-angle pair of the angle ``q`` (rad): only where a start pose is given."""
    return complex(math.cos(0.5 * q), math.sin(0.5 * q))


@kernel
def turn_angle(h):
    """The angle (rad, in [-pi, pi]) of the turn with pair ``h``, for the trace."""
    if h.real < 0:
        h = complex(-h.real, -h.imag)
    return 2.0 * math.atan2(h.imag, h.real)


@kernel
def turn_matrix(a0, a1, a2, h, m):
    """``m (3, 3)``: the rotation by the pair ``h`` about the unit axis ``a``.

    The real part ``[h0, h1 a]`` of the zero-pitch screw DQ about the joint's axis line, as a
    matrix (products only), so that one matrix turns all the points a joint carries.
    """
    hr, hi = h.real, h.imag
    c = hr * hr - hi * hi
    s = 2.0 * hr * hi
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


@kernel
def turn_rows(m, o0, o1, o2, pts, lo, hi):
    """Rows ``lo..hi`` of ``pts`` turned by ``m`` about the point ``o``: ``o + m (p - o)``."""
    m00, m01, m02 = m[0, 0], m[0, 1], m[0, 2]
    m10, m11, m12 = m[1, 0], m[1, 1], m[1, 2]
    m20, m21, m22 = m[2, 0], m[2, 1], m[2, 2]
    for k in range(lo, hi):
        p0, p1, p2 = pts[k, 0] - o0, pts[k, 1] - o1, pts[k, 2] - o2
        pts[k, 0] = p0 * m00 + p1 * m01 + p2 * m02 + o0
        pts[k, 1] = p0 * m10 + p1 * m11 + p2 * m12 + o1
        pts[k, 2] = p0 * m20 + p1 * m21 + p2 * m22 + o2


@kernel
def turn_vecs(m, vecs, lo, hi):
    """Rows ``lo..hi`` of ``vecs`` turned by ``m``."""
    turn_rows(m, 0.0, 0.0, 0.0, vecs, lo, hi)


@kernel
def turn_joint(z, j, rho, lim):
    """Joint ``j`` turned by the pair ``rho`` (eq. 29, ``q_j' = q_j lambda``) and clamped to
    its limits; returns the turn it really made, ``new * conj(old)``."""
    new = clamp(cmul(z[j], rho), j, lim)
    turn = cmul(new, cconj(z[j]))
    z[j] = new
    return turn
