"""Scalar dual-quaternion algebra for one pose at a time: the paper's eq. 3, 7, 12-16.

The kernel's counterpart of :mod:`dqfabrik.dq` (which is batched numpy and serves as the
oracle in the tests: no function here calls it). Quaternions are ``[w, x, y, z]``; a dual
quaternion is an ``(8,)`` array, real part then dual part, a pose ``q_r + eps (1/2) t q_r``
(eq. 12). Functions that return a quaternion or vector return tuples of floats, so that a
compiled caller keeps them in registers.
"""

from __future__ import annotations

import math

from ._compile import kernel


@kernel
def qmul(a0, a1, a2, a3, b0, b1, b2, b3):
    """Quaternion product ``a (x) b`` (eq. 3)."""
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


@kernel
def dqmul(a, b, out):
    """``out = a (.) b`` for ``(8,)`` dual quaternions (eq. 7); ``out`` must not alias them."""
    a0, a1, a2, a3 = float(a[0]), float(a[1]), float(a[2]), float(a[3])  # see fk on float()
    a4, a5, a6, a7 = float(a[4]), float(a[5]), float(a[6]), float(a[7])
    b0, b1, b2, b3 = float(b[0]), float(b[1]), float(b[2]), float(b[3])
    b4, b5, b6, b7 = float(b[4]), float(b[5]), float(b[6]), float(b[7])
    r = qmul(a0, a1, a2, a3, b0, b1, b2, b3)
    d1 = qmul(a0, a1, a2, a3, b4, b5, b6, b7)
    d2 = qmul(a4, a5, a6, a7, b0, b1, b2, b3)
    for k in range(4):
        out[k] = r[k]
        out[4 + k] = d1[k] + d2[k]


@kernel
def dqconj(a, out):
    """``out`` = the quaternion conjugate of both parts (eq. 8): the inverse of a unit DQ."""
    out[0], out[1], out[2], out[3] = a[0], -a[1], -a[2], -a[3]
    out[4], out[5], out[6], out[7] = a[4], -a[5], -a[6], -a[7]


@kernel
def translation(a):
    """The translation ``t = 2 q_d q_r*`` (eq. 16) of a unit DQ ``(8,)``, as a 3-tuple."""
    t = qmul(float(a[4]), float(a[5]), float(a[6]), float(a[7]),
             float(a[0]), -float(a[1]), -float(a[2]), -float(a[3]))  # fmt: skip
    return 2.0 * t[1], 2.0 * t[2], 2.0 * t[3]


@kernel
def set_translation(t0, t1, t2, out):
    """``out`` = the pure translation ``[1, t/2]`` (eq. 10)."""
    out[0], out[1], out[2], out[3] = 1.0, 0.0, 0.0, 0.0
    out[4], out[5], out[6], out[7] = 0.0, 0.5 * t0, 0.5 * t1, 0.5 * t2


@kernel
def copy_rows(src, dst):
    """``dst[:] = src`` for 2-D arrays of the same shape (a loop: no error path to compile)."""
    for r in range(src.shape[0]):
        for k in range(src.shape[1]):
            dst[r, k] = src[r, k]


@kernel
def cross(a0, a1, a2, b0, b1, b2):
    """The cross product ``a x b``."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@kernel
def qrotate(w, u0, u1, u2, v0, v1, v2):
    """The vector ``v`` rotated by the unit quaternion ``(w, u)``: ``q v q*``."""
    w, u0, u1, u2 = float(w), float(u0), float(u1), float(u2)  # see fk on float()
    v0, v1, v2 = float(v0), float(v1), float(v2)
    t0, t1, t2 = cross(u0, u1, u2, v0, v1, v2)
    t0, t1, t2 = 2.0 * t0, 2.0 * t1, 2.0 * t2
    c0, c1, c2 = cross(u0, u1, u2, t0, t1, t2)
    return v0 + w * t0 + c0, v1 + w * t1 + c1, v2 + w * t2 + c2


@kernel
def quat_matrix(q, m):
    """``m (3, 3)`` = the rotation matrix of the unit quaternion ``q[:4]`` (columns: axes)."""
    w, x, y, z = float(q[0]), float(q[1]), float(q[2]), float(q[3])  # see fk on float()
    m[0, 0] = 1 - 2 * (y * y + z * z)
    m[0, 1] = 2 * (x * y - w * z)
    m[0, 2] = 2 * (x * z + w * y)
    m[1, 0] = 2 * (x * y + w * z)
    m[1, 1] = 1 - 2 * (x * x + z * z)
    m[1, 2] = 2 * (y * z - w * x)
    m[2, 0] = 2 * (x * z - w * y)
    m[2, 1] = 2 * (y * z + w * x)
    m[2, 2] = 1 - 2 * (x * x + y * y)


@kernel
def fk(z, axes, offsets, frames):
    """Forward kinematics (eq. 13-15): ``frames (dof + 1, 8)``, every joint frame and the tip
    in the base frame, from the joints' half-angle pairs ``z (dof,)``.

    Joint ``j``'s frame is ``Q_0^j = Q_0^{j-1} offset_j rot_j``, where ``rot_j`` is
    ``[cos(theta/2), d sin(theta/2)]`` (eq. 15) with ``z[j] = cos + i sin`` of the half
    angle, ``d`` the joint's axis in its own frame; the tip is ``Q_0^{n-1} offset_n``.
    """
    # float(): plain Python computes on Python floats several times faster than on numpy's
    # scalars; compiled, it changes nothing. It is needed on what comes from a numpy array
    # (the joint pairs, the offsets, a frame's row); the arrays read element by element are
    # memoryviews in plain Python (:func:`.layout.element_views`), which give floats.
    n = z.shape[0]
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.0  # Q_0^{j-1}
    for j in range(n):
        r0 = float(z[j].real)
        s = float(z[j].imag)
        r1, r2, r3 = s * axes[j, 0], s * axes[j, 1], s * axes[j, 2]
        o = offsets[j]
        o0, o1, o2, o3 = float(o[0]), float(o[1]), float(o[2]), float(o[3])
        o4, o5, o6, o7 = float(o[4]), float(o[5]), float(o[6]), float(o[7])
        b0, b1, b2, b3 = qmul(o0, o1, o2, o3, r0, r1, r2, r3)
        b4, b5, b6, b7 = qmul(o4, o5, o6, o7, r0, r1, r2, r3)
        if j > 0:  # Q_0^j = Q_0^{j-1} (offset_j rot_j), eq. (7)
            r = qmul(a0, a1, a2, a3, b0, b1, b2, b3)
            d1 = qmul(a0, a1, a2, a3, b4, b5, b6, b7)
            d2 = qmul(a4, a5, a6, a7, b0, b1, b2, b3)
            b0, b1, b2, b3 = r
            b4, b5, b6, b7 = d1[0] + d2[0], d1[1] + d2[1], d1[2] + d2[2], d1[3] + d2[3]
        out = frames[j]
        out[0], out[1], out[2], out[3] = b0, b1, b2, b3
        out[4], out[5], out[6], out[7] = b4, b5, b6, b7
        a0, a1, a2, a3, a4, a5, a6, a7 = b0, b1, b2, b3, b4, b5, b6, b7
    dqmul(frames[n - 1], offsets[n], frames[n])


@kernel
def pose_errors(tip, tgt):
    """Position error (m) and ``|sin(angle / 2)|`` of the orientation error of ``tip``
    against ``tgt`` (the error DQ ``e = tgt* tip`` of Algorithm 1, lines 1.11-1.13)."""
    a = translation(tip)
    b = translation(tgt)
    d0, d1, d2 = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    pos = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    r = qmul(tip[0], -tip[1], -tip[2], -tip[3], tgt[0], tgt[1], tgt[2], tgt[3])
    return pos, math.sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3])


@kernel
def frame_points(pose, scale, out, row, m):
    """The origin of ``pose`` and its three axis points at ``scale`` (m) into
    ``out[row : row + 4]``: a whole frame as points that an aim can align."""
    t = translation(pose)
    quat_matrix(pose, m)
    for i in range(3):
        out[row, i] = t[i]
    for k in range(3):
        for i in range(3):
            out[row + 1 + k, i] = t[i] + scale * m[i, k]


@kernel
def points(frames, axes, scale, pts, axes_b, m):
    """The points and axes the stages move, from ``frames (dof + 1, 8)``, base frame.

    ``pts (dof + 8, 3)``: rows 0-3 the base frame (origin and axis points at ``scale``), row
    ``4 + j`` joint ``j``'s origin, row ``4 + dof`` the tip, rows ``5 + dof ..`` the tip's
    axis points. ``axes_b (dof, 3)``: each joint's unit axis in the base frame.
    """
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
