"""Independent success check: forward kinematics of the returned joints by yourdfpy.

A benchmark counts a solve as a success only if yourdfpy (not dqfabrik's own forward
kinematics, and not the solver's reported errors) puts the tip within tolerance of the target
with every joint inside the URDF's limits. The same check serves every solver (FABRIK, CCD and
ikpy), so they are compared under one criterion.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..chain import Chain

__all__ = ["Check", "UrdfFK", "rotation_angle"]


def rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between rotation matrices ``(..., 3, 3)``, accurate near 0."""
    rel = np.swapaxes(r_a, -1, -2) @ r_b
    skew = np.stack(
        [
            rel[..., 2, 1] - rel[..., 1, 2],
            rel[..., 0, 2] - rel[..., 2, 0],
            rel[..., 1, 0] - rel[..., 0, 1],
        ],
        axis=-1,
    )
    trace = rel[..., 0, 0] + rel[..., 1, 1] + rel[..., 2, 2]
    return np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (trace - 1.0))


@dataclass(frozen=True)
class Check:
    """Errors measured by yourdfpy for ``N`` solves.

    Attributes:
        position_error: ``(N,)`` tip-to-target distance (m).
        orientation_error: ``(N,)`` tip-to-target rotation angle (rad).
        within_limits: ``(N,)`` every joint inside the URDF limits (1e-9 rad slack).
        success: ``(N,)`` within limits, position within ``tol`` and (full pose) orientation
            within ``orientation_tol``.
    """

    position_error: np.ndarray
    orientation_error: np.ndarray
    within_limits: np.ndarray
    success: np.ndarray


class UrdfFK:
    """yourdfpy forward kinematics of a chain's tip, for checking solutions."""

    def __init__(self, urdf_path: str | Path, chain: Chain) -> None:
        import yourdfpy

        self.chain = chain
        self.urdf = yourdfpy.URDF.load(str(urdf_path), load_meshes=False)
        joints = self.urdf.joint_map
        self.lower = np.array([_limit(joints[n], "lower", -np.inf) for n in chain.joint_names])
        self.upper = np.array([_limit(joints[n], "upper", np.inf) for n in chain.joint_names])

    def tip_poses(self, q: np.ndarray) -> np.ndarray:
        """``(N, 4, 4)`` tip poses in the chain's base frame for joint vectors ``q (N, dof)``."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.empty((len(q), 4, 4))
        names = self.chain.joint_names
        for i, qi in enumerate(q):
            self.urdf.update_cfg(dict(zip(names, qi.tolist())))
            out[i] = self.urdf.get_transform(self.chain.tip_link, self.chain.base_link)
        return out

    def check(
        self,
        q: np.ndarray,
        targets: np.ndarray,
        *,
        tol: float,
        orientation_tol: float | None = None,
    ) -> Check:
        """Check joint vectors ``q (N, dof)`` against ``targets``: ``(N, 4, 4)`` poses, or
        ``(N, 3)`` positions (orientation then not judged); ``orientation_tol`` None: position
        only even for poses."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        tips = self.tip_poses(q)
        targets = np.asarray(targets, dtype=float)
        if targets.shape[1:] == (4, 4):
            pos = np.linalg.norm(tips[:, :3, 3] - targets[:, :3, 3], axis=1)
            ori = rotation_angle(tips[:, :3, :3], targets[:, :3, :3])
        else:
            pos = np.linalg.norm(tips[:, :3, 3] - targets, axis=1)
            ori = np.zeros(len(q))
        inside = np.all((q >= self.lower - 1e-9) & (q <= self.upper + 1e-9), axis=1)
        ok = inside & (pos <= tol * (1 + 1e-9))
        if orientation_tol is not None and targets.shape[1:] == (4, 4):
            ok &= ori <= orientation_tol * (1 + 1e-9)
        return Check(pos, ori, inside, ok)


def _limit(joint, which: str, default: float) -> float:
    if joint.type == "continuous" or joint.limit is None:
        return default
    value = getattr(joint.limit, which)
    return default if value is None else float(value)
