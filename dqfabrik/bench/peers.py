"""ikpy as a peer solver, built from the same shipped URDFs (an optional extra)."""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np

from ..chain import Chain
from ..errors import DQFabrikError

__all__ = ["IkpySolver", "ikpy_missing"]


def ikpy_missing() -> str | None:
    """``None`` if ikpy imports, else a message saying how to install it."""
    try:
        import ikpy.chain  # noqa: F401
    except ImportError as exc:
        return f"ikpy is not installed ({exc}); install the bench extra: pip install -e '.[bench]'"
    return None


class IkpySolver:
    """ikpy's ``Chain.inverse_kinematics`` on a URDF, with the revolute joints of ``chain``
    active (``active_links_mask``) and ikpy's default optimizer and stopping rules."""

    def __init__(self, urdf_path: str | Path, chain: Chain) -> None:
        import ikpy
        import ikpy.chain

        self.version = getattr(ikpy, "__version__", "?")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            probe = ikpy.chain.Chain.from_urdf_file(str(urdf_path), base_elements=[chain.base_link])
            mask = [link.joint_type in ("revolute", "continuous") for link in probe.links]
            self.ik = ikpy.chain.Chain.from_urdf_file(
                str(urdf_path), base_elements=[chain.base_link], active_links_mask=mask
            )
        self.mask = np.array(mask)
        names = [link.name for link, m in zip(self.ik.links, mask) if m]
        if tuple(names) != tuple(chain.joint_names):
            raise DQFabrikError(
                f"ikpy chain of {urdf_path} has joints {names}, dqfabrik has {chain.joint_names}"
            )
        self.chain = chain

    def _full(self, q: np.ndarray) -> np.ndarray:
        full = np.zeros(len(self.mask))
        full[self.mask] = q
        return full

    def solve(
        self, target: np.ndarray, q0: np.ndarray, full_pose: bool
    ) -> tuple[np.ndarray, float]:
        """Joint vector for a ``(4, 4)`` target (orientation used if ``full_pose``) from
        ``q0``, and the wall time of the ikpy call (s)."""
        init = self._full(q0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = time.perf_counter()
            if full_pose:
                sol = self.ik.inverse_kinematics(
                    target[:3, 3], target[:3, :3], orientation_mode="all", initial_position=init
                )
            else:
                sol = self.ik.inverse_kinematics(target[:3, 3], initial_position=init)
            seconds = time.perf_counter() - t
        return np.asarray(sol)[self.mask], seconds
