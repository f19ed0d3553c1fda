"""Batch-first kernels shared by FABRIK, CCD and the refine stage.

State. Each joint's rotation about its own axis is kept as a unit half-angle pair
``z = (cos(q/2), sin(q/2))``, shape ``(N, dof, 2)``; its quaternion is ``[z0, z1 * axis]``
(eq. 15). Rotations about one axis compose as complex numbers, joint limits are checked on
these pairs, and nothing inside an iteration calls a trigonometric function: angles are read
back with one ``atan2`` per joint at the end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import dq
from .chain import Chain

_TINY = 1e-18


# ------------------------------------------------------------------------- half-angle pairs


def zmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of half-angle pairs ``(..., 2)``: the rotation by ``a`` then ``b`` (same axis)."""
    c = a[..., 0] * b[..., 0] - a[..., 1] * b[..., 1]
    s = a[..., 0] * b[..., 1] + a[..., 1] * b[..., 0]
    return np.stack([c, s], axis=-1)


def zconj(a: np.ndarray) -> np.ndarray:
    """Inverse of unit half-angle pairs."""
    return a * np.array([1.0, -1.0])


def z_from_angles(q: np.ndarray) -> np.ndarray:
    """Half-angle pairs of joint angles (used once, at the start of a solve)."""
    return np.stack([np.cos(0.5 * q), np.sin(0.5 * q)], axis=-1)


def z_quats(z: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """Joint quaternions ``(..., dof, 4)`` from pairs ``(..., dof, 2)`` and local axes."""
    return np.concatenate([z[..., :1], z[..., 1:] * axes], axis=-1)


def half_angle_from_cos_sin(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The half-angle pair ``(..., 2)`` of the angle whose (unnormalised) cos and sin are given.

    This is eq. (24)'s ``[1 + u.v, u x v]`` normalised, in the plane of one axis. The paper
    leaves it unnormalised and it vanishes for a half turn; here ``(1 + c, s)`` is used when
    ``c >= 0`` and the equivalent ``(s, 1 - c)`` (the same rotation, up to the overall sign
    that quaternions ignore) when ``c < 0``, so the norm never falls below ``sqrt(2)`` times
    the input's. No information (``c = s = 0``) gives the identity.
    """
    r = np.sqrt(c * c + s * s)
    ok = r > _TINY
    c = np.where(ok, c / np.where(ok, r, 1.0), 1.0)
    s = np.where(ok, s / np.where(ok, r, 1.0), 0.0)
    pos = c >= 0
    a = np.where(pos, 1.0 + c, s)
    b = np.where(pos, s, 1.0 - c)
    n = np.sqrt(a * a + b * b)
    return np.stack([a / n, b / n], axis=-1)


# ------------------------------------------------------------------------------- the context


@dataclass(frozen=True)
class Limits:
    """Joint limits as half-angle pairs, so that they are checked without trigonometry.

    For a joint whose range is under a full turn, ``mid`` is the pair of the range's middle and
    ``cos_half`` the cosine of a quarter of the range: an angle ``q`` is inside exactly when the
    pair of ``q - mid``, taken with a non-negative cosine, has cosine ``>= cos_half`` (the
    clamp of eq. (32)-(33), done on the joint's own angle as the calibration findings advise).
    """

    limited: np.ndarray  # (dof,) bool
    mid: np.ndarray  # (dof, 2)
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

    def clamp(self, z: np.ndarray, joint: int | slice | np.ndarray) -> np.ndarray:
        """Pairs ``z (N, 2)`` (or ``(N, k, 2)``) of ``joint`` moved inside the limits."""
        mid = self.mid[joint]
        rel = zmul(z, zconj(mid))
        rel = np.where(rel[..., :1] < 0, -rel, rel)
        out = rel[..., 0] < self.cos_half[joint]
        bound = np.stack(
            [
                np.broadcast_to(self.cos_half[joint], rel.shape[:-1]),
                np.where(rel[..., 1] < 0, -1.0, 1.0) * self.sin_half[joint],
            ],
            axis=-1,
        )
        rel = np.where((out & self.limited[joint])[..., None], bound, rel)
        return zmul(rel, mid)

    def at_limit(self, z: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """``(N, dof)`` bool: joints on (or within ``tol`` of) a limit."""
        rel = zmul(z, zconj(self.mid))
        return self.limited & (np.abs(rel[..., 0]) <= self.cos_half + tol)


def angles_from_z(z: np.ndarray, limits: Limits, near: np.ndarray) -> np.ndarray:
    """Joint angles ``(N, dof)`` (rad) of pairs ``z``, the one ``atan2`` per joint of a solve.

    Joints with a range under a full turn get the angle inside it. The others get the
    representative ``q + 2 pi k`` nearest to ``near`` (the start), moved inside a finite range
    of a full turn or more (UR-style +-2 pi joints) when limits are on.
    """
    rel = zmul(z, zconj(limits.mid))
    rel = np.where(rel[..., :1] < 0, -rel, rel)
    q = limits.mid_angle + 2.0 * np.arctan2(rel[..., 1], rel[..., 0])
    two_pi = 2.0 * np.pi
    wrapped = q + two_pi * np.round((near - q) / two_pi)
    with np.errstate(invalid="ignore"):
        wrapped = np.where(
            wrapped < limits.lower,
            wrapped + two_pi * np.ceil((limits.lower - wrapped) / two_pi),
            wrapped,
        )
        wrapped = np.where(
            wrapped > limits.upper,
            wrapped - two_pi * np.ceil((wrapped - limits.upper) / two_pi),
            wrapped,
        )
    return np.where(limits.limited, np.clip(q, limits.lower, limits.upper), wrapped)


# --------------------------------------------------------------------------------- aiming


def aim(
    origin: np.ndarray,
    axis: np.ndarray,
    src: np.ndarray,
    dst: np.ndarray,
    weights: np.ndarray,
) -> np.ndarray:
    """The rotation about an axis line that best carries points ``src`` onto ``dst``.

    ``origin (N, 3)`` and unit ``axis (N, 3)`` give the line; ``src``/``dst`` are ``(N, K, 3)``
    in the same frame and ``weights (K,)`` or ``(N, K)``. Returns the half-angle pair ``(N, 2)``
    of the angle about ``axis`` maximising ``sum w (R src') . dst'``, where ``'`` is the part
    perpendicular to the axis (eq. 19, 23). With one point this is eq. (24): the rotation from
    the first line vector to the second, projected on the joint's plane.

    Gap in the paper: a point on the axis, or two points in line through it, has no direction
    in the plane (a zero-length line vector). Such points add nothing to the sums; if no point
    carries any information the rotation is the identity.
    """
    p = src - origin[:, None, :]
    d = dst - origin[:, None, :]
    ax = axis[:, None, :]
    p = p - np.sum(p * ax, axis=-1, keepdims=True) * ax
    d = d - np.sum(d * ax, axis=-1, keepdims=True) * ax
    c = np.sum(weights * np.sum(p * d, axis=-1), axis=-1)
    s = np.sum(weights * np.sum(dq.cross(p, d) * ax, axis=-1), axis=-1)
    return half_angle_from_cos_sin(c, s)


def rotate_about_frame(frame: np.ndarray, axis_local: np.ndarray, z: np.ndarray) -> np.ndarray:
    """DQ ``(N, 8)`` of the rotation by pair ``z (N, 2)`` about a joint's axis line, in the base
    frame: ``F (.) [z0, z1 a] (.) F*`` for the joint frame ``F (N, 8)`` and local axis ``a``."""
    rot = dq.from_rotation(np.concatenate([z[:, :1], z[:, 1:] * axis_local], axis=-1))
    return dq.mul(dq.mul(frame, rot), dq.conj(frame))


def frame_points(frames: np.ndarray, scale: float) -> np.ndarray:
    """Origin and three axis points at distance ``scale`` of poses ``(N, 8)``: ``(N, 4, 3)``.

    These carry a whole frame (position and orientation) as points that the aim kernel can
    align; ``scale`` (m) sets how much one radian of orientation weighs against position.
    """
    n = frames.shape[0]
    local = np.concatenate([np.zeros((1, 3)), scale * np.eye(3)], axis=0)
    return dq.transform_point(frames[:, None, :], np.broadcast_to(local, (n, 4, 3)))


# ---------------------------------------------------------------------------------- errors


def pose_errors(tip: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and ``|sin(angle / 2)|`` of the orientation error, ``(N,)`` each.

    The orientation error is kept as the sine of the half angle inside iterations (no
    trigonometry); :func:`half_sine_to_angle` converts it for reporting.
    """
    pos = np.linalg.norm(dq.translation(tip) - dq.translation(target), axis=-1)
    rel = dq.qmul(dq.qconj(tip[..., :4]), target[..., :4])
    return pos, np.linalg.norm(rel[..., 1:], axis=-1)


def half_sine_to_angle(s: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) from ``|sin(angle / 2)|``."""
    return 2.0 * np.arcsin(np.clip(s, 0.0, 1.0))
