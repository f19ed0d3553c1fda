"""A chain and its options as the kernel's tables (plain Python, made once and reused).

Also the paper's two structural choices for a given arm: which joints Algorithm 2 turns (the
wrist), and how the position joints are grouped by direction of rotation (steps 1-4).
"""

from __future__ import annotations

import weakref

import numpy as np

from .. import dq
from ..chain import Chain
from ..options import Method, Options
from .layout import Settings, Tables

__all__ = ["axis_groups", "settings_for", "tables_for", "wrist_joints"]

PATIENCE = 8  # iterations without a 1 % gain before an attempt (or its refine) has stalled
SLOW_RATIO = 0.8  # an iteration that keeps more than this of the score is slow
SLOW_PATIENCE = 2  # slow iterations in a row before refine takes over
REFINE_NEAR = 20.0  # refine takes over within this many tolerances of the target
REFINE_DAMPING = 0.05  # refine's first damping (m)
MIN_DAMPING = 1e-4  # refine's smallest damping (m) ...
RESIDUAL_DAMPING = 0.1  # ... or this times the weighted pose error, if larger
ACCEPT_MARGIN = 1e-12  # a refine step must lower the cost by this fraction to be taken
MAX_ATTEMPTS = 25  # starts per target: q0, then seeded restarts


def axis_groups(
    chain: Chain, joints: list[int] | None = None, tol: float = 1e-9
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


def wrist_joints(chain: Chain) -> list[int]:
    """The joints Algorithm 2 (orientation control) turns in the paper's method.

    The paper gives the last three joints of a 6-DOF arm, and "joint n-1" in general. Here:
    the last three joints of a chain of six or more (a 7-DOF arm keeps four for position), the
    last ``dof - 3`` of a 4- or 5-DOF chain, and the last joint of a smaller one, so that at
    least three joints (or all but one) serve position. The shipped offset-wrist arm (UR5)
    gets its last three as well: their axes span all orientations away from wrist
    singularities, as a spherical wrist's do.
    """
    k = 3 if chain.dof >= 6 else max(1, chain.dof - 3)
    return list(range(chain.dof - k, chain.dof))


def frame_scale(chain: Chain) -> float:
    """How far frame points sit from their origin (m): a quarter of the reach, at least 5 cm,
    so that one radian of orientation error weighs like a quarter of the reach in position."""
    return max(0.25 * chain.reach, 0.05)


_TABLES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def tables_for(chain: Chain, limits: bool, paper_passes: bool) -> Tables:
    """The chain's tables with limits on or off; ``paper_passes``: one FABRIK pass per group of
    parallel position joints (the paper's method with orientation), else one pass over all."""
    per_chain = _TABLES.setdefault(chain, {})
    key = (limits, paper_passes)
    if key not in per_chain:
        per_chain[key] = _make_tables(chain, limits, paper_passes)
    return per_chain[key]


def _make_tables(chain: Chain, limits: bool, paper_passes: bool) -> Tables:
    n = chain.dof
    limited = chain.has_limits & limits
    lo = np.where(limited, chain.lower, 0.0)
    hi = np.where(limited, chain.upper, 0.0)
    mid = 0.5 * (lo + hi)
    quarter = 0.25 * (hi - lo)
    lim = np.stack(
        [
            limited.astype(float),
            np.cos(0.5 * mid),
            np.sin(0.5 * mid),
            np.cos(quarter),
            np.sin(quarter),
            mid,
            chain.lower if limits else np.full(n, -np.inf),
            chain.upper if limits else np.full(n, np.inf),
        ],
        axis=1,
    )
    samp = np.stack(
        [
            np.where(np.isfinite(chain.lower), chain.lower, -np.pi),
            np.where(np.isfinite(chain.upper), chain.upper, np.pi),
        ],
        axis=1,
    )
    wrist = wrist_joints(chain)
    if paper_passes:
        position = [j for j in range(n) if j not in wrist] or list(range(n))
        groups = axis_groups(chain, position)
    else:
        groups = [list(range(n))]
    passes = np.full((len(groups), n + 1), -1, dtype=np.int64)
    for p, joints in enumerate(groups):
        passes[p, 0] = len(joints)
        passes[p, 1 : 1 + len(joints)] = sorted(joints)
    is_wrist = np.zeros(n, dtype=np.bool_)
    is_wrist[wrist] = True
    return Tables(
        axes=np.ascontiguousarray(chain.axes, dtype=float),
        offsets=np.ascontiguousarray(chain.offsets, dtype=float),
        lim=np.ascontiguousarray(lim),
        samp=np.ascontiguousarray(samp),
        passes=passes,
        wrist=np.array(wrist, dtype=np.int64),
        is_wrist=is_wrist,
        shoulder=np.ascontiguousarray(dq.translation(chain.offsets[0]), dtype=float),
    )


def settings_for(chain: Chain, opt: Options, orientation: bool, trace: int) -> Settings:
    """The kernel's settings of ``opt`` on ``chain``; ``orientation``: whether it is controlled
    (the option, and a target that has one); ``trace``: 0, 1 (stages) or 2 (joints)."""
    return Settings(
        method=Method(opt.method).code,
        orientation=bool(orientation),
        fold=bool(opt.fold_orientation),
        refine=bool(opt.refine),
        base_first=opt.ccd_order == "base-first",
        classic=opt.ccd_aim == "classic",
        tol=float(opt.tol),
        half_sin_tol=float(np.sin(0.5 * opt.orientation_tol)),
        scale=float(frame_scale(chain)),
        reach=float(chain.reach),
        max_iter=int(opt.max_iter),
        max_attempts=MAX_ATTEMPTS,
        patience=PATIENCE,
        slow_patience=SLOW_PATIENCE,
        slow_ratio=SLOW_RATIO,
        refine_near=REFINE_NEAR,
        refine_damping=REFINE_DAMPING,
        min_damping=MIN_DAMPING,
        residual_damping=RESIDUAL_DAMPING,
        accept_margin=ACCEPT_MARGIN,
        trace=int(trace),
    )
