"""What one solve call fixes before iterating: the chain, options, and derived tables."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import dq
from ._kernels import Limits, frame_points, z_quats
from .chain import Chain


class Recorder(Protocol):
    """Where a single solve's stages write their trace rows.

    ``record(stage, frames (1, dof + 1, 8), z (1, dof) or None, base (1, 8) = None)`` appends a
    stage row (``base``: the base frame's pose when a stage has moved it). With ``joints``
    true (``trace="joint"``) stage rows are dropped and the stages call :meth:`joint` after
    every single joint's turn instead.
    """

    joints: bool

    def __call__(
        self, stage: str, frames: np.ndarray, z: np.ndarray | None, base: np.ndarray | None = None
    ) -> None: ...

    def joint(
        self,
        stage: str,
        frames: np.ndarray,
        z: np.ndarray | None,
        base: np.ndarray | None = None,
        *,
        joint: int,
        turn: np.ndarray | None = None,
        aim: np.ndarray | None = None,
    ) -> None:
        """A joint-level row: ``joint`` turned by the half-angle pair ``turn (1,)`` (new times
        conj(old) of its pair) aiming ``aim (1, 2, 3)`` (:func:`~dqfabrik._trace.aim_pair`);
        ``joint=-1`` for a step that is no single joint's turn."""


def axis_groups(
    chain: Chain, joints: np.ndarray | None = None, tol: float = 1e-9
) -> list[list[int]]:
    """Runs of consecutive joints whose axes stay parallel in every configuration.

    The paper's steps 1-4 for several directions of rotation: PUMA and KUKA arms give
    ``[[0], [1, 2], [3], [4], [5]]`` (joint 1 about z; joints 2 and 3 about y; the wrist). Two
    consecutive joints are parallel for every ``q`` exactly when the fixed offset between them
    maps the first axis onto the second, since only rotations about those axes lie between.
    """
    joints = list(range(chain.dof)) if joints is None else [int(j) for j in joints]
    groups: list[list[int]] = []
    for j in joints:
        if groups and groups[-1][-1] == j - 1:
            prev_axis_in_j = dq.qrotate(dq.qconj(chain.offsets[j, :4]), chain.axes[j - 1])
            if abs(abs(float(prev_axis_in_j @ chain.axes[j])) - 1.0) < tol:
                groups[-1].append(j)
                continue
        groups.append([j])
    return groups


def wrist_joints(chain: Chain) -> np.ndarray:
    """The joints Algorithm 2 (orientation control) turns in the paper's method.

    The paper gives the last three joints of a 6-DOF arm, and "joint n-1" in general. Here:
    the last three joints of a chain of six or more (a 7-DOF arm keeps four for position), the
    last ``dof - 3`` of a 4- or 5-DOF chain, and the last joint of a smaller one, so that at
    least three joints (or all but one) serve position. The shipped offset-wrist arm (UR5)
    gets its last three as well: their axes span all orientations away from wrist
    singularities, as a spherical wrist's do.
    """
    k = 3 if chain.dof >= 6 else max(1, chain.dof - 3)
    return np.arange(chain.dof - k, chain.dof)


@dataclass(frozen=True)
class Context:
    """A chain and the options of one solve call, with what they imply."""

    chain: Chain
    limits: Limits
    orientation: bool
    limits_on: bool
    fold_orientation: bool
    refine: bool
    scale: float
    tol: float
    half_sin_tol: float
    orientation_tol: float
    wrist: tuple[int, ...]  # the joints Algorithm 2 turns
    passes: tuple[tuple[int, ...], ...]  # joints of each forward/backward pass, in order
    ccd_order: str = "tip-first"  # CCD sweep order (numpy only; see dqfabrik.ccd)
    ccd_aim: str = "least-squares"  # CCD aim (numpy only; see dqfabrik.ccd)

    @classmethod
    def make(
        cls,
        chain: Chain,
        *,
        orientation: bool,
        limits: bool,
        fold_orientation: bool,
        refine: bool,
        tol: float,
        orientation_tol: float,
        ccd_order: str = "tip-first",
        ccd_aim: str = "least-squares",
    ) -> Context:
        # Frame points sit a quarter of the reach from their origin (at least 5 cm): one radian
        # of orientation error then weighs like a quarter of the reach of position error.
        scale = max(0.25 * chain.reach, 0.05)
        wrist = tuple(int(j) for j in wrist_joints(chain))
        if orientation and not fold_orientation:
            # The paper's method: the position joints only, one pass per direction of rotation.
            position = [j for j in range(chain.dof) if j not in wrist] or list(range(chain.dof))
            passes = tuple(tuple(g) for g in axis_groups(chain, np.array(position)))
        else:
            passes = (tuple(range(chain.dof)),)
        return cls(
            chain=chain,
            limits=Limits.of(chain, limits),
            orientation=orientation,
            limits_on=limits,
            fold_orientation=fold_orientation,
            refine=refine,
            scale=scale,
            tol=tol,
            half_sin_tol=float(np.sin(0.5 * orientation_tol)),
            orientation_tol=orientation_tol,
            wrist=wrist,
            passes=passes,
            ccd_order=ccd_order,
            ccd_aim=ccd_aim,
        )

    @property
    def dof(self) -> int:
        return self.chain.dof

    def frames(self, z: np.ndarray) -> np.ndarray:
        """Joint frames and tip ``(N, dof + 1, 8)`` from half-angle pairs ``(N, dof)``."""
        return self.chain.frames_from_rotations(z_quats(z, self.chain.axes))

    def points(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The points and axes the stages move, from frames ``(N, dof + 1, 8)``.

        Points ``(N, dof + 8, 3)``: rows 0-3 the base frame (origin and three axis points at
        ``scale``), row ``4 + j`` joint ``j``'s origin, row ``4 + dof`` the tip, rows
        ``5 + dof ..`` the tip's three axis points. Axes ``(N, dof, 3)``: unit joint axes.
        All in the base frame.
        """
        n = len(frames)
        base = np.concatenate([np.zeros((1, 3)), self.scale * np.eye(3)], axis=0)
        pts = np.concatenate(
            [
                np.broadcast_to(base, (n, 4, 3)),
                dq.translation(frames),
                frame_points(frames[:, -1], self.scale)[:, 1:],
            ],
            axis=1,
        )
        return pts, self.chain.axes_in_base(frames)
