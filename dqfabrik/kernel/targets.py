"""The one check of a target's numbers, and its conversion to a unit dual quaternion.

The caller checks a target's type and shape (``(3,)``, ``(8,)`` or ``(4, 4)``, flattened to
3, 8 or 16 floats); this checks the values and says why it refuses them with a status code
that :mod:`dqfabrik.solver` turns into a message.
"""

from __future__ import annotations

import math

from ._compile import kernel
from .algebra import qmul, set_translation, translation

OK, NOT_FINITE, NOT_RIGID, NOT_UNIT, TOO_FAR = range(5)
MAX_DISTANCE = 1e6
"""m: targets farther from the base (in any coordinate) are refused, far beyond any arm."""
RIGID_TOL = 1e-6  # |R R^T - I| of a (4, 4) target, and |q_r| - 1, q_r . q_d of an (8,) one
LAST_ROW_TOL = 1e-9  # a (4, 4) target's last row against 0 0 0 1


@kernel
def parse_target(raw, tgt, m):
    """``tgt (8,)`` = the target ``raw`` (a position, a unit DQ or a row-major (4, 4) pose)
    as a unit DQ (eq. 12); returns ``OK`` or why the target is refused."""
    size = raw.shape[0]
    for i in range(size):
        if not math.isfinite(raw[i]):
            return NOT_FINITE
    if size == 3:  # a position: the pure translation of eq. (10)
        set_translation(raw[0], raw[1], raw[2], tgt)
    elif size == 8:
        nr = math.sqrt(raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2] + raw[3] * raw[3])
        dot = raw[0] * raw[4] + raw[1] * raw[5] + raw[2] * raw[6] + raw[3] * raw[7]
        if abs(nr - 1.0) > RIGID_TOL or abs(dot) > RIGID_TOL:
            return NOT_UNIT
        # Normalised (a gap in the paper): |q_r| = 1 and q_r . q_d = 0 exactly, up to rounding.
        for i in range(8):
            tgt[i] = raw[i] / nr
        rd = tgt[0] * tgt[4] + tgt[1] * tgt[5] + tgt[2] * tgt[6] + tgt[3] * tgt[7]
        for i in range(4):
            tgt[4 + i] = tgt[4 + i] - rd * tgt[i]
    else:
        if not rigid(raw, m):
            return NOT_RIGID
        quat_from_matrix(m, tgt)
        d = qmul(0.0, raw[3], raw[7], raw[11], tgt[0], tgt[1], tgt[2], tgt[3])  # eq. (12)
        for i in range(4):
            tgt[4 + i] = 0.5 * d[i]
    t = translation(tgt)
    if max(abs(t[0]), abs(t[1]), abs(t[2])) > MAX_DISTANCE:
        return TOO_FAR
    return OK


@kernel
def rigid(raw, m):
    """Whether the row-major ``(4, 4)`` pose ``raw`` is a rigid transform (orthonormal, right
    handed, last row 0 0 0 1); its rotation goes to ``m (3, 3)``."""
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
    return err <= RIGID_TOL and det >= 0 and last <= LAST_ROW_TOL


@kernel
def quat_from_matrix(m, q):
    """``q[:4]`` = the unit quaternion (``w >= 0``) of the rotation matrix ``m``, from the
    largest of the four pivots (stable for every rotation)."""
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
    d21, d02, d10 = m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]
    s01, s02, s12 = m[0, 1] + m[1, 0], m[0, 2] + m[2, 0], m[1, 2] + m[2, 1]
    ss = s * s
    if k == 0:
        q0, q1, q2, q3 = ss, d21, d02, d10
    elif k == 1:
        q0, q1, q2, q3 = d21, ss, s01, s02
    elif k == 2:
        q0, q1, q2, q3 = d02, s01, ss, s12
    else:
        q0, q1, q2, q3 = d10, s02, s12, ss
    nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    sign = -1.0 if q0 < 0 else 1.0
    q[0], q[1], q[2], q[3] = sign * q0 / nq, sign * q1 / nq, sign * q2 / nq, sign * q3 / nq
