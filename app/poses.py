"""Target poses: gizmo parts <-> (4, 4) matrices, roll-pitch-yaw, and checks of untrusted input.

No viser import. A pose that arrives from the browser (a gizmo message or the typed fields)
is untrusted: :func:`checked_pose` refuses anything that is not a finite position of three
numbers within reach of the arm and a finite quaternion of four numbers not far from unit
length, so nothing malformed reaches the solver.
"""

from __future__ import annotations

import math

import numpy as np

from dqfabrik import dq

__all__ = [
    "BadPose",
    "checked_pose",
    "pose_matrix",
    "pose_parts",
    "rpy_to_wxyz",
    "wxyz_to_rpy",
]

QUAT_NORM_SLACK = 0.1
"""A quaternion whose norm is within this of 1 is normalised; farther off, it is refused (a
zero or garbage rotation, not a rounding error)."""


class BadPose(ValueError):
    """A pose from the page that cannot be a target: the message says why."""


def rpy_to_wxyz(rpy_deg: np.ndarray) -> np.ndarray:
    """Quaternion ``(4,)`` of URDF roll-pitch-yaw angles in degrees (``Rz(y) Ry(p) Rx(r)``)."""
    r, p, y = np.radians(np.asarray(rpy_deg, dtype=float))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rot = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    return dq.quat_from_matrix(rot)


def wxyz_to_rpy(wxyz: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw ``(3,)`` in degrees of a unit quaternion (inverse of :func:`rpy_to_wxyz`)."""
    m = dq.quat_to_matrix(np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz))
    pitch = math.asin(float(np.clip(-m[2, 0], -1.0, 1.0)))
    if abs(m[2, 0]) < 1 - 1e-9:
        roll = math.atan2(m[2, 1], m[2, 2])
        yaw = math.atan2(m[1, 0], m[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-m[0, 1], m[1, 1])
    return np.degrees([roll, pitch, yaw])


def pose_matrix(wxyz: np.ndarray, position: np.ndarray) -> np.ndarray:
    """``(4, 4)`` pose from a gizmo's quaternion (normalised here) and position (m)."""
    q = np.asarray(wxyz, dtype=float)
    return dq.to_matrix(dq.from_rt(q / np.linalg.norm(q), np.asarray(position, dtype=float)))


def pose_parts(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(wxyz (4,), position (3,))`` of a ``(4, 4)`` pose, for a gizmo."""
    pose = np.asarray(pose, dtype=float)
    return dq.quat_from_matrix(pose[:3, :3]), pose[:3, 3].copy()


def _vector(value: object, n: int, what: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BadPose(f"{what} is not a list of numbers") from None
    if arr.shape != (n,):
        raise BadPose(f"{what} must hold {n} numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise BadPose(f"{what} holds NaN or inf")
    return arr


def checked_pose(wxyz: object, position: object, bound: float) -> np.ndarray:
    """The ``(4, 4)`` target of an untrusted gizmo pose, or :class:`BadPose`.

    ``position`` (m) must be three finite numbers within ``bound`` of the base origin;
    ``wxyz`` four finite numbers with a norm within :data:`QUAT_NORM_SLACK` of 1 (then
    normalised).
    """
    q = _vector(wxyz, 4, "the orientation")
    p = _vector(position, 3, "the position")
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUAT_NORM_SLACK:
        raise BadPose(f"the orientation is not a unit quaternion (norm {norm:.3g})")
    dist = float(np.linalg.norm(p))
    if dist > bound:
        raise BadPose(f"the position is {dist:.3g} m from the base, beyond {bound:.3g} m")
    return pose_matrix(q / norm, p)
