"""Where targets come from: presets per robot, the circle demo's path, planar arms. No viser.

Every preset and circle point is checked against the arm: presets are tip poses of sampled
configurations inside the limits (so position and orientation can both be met), and the
circle lies in a band of the workspace the arm can follow, clear of its base column.
"""

from __future__ import annotations

import numpy as np

import dqfabrik

from .robot import shoulder

__all__ = ["circle_targets", "plane_normal", "presets"]


_PRESETS: dict[int, tuple[dqfabrik.Chain, dict[str, np.ndarray]]] = {}
PRESET_CHECK = dict(refine=False, fold_orientation=False, tol=1e-3, orientation_tol=np.radians(0.1))
"""A reachable preset must be met by both methods in the paper's mode, from the initial pose,
within 200 iterations (the lesson's defaults): the first thing a student sees is a success."""


def _solvable(chain: dqfabrik.Chain, pose: np.ndarray) -> bool:
    q0 = chain.clip(chain.default_q())
    return all(
        dqfabrik.solve(chain, pose, method=m, q0=q0, max_iter=200, **PRESET_CHECK).converged
        for m in ("fabrik", "ccd")
    )


def presets(chain: dqfabrik.Chain, seed: int = 0, samples: int = 3000) -> dict[str, np.ndarray]:
    """Preset targets ``(4, 4)``: ``"mid"``, ``"near"`` the base, ``"far"`` and ``"unreachable"``.

    Chosen by the tip's distance from the shoulder: 30% of the reach (near), 60% (mid), 90%
    (far), tip above the base plane when possible; among the closest candidates, the first
    that both methods meet in the paper's mode (:data:`PRESET_CHECK`). Unreachable is the far
    pose pushed out to 140% of the reach. Computed once per chain.
    """
    key = id(chain)
    if key in _PRESETS and _PRESETS[key][0] is chain and seed == 0:
        return {k: v.copy() for k, v in _PRESETS[key][1].items()}
    rng = np.random.default_rng(seed)
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    qs = rng.uniform(lo, hi, size=(samples, chain.dof))
    poses = chain.fk(qs)
    tips = poses[:, :3, 3]
    sh = shoulder(chain)
    dist = np.linalg.norm(tips - sh, axis=1)
    reach = max(chain.reach, 1e-3)
    above = tips[:, 2] > 0.05 * reach
    if above.sum() >= samples // 20:
        dist = np.where(above, dist, np.inf)
    out = {}
    for name, frac in (("near", 0.3), ("mid", 0.6), ("far", 0.9)):
        order = np.argsort(np.abs(dist - frac * reach))
        pick = next((i for i in order[:8] if _solvable(chain, poses[i])), order[0])
        out[name] = poses[pick].copy()
    far = out["far"].copy()
    direction = far[:3, 3] - sh
    norm = np.linalg.norm(direction)
    direction = direction / norm if norm > 1e-9 else np.array([1.0, 0.0, 0.0])
    far[:3, 3] = sh + 1.4 * reach * direction
    out["unreachable"] = far
    if seed == 0:
        _PRESETS[key] = (chain, out)
    return {k: v.copy() for k, v in out.items()}


def plane_normal(chain: dqfabrik.Chain) -> np.ndarray | None:
    """The common axis ``(3,)`` of a planar arm (every joint axis parallel, in the base frame
    at the initial pose), or ``None`` for a spatial arm."""
    frames = chain.frames(chain.default_q())[: chain.dof]
    axes = dqfabrik.dq.qrotate(frames[:, :4], chain.axes)
    first = axes[0] / np.linalg.norm(axes[0])
    if np.all(np.abs(axes @ first) > 1 - 1e-9):
        return first * np.sign(first[np.argmax(np.abs(first))])
    return None


def circle_targets(
    chain: dqfabrik.Chain, orientation: np.ndarray, step_deg: float, seed: int = 0
) -> np.ndarray:
    """``(N, 4, 4)`` targets on a horizontal circle the arm can follow (the paper's Figure 6).

    The circle lies at the shoulder's height (a planar arm: in its plane), centred 50% of the
    reach from the base's vertical axis with a radius of 15% of the reach, so every point is
    35-65% of the reach from the axis: clear of the base column and short of full stretch.
    Points are ``step_deg`` apart (10 or 30 degrees in the paper), the last one back at the
    first; every target keeps ``orientation (3, 3)``. The circle's side is that of the
    preset "mid" target, so it starts in front of the arm.
    """
    reach = max(chain.reach, 1e-3)
    sh = shoulder(chain)
    mid = presets(chain, seed)["mid"][:3, 3]
    side = np.array([mid[0], mid[1], 0.0])
    n = np.linalg.norm(side)
    side = side / n if n > 1e-6 else np.array([1.0, 0.0, 0.0])
    centre = np.array([0.0, 0.0, sh[2]]) + 0.5 * reach * side
    across = np.cross([0.0, 0.0, 1.0], side)
    count = max(int(round(360.0 / step_deg)), 3)
    ang = np.radians(step_deg) * np.arange(count + 1)
    # Start at the point nearest the base and go round.
    pts = centre + 0.15 * reach * (-np.cos(ang)[:, None] * side + np.sin(ang)[:, None] * across)
    poses = np.broadcast_to(np.eye(4), (count + 1, 4, 4)).copy()
    poses[:, :3, :3] = orientation
    poses[:, :3, 3] = pts
    return poses
