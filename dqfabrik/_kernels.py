"""Batch-first kernels shared by FABRIK, CCD and the refine stage.

State. Each joint's rotation about its own axis is kept as a unit complex number
``z = cos(q/2) + i sin(q/2)`` (the half-angle pair), shape ``(N, dof)``; the joint's quaternion
is ``[Re z, Im z * axis]`` (eq. 15). Rotations about one axis compose by complex products, the
joint limits are checked on ``z`` itself, and nothing inside an iteration calls a trigonometric
function: angles are read back with one ``atan2`` per joint at the end of a solve.

Inside a stage the solvers move points and axes, not whole frames: turning joint ``j`` is the
zero-pitch screw DQ ``[h0, h1 a] + eps [0, h1 (o x a)]`` about its axis line (origin ``o``,
unit direction ``a``, half-angle pair ``h``), applied to the points and axes it carries. The
frames are rebuilt by the DQ forward kinematics once per stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import dq
from .chain import Chain

_TINY = 1e-30
# Below this fraction of sum_k |p_k| |d_k| the sums of :func:`aim` are rounding noise (a point
# lying on the axis up to rounding, ~1e-16 of its distance): no information, no turn.
AIM_REL = 1e-9
_EYE3 = np.eye(3)
# [a]_x, the cross-product matrix of a, as a[_SKEW_IDX] * _SKEW_SGN.
_SKEW_IDX = np.array([[0, 2, 1], [2, 0, 0], [1, 0, 0]])
_SKEW_SGN = np.array([[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])
# vee(M - M^T) = M.flat[_VEE_A] - M.flat[_VEE_B] for a 3x3 matrix M.
_VEE_A = np.array([5, 6, 1])
_VEE_B = np.array([7, 2, 3])


# ------------------------------------------------------------------------- half-angle pairs


def z_from_angles(q: np.ndarray) -> np.ndarray:
    """Half-angle pairs ``cos(q/2) + i sin(q/2)`` of joint angles (once, at the start)."""
    return np.exp(0.5j * np.asarray(q, dtype=float))


def z_quats(z: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """Joint quaternions ``(..., dof, 4)`` from pairs ``(..., dof)`` and local axes ``(dof, 3)``."""
    return np.concatenate([z.real[..., None], z.imag[..., None] * axes], axis=-1)


def half_angle(c: np.ndarray, s: np.ndarray, size: np.ndarray | None = None) -> np.ndarray:
    """The half-angle pair of the angle whose cosine and sine are proportional to ``c``, ``s``.

    This is eq. (24)'s ``[1 + u.v, u x v]`` in the plane of one axis, normalised: the paper
    leaves it unnormalised, and it vanishes for a half turn. Here it is the principal square
    root of ``(c + i s) / |c + i s|`` (an algebraic function, no trigonometry), well defined
    for every angle, half turns included. No information gives the identity: ``c = s = 0``, or
    ``|c + i s|`` at most ``AIM_REL * size`` when the caller gives the size of the terms
    (an absolute threshold would let rounding noise of that size decide the angle).
    """
    h = np.sqrt(c + 1j * s)
    r = np.abs(h)
    info = r > _TINY
    if size is not None:
        info &= np.hypot(c, s) > AIM_REL * size
    return np.where(info, h / np.where(info, r, 1.0), 1.0)


# ---------------------------------------------------------------------------------- limits


@dataclass(frozen=True)
class Limits:
    """Joint limits as half-angle pairs, so that they are checked without trigonometry.

    For a joint whose range is under a full turn, ``mid`` is the pair of the range's middle
    and ``cos_half`` the cosine of a quarter of the range: an angle is inside exactly when the
    pair of its offset from the middle, taken with a non-negative real part, has real part
    ``>= cos_half``. The paper clamps the relative rotation between neighbouring frames
    (eq. 32-33), which is not a rotation about one axis when neighbouring axes differ; the
    joint's own angle is clamped here instead, as the calibration findings advise.
    """

    limited: np.ndarray  # (dof,) bool: range under a full turn and limits on
    mid: np.ndarray  # (dof,) complex
    cos_half: np.ndarray  # (dof,)
    sin_half: np.ndarray  # (dof,)
    mid_angle: np.ndarray  # (dof,)
    lower: np.ndarray  # (dof,) the chain's limits, or -inf when limits are off
    upper: np.ndarray  # (dof,)

    @classmethod
    def of(cls, chain: Chain, enabled: bool) -> Limits:
        limited = chain.has_limits & enabled
        lo = np.where(limited, chain.lower, 0.0)
        hi = np.where(limited, chain.upper, 0.0)
        mid = 0.5 * (lo + hi)
        quarter = 0.25 * (hi - lo)
        return cls(
            limited=limited,
            mid=z_from_angles(mid),
            cos_half=np.cos(quarter),
            sin_half=np.sin(quarter),
            mid_angle=mid,
            lower=chain.lower if enabled else np.full(chain.dof, -np.inf),
            upper=chain.upper if enabled else np.full(chain.dof, np.inf),
        )

    def clamp(self, z: np.ndarray, joint: int | slice = slice(None)) -> np.ndarray:
        """Pairs ``z`` of ``joint`` (``(N,)``, or ``(N, dof)`` for all) moved inside the limits."""
        mid = self.mid[joint]
        rel = z * np.conj(mid)
        rel = np.where(rel.real < 0, -rel, rel)
        out = self.limited[joint] & (rel.real < self.cos_half[joint])
        bound = self.cos_half[joint] + 1j * np.copysign(self.sin_half[joint], rel.imag)
        return np.where(out, bound, rel) * mid

    def at_limit(self, z: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """``(N, dof)`` bool: joints on (or within ``tol`` of) a limit."""
        rel = z * np.conj(self.mid)
        return self.limited & (np.abs(rel.real) <= self.cos_half + tol)

    def side(self, z: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """``(N, dof)``: +1 for joints on their upper limit, -1 on their lower, else 0."""
        rel = z * np.conj(self.mid)
        rel = np.where(rel.real < 0, -rel, rel)
        on = self.limited & (rel.real <= self.cos_half + tol)
        return np.where(on, np.sign(rel.imag), 0.0)

    def angles(self, z: np.ndarray, near: np.ndarray) -> np.ndarray:
        """Joint angles ``(N, dof)`` (rad) of pairs ``z``: one ``atan2`` per joint.

        Joints with a range under a full turn get the angle inside it. The others get the
        representative ``q + 2 pi k`` nearest to ``near`` (the start), moved inside a finite
        range of a full turn or more (UR-style +-2 pi joints) when limits are on.
        """
        rel = z * np.conj(self.mid)
        rel = np.where(rel.real < 0, -rel, rel)
        q = self.mid_angle + 2.0 * np.angle(rel)
        two_pi = 2.0 * np.pi
        wrapped = q + two_pi * np.round((near - q) / two_pi)
        with np.errstate(invalid="ignore"):
            low = wrapped < self.lower
            wrapped = np.where(
                low, wrapped + two_pi * np.ceil((self.lower - wrapped) / two_pi), wrapped
            )
            high = wrapped > self.upper
            wrapped = np.where(
                high, wrapped - two_pi * np.ceil((wrapped - self.upper) / two_pi), wrapped
            )
        return np.where(self.limited, np.clip(q, self.lower, self.upper), wrapped)


# --------------------------------------------------------------------------------- aiming


def aim(origin: np.ndarray, axis: np.ndarray, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The turn about an axis line that best carries points ``src`` onto ``dst``.

    ``origin (N, 3)`` and unit ``axis (N, 3)`` give the line; ``src``/``dst`` are ``(N, K, 3)``.
    Returns the half-angle pair ``(N,)`` of the angle about ``axis`` that maximises
    ``sum_k (R src_k') . dst_k'``, where ``'`` is the part perpendicular to the axis (the plane
    projection of eq. 19 and 23). With one point this is eq. (24): the rotation from the first
    line vector to the second, projected on the joint's plane.

    Gap in the paper: a point on the axis, or a line vector of zero length, has no direction
    in the plane. Such points add nothing to the sums, and if no point carries any
    information the turn is the identity. "No information" is relative to the sizes of the
    points (:data:`AIM_REL`): a joint whose axis passes through the tip (up to rounding) keeps
    its angle in a position-only solve instead of turning by an angle decided by noise.
    """
    p = src - origin[:, None, :]
    d = dst - origin[:, None, :]
    # All the sums come from M = sum_k p_k d_k^T:  sum p'.d' = tr M - a^T M a  and
    # sum a.(p' x d') = a . vee(M - M^T), so the projections need not be formed.
    m = np.matmul(p.transpose(0, 2, 1), d)
    flat = m.reshape(-1, 9)
    ma = np.matmul(m, axis[:, :, None])[:, :, 0]
    c = flat[:, 0] + flat[:, 4] + flat[:, 8] - np.sum(axis * ma, axis=-1)
    s = np.sum(axis * (flat[:, _VEE_A] - flat[:, _VEE_B]), axis=-1)
    size = np.sum(np.sqrt(np.sum(p * p, axis=-1) * np.sum(d * d, axis=-1)), axis=-1)
    return half_angle(c, s, size)


def turn_matrix(axis: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(N, 3, 3)`` of half-angle pairs ``h (N,)`` about unit ``axis (N, 3)``.

    This is the real part ``[h0, h1 a]`` of the zero-pitch screw DQ about the joint's axis line,
    as a matrix (built from the pair by products only), so that one matrix product turns all
    the points and axes a joint carries.
    """
    c = (h.real * h.real - h.imag * h.imag)[:, None, None]  # cos of the full angle
    s = (2.0 * h.real * h.imag)[:, None, None]  # sin of the full angle
    skew = axis[:, _SKEW_IDX] * _SKEW_SGN
    return c * _EYE3 + s * skew + (1.0 - c) * (axis[:, :, None] * axis[:, None, :])


def turn_points(origin: np.ndarray, rot: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Points ``(N, K, 3)`` turned by ``rot (N, 3, 3)`` about lines through ``origin (N, 3)``:
    the action ``o + R (p - o)`` of the screw DQ on points."""
    o = origin[:, None, :]
    return np.matmul(pts - o, rot.transpose(0, 2, 1)) + o


def turn_vectors(rot: np.ndarray, vecs: np.ndarray) -> np.ndarray:
    """Vectors ``(N, K, 3)`` turned by ``rot (N, 3, 3)``."""
    return np.matmul(vecs, rot.transpose(0, 2, 1))


def frame_points(frames: np.ndarray, scale: float) -> np.ndarray:
    """Origin and three axis points at distance ``scale`` of poses ``(N, 8)``: ``(N, 4, 3)``.

    These carry a whole frame (position and orientation) as points that :func:`aim` can
    align; ``scale`` (m) sets how much one radian of orientation weighs against position.
    """
    rot = dq.quat_to_matrix(frames[:, :4])  # columns: the frame's axes
    origin = dq.translation(frames)
    return np.concatenate(
        [origin[:, None, :], origin[:, None, :] + scale * rot.transpose(0, 2, 1)], axis=1
    )


# ---------------------------------------------------------------------------------- errors


def pose_errors(tip: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and ``|sin(angle / 2)|`` of the orientation error, ``(N,)`` each.

    The orientation error stays the sine of the half angle inside iterations (no trigonometry);
    :func:`half_sine_to_angle` converts it for reporting.
    """
    pos = np.linalg.norm(dq.translation(tip) - dq.translation(target), axis=-1)
    rel = dq.qmul(dq.qconj(tip[..., :4]), target[..., :4])
    return pos, np.linalg.norm(rel[..., 1:], axis=-1)


def half_sine_to_angle(s: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) from ``|sin(angle / 2)|``."""
    return 2.0 * np.arcsin(np.clip(s, 0.0, 1.0))
