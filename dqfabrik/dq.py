"""Dual-quaternion algebra on plain float arrays.

Layout, fixed once for the whole package:

* a quaternion is a float array ``(..., 4)``, scalar first: ``[w, x, y, z]``;
* a dual quaternion (DQ) is a float array ``(..., 8)``: the real part ``q_r`` (a quaternion)
  followed by the dual part ``q_d``, so ``q = q_r + eps q_d`` with ``eps**2 = 0``;
* a rigid pose "translate by ``t`` after rotating by ``r``" is ``r + eps (1/2) t r``
  (the paper's equation 12); ``t`` is in metres, angles are in radians.

Every function broadcasts over leading dimensions, so the same call serves one pose ``(8,)``,
a chain of frames ``(n, 8)``, a trace ``(steps, n, 8)`` and a benchmark ``(targets, n, 8)``.

Cost of one product, measured on the 2-core development machine: the small-batch kernel
(an 8x8 index table and a matmul) costs about 4-6 us for one pose; the large-batch kernel
(component rows) about 0.1-0.15 us per pose over 7,200 poses. ``mul`` picks the kernel from
the batch size, and both kernels are tested to agree.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "angle_about_axis",
    "combined_conj",
    "cross",
    "conj",
    "dual_conj",
    "from_axis_angle",
    "from_matrix",
    "from_rotation",
    "from_rt",
    "from_translation",
    "identity",
    "line_vector",
    "mul",
    "normalize",
    "project_to_plane",
    "qconj",
    "qmul",
    "qrotate",
    "quat_from_matrix",
    "quat_to_matrix",
    "rotation",
    "rotation_between",
    "to_matrix",
    "transform_point",
    "translation",
]

# Below this many products, the index-table kernel is faster than the component kernel.
_SMALL_BATCH = 256

# Quaternion product a * b as a matrix acting on b: (a * b)[k] = sum_j S[k, j] a[I[k, j]] b[j].
_Q_IDX = np.array([[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]])
_Q_SGN = np.array(
    [[1, -1, -1, -1], [1, 1, -1, 1], [1, 1, 1, -1], [1, -1, 1, 1]],
    dtype=float,
)
# DQ product (eq. 7): [a_r b_r, a_r b_d + a_d b_r] as an 8x8 matrix acting on b.
_DQ_IDX = np.zeros((8, 8), dtype=np.intp)
_DQ_SGN = np.zeros((8, 8))
_DQ_IDX[:4, :4] = _Q_IDX
_DQ_SGN[:4, :4] = _Q_SGN
_DQ_IDX[4:, 4:] = _Q_IDX
_DQ_SGN[4:, 4:] = _Q_SGN
_DQ_IDX[4:, :4] = _Q_IDX + 4
_DQ_SGN[4:, :4] = _Q_SGN

_QCONJ = np.array([1.0, -1.0, -1.0, -1.0])
_CONJ = np.array([1.0, -1.0, -1.0, -1.0, 1.0, -1.0, -1.0, -1.0])
_DUAL_CONJ = np.array([1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0])
_COMBINED_CONJ = np.array([1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0])

_EPS = 1e-12


def _batch_size(shape: tuple[int, ...]) -> int:
    return math.prod(shape[:-1])


_C1 = np.array([1, 2, 0])
_C2 = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of ``(..., 3)`` arrays (several times faster than ``np.cross`` on small
    batches, which matters inside solver iterations)."""
    return a[..., _C1] * b[..., _C2] - a[..., _C2] * b[..., _C1]


# ----------------------------------------------------------------------------- quaternions


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternion product ``a * b`` (eq. 3) of ``(..., 4)`` arrays, broadcasting."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    shape = np.broadcast_shapes(a.shape, b.shape)
    if _batch_size(shape) <= _SMALL_BATCH:
        return np.matmul(a[..., _Q_IDX] * _Q_SGN, b[..., None])[..., 0]
    a0, a1, a2, a3 = np.moveaxis(a, -1, 0)
    b0, b1, b2, b3 = np.moveaxis(b, -1, 0)
    out = np.empty(shape)
    out[..., 0] = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    out[..., 1] = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
    out[..., 2] = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
    out[..., 3] = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0
    return out


def qconj(q: np.ndarray) -> np.ndarray:
    """Quaternion conjugate ``[w, -x, -y, -z]`` (eq. 4); the inverse of a unit quaternion."""
    return np.asarray(q, dtype=float) * _QCONJ


def qrotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v (..., 3)`` by unit quaternions ``q (..., 4)``."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * cross(u, v)
    return v + w * t + cross(u, t)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = np.moveaxis(q, -1, 0)
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - w * z)
    out[..., 0, 2] = 2 * (x * z + w * y)
    out[..., 1, 0] = 2 * (x * y + w * z)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - w * x)
    out[..., 2, 0] = 2 * (x * z - w * y)
    out[..., 2, 1] = 2 * (y * z + w * x)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` with ``w >= 0`` of rotation matrices ``(..., 3, 3)``.

    Uses the largest of the four candidate pivots, so it is accurate for every rotation,
    including half turns.
    """
    m = np.asarray(m, dtype=float)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    # 4 q_i^2 for each component, all from the diagonal.
    cand = np.stack(
        [1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22],
        axis=-1,
    )
    k = np.argmax(cand, axis=-1)
    s = np.sqrt(np.maximum(np.take_along_axis(cand, k[..., None], -1)[..., 0], _EPS))  # 2|q_k|
    d21 = m[..., 2, 1] - m[..., 1, 2]
    d02 = m[..., 0, 2] - m[..., 2, 0]
    d10 = m[..., 1, 0] - m[..., 0, 1]
    s01 = m[..., 0, 1] + m[..., 1, 0]
    s02 = m[..., 0, 2] + m[..., 2, 0]
    s12 = m[..., 1, 2] + m[..., 2, 1]
    # Rows: the quaternion (times 2 |q_k|) for each choice of pivot k.
    table = np.stack(
        [
            np.stack([s * s, d21, d02, d10], -1),
            np.stack([d21, s * s, s01, s02], -1),
            np.stack([d02, s01, s * s, s12], -1),
            np.stack([d10, s02, s12, s * s], -1),
        ],
        axis=-2,
    )
    q = np.take_along_axis(table, k[..., None, None], -2)[..., 0, :] / (2 * s[..., None])
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


# ------------------------------------------------------------------------- dual quaternions


def identity(batch_shape: tuple[int, ...] = ()) -> np.ndarray:
    """Identity DQs of shape ``batch_shape + (8,)``."""
    out = np.zeros(tuple(batch_shape) + (8,))
    out[..., 0] = 1.0
    return out


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dual-quaternion product ``a (.) b`` (eq. 7) of ``(..., 8)`` arrays, broadcasting.

    For poses, ``mul(T_a_b, T_b_c) == T_a_c``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    shape = np.broadcast_shapes(a.shape, b.shape)
    if shape[-1] != 8:
        raise ValueError(f"dual quaternions must have shape (..., 8), got {a.shape} and {b.shape}")
    if _batch_size(shape) <= _SMALL_BATCH:
        return np.matmul(a[..., _DQ_IDX] * _DQ_SGN, b[..., None])[..., 0]
    a0, a1, a2, a3, a4, a5, a6, a7 = np.moveaxis(a, -1, 0)
    b0, b1, b2, b3, b4, b5, b6, b7 = np.moveaxis(b, -1, 0)
    out = np.empty(shape)
    out[..., 0] = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    out[..., 1] = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
    out[..., 2] = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
    out[..., 3] = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0
    out[..., 4] = (a0 * b4 - a1 * b5 - a2 * b6 - a3 * b7) + (a4 * b0 - a5 * b1 - a6 * b2 - a7 * b3)
    out[..., 5] = (a0 * b5 + a1 * b4 + a2 * b7 - a3 * b6) + (a4 * b1 + a5 * b0 + a6 * b3 - a7 * b2)
    out[..., 6] = (a0 * b6 - a1 * b7 + a2 * b4 + a3 * b5) + (a4 * b2 - a5 * b3 + a6 * b0 + a7 * b1)
    out[..., 7] = (a0 * b7 + a1 * b6 - a2 * b5 + a3 * b4) + (a4 * b3 + a5 * b2 - a6 * b1 + a7 * b0)
    return out


def conj(a: np.ndarray) -> np.ndarray:
    """Quaternion conjugate ``[q_r*, q_d*]`` (eq. 8); the inverse of a unit DQ."""
    return np.asarray(a, dtype=float) * _CONJ


def dual_conj(a: np.ndarray) -> np.ndarray:
    """Dual-number conjugate ``[q_r, -q_d]``."""
    return np.asarray(a, dtype=float) * _DUAL_CONJ


def combined_conj(a: np.ndarray) -> np.ndarray:
    """Combined conjugate ``[q_r*, -q_d*]``; maps points ``1 + eps p`` by ``a (.) x (.) a~``."""
    return np.asarray(a, dtype=float) * _COMBINED_CONJ


def normalize(a: np.ndarray) -> np.ndarray:
    """Nearest unit DQs: ``|q_r| = 1`` and ``q_r . q_d = 0``.

    The real part is divided by its norm; the dual part is divided by the same norm and then
    loses its component along the real part, which keeps the translation ``2 q_d q_r*`` of
    a nearly-unit input. Zero real parts raise ``ValueError`` rather than returning NaN.
    """
    a = np.asarray(a, dtype=float)
    r = a[..., :4]
    d = a[..., 4:]
    n = np.linalg.norm(r, axis=-1, keepdims=True)
    if np.any(n < _EPS):
        raise ValueError("cannot normalise a dual quaternion whose real part is zero")
    r = r / n
    d = d / n
    d = d - np.sum(r * d, axis=-1, keepdims=True) * r
    return np.concatenate([r, d], axis=-1)


def from_rotation(wxyz: np.ndarray) -> np.ndarray:
    """Pure-rotation DQs ``[q, 0]`` (eq. 9) from quaternions ``(..., 4)``."""
    wxyz = np.asarray(wxyz, dtype=float)
    return np.concatenate([wxyz, np.zeros_like(wxyz)], axis=-1)


def from_translation(xyz: np.ndarray) -> np.ndarray:
    """Pure-translation DQs ``[1, 0, 0, 0, 0, t/2]`` (eq. 10) from vectors ``(..., 3)``."""
    xyz = np.asarray(xyz, dtype=float)
    out = np.zeros(xyz.shape[:-1] + (8,))
    out[..., 0] = 1.0
    out[..., 5:] = 0.5 * xyz
    return out


def from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Unit quaternions ``[cos(a/2), d sin(a/2)]`` (eq. 2, 15) for unit axes ``(..., 3)``."""
    axis = np.asarray(axis, dtype=float)
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate(
        [np.cos(half) * np.ones(axis.shape[:-1] + (1,)), np.sin(half) * axis], axis=-1
    )


def from_rt(wxyz: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """Pose DQs ``r + eps (1/2) t r`` (eq. 12): rotate by ``wxyz``, then translate by ``xyz``."""
    wxyz = np.asarray(wxyz, dtype=float)
    xyz = np.asarray(xyz, dtype=float)
    t = np.concatenate([np.zeros(xyz.shape[:-1] + (1,)), xyz], axis=-1)
    wxyz, t = np.broadcast_arrays(wxyz, t)
    return np.concatenate([wxyz, 0.5 * qmul(t, wxyz)], axis=-1)


def rotation(a: np.ndarray) -> np.ndarray:
    """The rotation quaternion (real part) ``(..., 4)`` of DQs."""
    return np.asarray(a, dtype=float)[..., :4]


def translation(a: np.ndarray) -> np.ndarray:
    """The translation ``2 q_d q_r*`` (eq. 16) of unit DQs, as vectors ``(..., 3)``."""
    a = np.asarray(a, dtype=float)
    return 2.0 * qmul(a[..., 4:], qconj(a[..., :4]))[..., 1:]


def to_matrix(a: np.ndarray) -> np.ndarray:
    """Homogeneous matrices ``(..., 4, 4)`` of unit DQs."""
    a = np.asarray(a, dtype=float)
    out = np.zeros(a.shape[:-1] + (4, 4))
    out[..., :3, :3] = quat_to_matrix(a[..., :4])
    out[..., :3, 3] = translation(a)
    out[..., 3, 3] = 1.0
    return out


def from_matrix(m: np.ndarray) -> np.ndarray:
    """Unit DQs (with ``w >= 0``) of homogeneous matrices ``(..., 4, 4)``."""
    m = np.asarray(m, dtype=float)
    return from_rt(quat_from_matrix(m[..., :3, :3]), m[..., :3, 3])


def transform_point(a: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Apply poses ``a (..., 8)`` to points ``p (..., 3)``: ``R p + t``."""
    return qrotate(rotation(a), p) + translation(a)


def line_vector(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit direction ``2 q_d q_r* / |.|`` (eq. 18) of each DQ's translation, and its length.

    Gap in the paper: a zero-length translation has no direction. Here its direction is the
    zero vector and its length 0, so that callers can test ``length > 0`` instead of meeting
    a NaN.
    """
    t = translation(a)
    n = np.linalg.norm(t, axis=-1, keepdims=True)
    safe = np.where(n > _EPS, n, 1.0)
    return np.where(n > _EPS, t / safe, 0.0), n[..., 0]


def project_to_plane(u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Map vectors onto the plane normal to unit axes ``d``: ``u - (u . d) d`` (eq. 19, 23)."""
    u = np.asarray(u, dtype=float)
    d = np.asarray(d, dtype=float)
    return u - np.sum(u * d, axis=-1, keepdims=True) * d


def rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)`` of the shortest rotation taking direction ``u`` to ``v``.

    Eq. (5) and (24) give the unnormalised ``[1 + u.v, u x v]`` for unit vectors; the paper
    does not normalise it and it vanishes when ``u = -v``. Here the inputs need not be unit,
    the result is normalised, ``1 + u.v`` is computed as ``|u x v|^2 / (1 - u.v)`` where it
    would cancel (nearly antiparallel vectors), and when they are antiparallel within 1e-8 rad
    the half turn is taken about an axis perpendicular to ``u`` (the cross product with the
    coordinate axis least aligned with ``u``). A zero-length input gives the identity.
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    u, v = np.broadcast_arrays(u, v)
    nu = np.linalg.norm(u, axis=-1, keepdims=True)
    nv = np.linalg.norm(v, axis=-1, keepdims=True)
    degenerate = (nu < _EPS) | (nv < _EPS)
    uu = u / np.where(degenerate, 1.0, nu)
    vv = v / np.where(degenerate, 1.0, nv)
    c = np.sum(uu * vv, axis=-1, keepdims=True)
    axis = cross(uu, vv)
    s2 = np.sum(axis * axis, axis=-1, keepdims=True)
    # 1 + c cancels when the vectors are nearly antiparallel; (1 + c)(1 - c) = |u x v|^2
    # gives it to full precision there.
    w = np.where(c < 0.0, s2 / np.maximum(1.0 - c, 1.0), 1.0 + c)
    q = np.concatenate([w, axis], axis=-1)
    # Antiparallel within 1e-8 rad (below that, u x v has too few good digits to give an axis;
    # the half turn is then off by less than 1e-8 rad): any axis perpendicular
    # to u serves; pick it deterministically.
    basis = np.eye(3)[np.argmin(np.abs(uu), axis=-1)]
    perp = cross(uu, basis)
    perp = perp / np.maximum(np.linalg.norm(perp, axis=-1, keepdims=True), _EPS)
    half_turn = np.concatenate([np.zeros_like(w), perp], axis=-1)
    q = np.where((c < 0.0) & (s2 < 1e-16), half_turn, q)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    identity_q = np.zeros_like(q)
    identity_q[..., 0] = 1.0
    return np.where(degenerate, identity_q, q)


def angle_about_axis(q: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle (rad, in ``(-pi, pi]``) of the twist of unit quaternions ``q`` about unit ``axis``.

    For a rotation about ``axis`` itself this is its angle; otherwise it is the angle of the
    twist part of the swing-twist split. Used once per joint to read joint angles back.
    """
    q = np.asarray(q, dtype=float)
    s = np.sum(q[..., 1:] * np.asarray(axis, dtype=float), axis=-1)
    w = q[..., 0]
    sign = np.where(w < 0, -1.0, 1.0)  # q and -q are the same rotation
    return 2.0 * np.arctan2(sign * s, sign * w)
