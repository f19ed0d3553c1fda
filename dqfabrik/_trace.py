"""What a joint-level trace row records besides the frames: the points a joint aimed.

Only single solves with ``trace="joint"`` call this (``N = 1`` in practice, but shapes keep
the batch axis). Nothing here changes what a stage computes.
"""

from __future__ import annotations

import numpy as np

__all__ = ["aim_pair"]

# A candidate point counts as aimable when it lies this far off the joint's axis: at least
# 1 um, and at least this fraction of the farthest candidate's distance (a 2 mm offset beside
# a 1 m arm says little about the turn).
_MIN_OFF_AXIS = 1e-6
_REL_OFF_AXIS = 0.05


def aim_pair(origin: np.ndarray, axis: np.ndarray, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The point a joint turned and where it aimed it, ``(N, 2, 3)`` in the base frame.

    ``origin (N, 3)``, unit ``axis (N, 3)``: the joint's axis line. ``src``/``dst`` ``(N, K,
    3)``: the points the joint's least-squares aim (:func:`~dqfabrik._kernels.aim`) carried
    and where it carried them, in order of preference (the neighbour first). The first
    candidate that lies off the axis (see ``_MIN_OFF_AXIS``, ``_REL_OFF_AXIS``) is returned:
    a point on the axis has no direction in the joint's plane and tells nothing about the
    turn. If every candidate is on the axis, the first is returned.
    """
    p = src - origin[:, None, :]
    along = np.sum(p * axis[:, None, :], axis=-1, keepdims=True)
    off = np.linalg.norm(p - along * axis[:, None, :], axis=-1)  # (N, K)
    enough = off > np.maximum(_MIN_OFF_AXIS, _REL_OFF_AXIS * off.max(axis=1, keepdims=True))
    k = np.where(enough.any(axis=1), np.argmax(enough, axis=1), 0)
    rows = np.arange(len(src))
    return np.stack([src[rows, k], dst[rows, k]], axis=1)
