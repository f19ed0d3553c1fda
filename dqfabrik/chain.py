"""A serial chain of revolute joints as plain arrays, and its forward kinematics in DQs.

Frames. The chain has ``dof`` revolute joints, numbered 0..dof-1 from the base. Joint ``j``'s
frame at angle ``q_j`` is ``F_j = F_{j-1} (.) offsets[j] (.) R(axes[j], q_j)``, with ``F_{-1}``
the base frame (identity). ``offsets[j]`` is the fixed pose of joint ``j``'s frame at zero angle
in the previous joint's frame (fixed joints of a URDF folded in), ``axes[j]`` is the joint's unit
axis in its own frame, and the tip is ``F_{dof-1} (.) offsets[dof]``. Every pose is a unit DQ in
the base frame; lengths are metres and angles radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import dq
from .errors import DQFabrikError
from .urdf import chain_fields

__all__ = ["Chain"]


def _as_offsets(offsets: np.ndarray, dof: int) -> np.ndarray:
    arr = np.asarray(offsets, dtype=float)
    if arr.shape == (dof + 1, 4, 4):
        arr = dq.from_matrix(arr)
    if arr.shape != (dof + 1, 8):
        raise DQFabrikError(
            f"offsets must have shape ({dof + 1}, 8) or ({dof + 1}, 4, 4) for {dof} joints, "
            f"got {np.shape(offsets)}"
        )
    if not np.all(np.isfinite(arr)):
        raise DQFabrikError("offsets contain NaN or inf")
    return dq.normalize(arr)


@dataclass(frozen=True, eq=False)
class Chain:
    """A serial chain of revolute joints.

    Build one from a URDF with :meth:`from_urdf`, or in code from arrays::

        Chain(axes=[[0, 0, 1], [0, 0, 1]], offsets=dq.from_translation([[0, 0, 0],
              [0.4, 0, 0], [0.3, 0, 0]]))

    Attributes:
        axes: ``(dof, 3)`` unit joint axes, each in its own joint frame.
        offsets: ``(dof + 1, 8)`` fixed unit DQs: joint ``j`` at zero angle in joint ``j-1``'s
            frame (``j = 0``: in the base frame); the last row is the tip in the last joint frame.
        lower, upper: ``(dof,)`` joint limits in radians (``-inf``/``inf`` for continuous joints).
        joint_names: names in base-to-tip order.
        base_link, tip_link: names of the base and tip frames.
        link_names, link_parents, link_offsets: links rigidly attached to the chain, for drawing:
            link ``i``'s pose is ``frames_with_base[link_parents[i]] (.) link_offsets[i]``, where
            index 0 is the base and index ``j + 1`` is joint ``j``'s frame (see :meth:`link_poses`).
    """

    axes: np.ndarray
    offsets: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    joint_names: tuple[str, ...] | None = None
    base_link: str = "base"
    tip_link: str = "tip"
    link_names: tuple[str, ...] = ()
    link_parents: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    link_offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))
    source: str | None = None

    def __post_init__(self) -> None:
        axes = np.asarray(self.axes, dtype=float)
        if axes.ndim != 2 or axes.shape[1] != 3 or axes.shape[0] == 0:
            raise DQFabrikError(f"axes must have shape (dof, 3) with dof >= 1, got {axes.shape}")
        dof = axes.shape[0]
        norms = np.linalg.norm(axes, axis=1)
        if not np.all(np.isfinite(norms)) or np.any(norms < 1e-12):
            bad = int(np.argmin(np.where(np.isfinite(norms), norms, 0.0)))
            raise DQFabrikError(f"joint {bad} has a zero-length or non-finite axis {axes[bad]}")
        axes = axes / norms[:, None]
        lower = np.full(dof, -np.inf) if self.lower is None else np.asarray(self.lower, float)
        upper = np.full(dof, np.inf) if self.upper is None else np.asarray(self.upper, float)
        if lower.shape != (dof,) or upper.shape != (dof,):
            raise DQFabrikError(
                f"lower and upper must have shape ({dof},), got {lower.shape} and {upper.shape}"
            )
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower > upper):
            raise DQFabrikError(f"joint limits must satisfy lower <= upper, got {lower}, {upper}")
        names = (
            tuple(f"joint_{j + 1}" for j in range(dof))
            if self.joint_names is None
            else tuple(self.joint_names)
        )
        if len(names) != dof or len(set(names)) != dof:
            raise DQFabrikError(f"need {dof} distinct joint names, got {names}")
        for arr in (axes, lower, upper):
            arr.setflags(write=False)
        offsets = _as_offsets(self.offsets, dof)
        offsets.setflags(write=False)
        set_ = object.__setattr__
        set_(self, "axes", axes)
        set_(self, "offsets", offsets)
        set_(self, "lower", lower)
        set_(self, "upper", upper)
        set_(self, "joint_names", names)
        set_(self, "link_parents", np.asarray(self.link_parents, dtype=np.intp))
        set_(self, "link_offsets", np.asarray(self.link_offsets, dtype=float).reshape(-1, 8))

    # ------------------------------------------------------------------------------ loading

    @classmethod
    def from_urdf(
        cls,
        urdf: str | Path | object,
        *,
        base_link: str | None = None,
        tip_link: str | None = None,
    ) -> Chain:
        """The serial chain from ``base_link`` (default: the root) to ``tip_link`` of a URDF.

        ``urdf`` is a file path or a loaded ``yourdfpy.URDF``. The default tip is the end of the
        longest path of revolute/continuous joints (see :mod:`dqfabrik.urdf`). Raises
        :class:`DQFabrikError` naming the file, joint or link when the chain cannot be built.
        """
        return cls(**chain_fields(urdf, base_link=base_link, tip_link=tip_link))

    # ----------------------------------------------------------------------------- geometry

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.axes.shape[0])

    @property
    def reach(self) -> float:
        """Sum of the distances between consecutive joint origins and to the tip (m).

        An upper bound on how far the tip can get from the first joint's origin.
        """
        return float(np.sum(np.linalg.norm(dq.translation(self.offsets[1:]), axis=-1)))

    @property
    def has_limits(self) -> np.ndarray:
        """``(dof,)`` bool: whether each joint's range is narrower than a full turn."""
        return (self.upper - self.lower) < 2 * np.pi

    def check_q(self, q: np.ndarray, name: str = "q") -> np.ndarray:
        """``q`` as a float array ``(..., dof)``; ``DQFabrikError`` on a wrong shape or NaN/inf."""
        arr = np.asarray(q, dtype=float)
        if arr.ndim == 0 or arr.shape[-1] != self.dof:
            raise DQFabrikError(
                f"{name} must have shape (..., {self.dof}) for this {self.dof}-joint chain, "
                f"got shape {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            raise DQFabrikError(f"{name} of shape {arr.shape} contains NaN or inf")
        return arr

    def clip(self, q: np.ndarray) -> np.ndarray:
        """``q`` moved inside the joint limits."""
        return np.clip(self.check_q(q), self.lower, self.upper)

    def default_q(self) -> np.ndarray:
        """Zeros moved inside the limits: the default start configuration."""
        return np.clip(np.zeros(self.dof), self.lower, self.upper)

    def joint_rotations(self, q: np.ndarray) -> np.ndarray:
        """Unit quaternions ``(..., dof, 4)``: each joint's rotation about its own axis (eq. 15)."""
        return dq.from_axis_angle(self.axes, q)

    def frames_from_rotations(self, rot: np.ndarray) -> np.ndarray:
        """Joint frames and tip ``(..., dof + 1, 8)`` in the base frame from joint rotations.

        ``rot`` is ``(..., dof, 4)``: each joint's unit quaternion about its own axis. This is
        the forward kinematics of eq. (13)-(14) as a running DQ product.
        """
        rot = np.asarray(rot, dtype=float)
        batch = rot.shape[:-2]
        out = np.empty(batch + (self.dof + 1, 8))
        # offsets[j] (.) [r, 0] = [o_r r, o_d r]: two quaternion products instead of one DQ one.
        off = self.offsets[: self.dof]
        local = np.concatenate([dq.qmul(off[:, :4], rot), dq.qmul(off[:, 4:], rot)], axis=-1)
        frame = local[..., 0, :]
        out[..., 0, :] = frame
        for j in range(1, self.dof):
            frame = dq.mul(frame, local[..., j, :])
            out[..., j, :] = frame
        out[..., self.dof, :] = dq.mul(frame, self.offsets[self.dof])
        return out

    def frames(self, q: np.ndarray) -> np.ndarray:
        """Unit DQs ``(..., dof + 1, 8)`` of every joint frame and the tip, in the base frame."""
        q = self.check_q(q)
        return self.frames_from_rotations(self.joint_rotations(q))

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Tip pose ``(..., 4, 4)`` in the base frame (metres)."""
        return dq.to_matrix(self.frames(q)[..., -1, :])

    def fk_dq(self, q: np.ndarray) -> np.ndarray:
        """Tip pose as a unit DQ ``(..., 8)`` in the base frame."""
        return self.frames(q)[..., -1, :]

    def link_poses(self, frames: np.ndarray, base: np.ndarray | None = None) -> np.ndarray:
        """Poses ``(..., L, 8)`` of :attr:`link_names` in the base frame, from ``frames``.

        ``frames`` is ``(..., dof + 1, 8)`` as returned by :meth:`frames`, or trace rows with
        their ``base (..., 8)`` poses: a detached FABRIK stage then gives every link, the base's
        own included, where that stage put it.
        """
        frames = np.asarray(frames, dtype=float)
        if base is None:
            base = dq.identity(frames.shape[:-2])
        base = np.broadcast_to(np.asarray(base, dtype=float), frames.shape[:-2] + (8,))
        with_base = np.concatenate([base[..., None, :], frames], axis=-2)
        return dq.mul(with_base[..., self.link_parents, :], self.link_offsets)

    def axes_in_base(self, frames: np.ndarray) -> np.ndarray:
        """Joint axes ``(..., dof, 3)`` in the base frame, from ``frames (..., dof + 1, 8)``."""
        return dq.qrotate(np.asarray(frames)[..., : self.dof, :4], self.axes)

    def __repr__(self) -> str:
        return (
            f"Chain(dof={self.dof}, base_link={self.base_link!r}, tip_link={self.tip_link!r}, "
            f"joints={list(self.joint_names)})"
        )
