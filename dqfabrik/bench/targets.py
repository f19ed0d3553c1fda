"""Seeded target sets for the benchmarks: the Table 1 database and random reachable arm poses.

Both are plain functions of a seed (``numpy.random.default_rng``), so tests and other tools
can rebuild exactly the targets a benchmark ran on.

**The Table 1 database** (:func:`scara_database`). The paper's database is "7200 points ...
only reachable targets and targets with different distances from the end effectors for
model in FIGURE 1" and says no more. This one is built for the SCARA of Figure 1 (links
0.4 m and 0.3 m, both joints about z, limits +-170 deg) and spreads its targets evenly over
both distances the paper names:

* *distance from the base* ``r`` (from joint 1's axis, in the arm's plane): the reachable
  annulus ``r_min <= r <= l1 + l2`` (``r_min = |l1 + l2 e^{i 170deg}|`` = 0.117 m, the elbow at
  its limit) is cut into ``rings`` rings of equal width (24 by default) with the same number of
  targets in each (300 of 7,200), ``r`` uniform inside its ring;
* *distance from the end effector* ``d`` (from the tip at the start configuration, zeros: the
  arm stretched along +x): uniform between the smallest and largest distance a point at
  radius ``r`` can have (``|r - 0.7|`` to ``r + 0.7``), on either side (+-y) with equal
  probability.

A candidate is kept only if it is reachable within the joint limits (checked by closed-form
IK of the 2R arm, elbow up or down) and at least ``min_start_distance`` (0.01 m, the Table 1
tolerance) from the start tip, so that no target is solved before the first iteration. All
targets lie in the arm's plane (z = 0.3 m, the top of the base column).

**Arm targets** (:func:`arm_targets`): the tip pose at joint vectors drawn uniformly inside
the limits (continuous joints within +-pi); reachable with their orientation by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import dq
from ..chain import Chain
from ..errors import DQFabrikError

__all__ = ["ArmTargets", "ScaraDatabase", "arm_targets", "scara_database", "scara_geometry"]


@dataclass(frozen=True)
class ScaraGeometry:
    """The planar 2R arm of a SCARA chain: link lengths (m), plane height (m), limits (rad)."""

    l1: float
    l2: float
    height: float
    lower: np.ndarray  # (2,)
    upper: np.ndarray  # (2,)

    @property
    def r_min(self) -> float:
        """Smallest reachable distance from joint 1's axis (elbow at its widest limit)."""
        widest = max(abs(self.lower[1]), abs(self.upper[1]))
        if widest >= np.pi:
            return abs(self.l1 - self.l2)
        return float(np.hypot(self.l1 + self.l2 * np.cos(widest), self.l2 * np.sin(widest)))

    @property
    def r_max(self) -> float:
        return self.l1 + self.l2

    def ik(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Closed-form IK of points ``xy (N, 2)``: joint vectors ``(N, 2)`` and ``ok (N,)``.

        Of the two elbow solutions, the first inside the limits is returned (elbow up first).
        """
        x, y = xy[:, 0], xy[:, 1]
        c2 = (x * x + y * y - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
        in_annulus = np.abs(c2) <= 1.0
        q2_abs = np.arccos(np.clip(c2, -1.0, 1.0))
        q = np.zeros((len(xy), 2))
        ok = np.zeros(len(xy), dtype=bool)
        for sign in (1.0, -1.0):
            q2 = sign * q2_abs
            q1 = np.arctan2(y, x) - np.arctan2(self.l2 * np.sin(q2), self.l1 + self.l2 * np.cos(q2))
            q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
            inside = (
                in_annulus
                & (q1 >= self.lower[0])
                & (q1 <= self.upper[0])
                & (q2 >= self.lower[1])
                & (q2 <= self.upper[1])
            )
            take = inside & ~ok
            q[take] = np.stack([q1, q2], axis=1)[take]
            ok |= inside
        return q, ok


def scara_geometry(chain: Chain) -> ScaraGeometry:
    """Read link lengths, plane height and limits from a SCARA-style chain (2 joints about z).

    Raises ``DQFabrikError`` if the chain is not a planar 2R arm with both axes along the
    base z axis and the tip in the plane of the joints.
    """
    if chain.dof != 2:
        raise DQFabrikError(f"a SCARA database needs a 2-joint chain, got {chain.dof} joints")
    frames = chain.frames(np.zeros(2))
    axes = chain.axes_in_base(frames)
    origins = dq.translation(frames)
    if not np.allclose(np.abs(axes[:, 2]), 1.0, atol=1e-9) or not np.allclose(
        origins[:, 2], origins[0, 2], atol=1e-9
    ):
        raise DQFabrikError("a SCARA database needs both joint axes along z, tip in their plane")
    l1 = float(np.linalg.norm(origins[1, :2] - origins[0, :2]))
    l2 = float(np.linalg.norm(origins[2, :2] - origins[1, :2]))
    if np.linalg.norm(origins[0, :2]) > 1e-9 or abs(origins[1, 1]) > 1e-9 or origins[1, 0] <= 0:
        raise DQFabrikError("a SCARA database needs joint 1 on the base z axis, link 1 along +x")
    return ScaraGeometry(l1, l2, float(origins[0, 2]), chain.lower.copy(), chain.upper.copy())


@dataclass(frozen=True)
class ScaraDatabase:
    """The Table 1 targets and how they were drawn.

    Attributes:
        positions: ``(N, 3)`` target positions in the base frame (m).
        distance_from_base: ``(N,)`` distance from joint 1's axis (m).
        distance_from_start: ``(N,)`` distance from the tip at the start configuration (m).
        ring: ``(N,)`` which distance-from-base ring (0 = innermost) the target was drawn in.
        reference_q: ``(N, 2)`` one closed-form IK solution inside the limits (rad).
        start_q: ``(2,)`` the start configuration the distances refer to.
        seed, rings, r_min, r_max, min_start_distance: the parameters.
    """

    positions: np.ndarray
    distance_from_base: np.ndarray
    distance_from_start: np.ndarray
    ring: np.ndarray
    reference_q: np.ndarray
    start_q: np.ndarray
    seed: int
    rings: int
    r_min: float
    r_max: float
    min_start_distance: float

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def describe(self) -> dict:
        """The design and its realised spread, for the benchmark's JSON."""
        d, r = self.distance_from_start, self.distance_from_base
        return {
            "n": len(self),
            "seed": self.seed,
            "rings": self.rings,
            "targets_per_ring": int(np.bincount(self.ring, minlength=self.rings).min()),
            "distance_from_base_m": [round(float(r.min()), 4), round(float(r.max()), 4)],
            "distance_from_start_m": [round(float(d.min()), 4), round(float(d.max()), 4)],
            "min_start_distance_m": self.min_start_distance,
            "start_q": self.start_q.tolist(),
            "design": (
                "distance from base uniform over equal-width rings between r_min and l1 + l2 "
                "(same count per ring); distance from the start tip uniform over what the ring "
                "allows, +-y side at random; reachable within the limits only (closed-form IK); "
                "at least min_start_distance from the start tip; all in the arm plane"
            ),
        }


def scara_database(
    n: int = 7200,
    seed: int = 0,
    *,
    chain: Chain | None = None,
    rings: int = 24,
    min_start_distance: float = 0.01,
) -> ScaraDatabase:
    """The seeded Table 1 database: ``n`` reachable targets for the SCARA of Figure 1.

    See the module docstring for the design. ``chain`` defaults to the shipped ``scara``; the
    start configuration is ``chain.default_q()`` (zeros), the solvers' default ``q0``.
    """
    if chain is None:
        from .. import robots

        chain = robots.load("scara")
    if n < 1 or rings < 1:
        raise DQFabrikError(f"need n >= 1 and rings >= 1, got n={n}, rings={rings}")
    geo = scara_geometry(chain)
    rng = np.random.default_rng(seed)
    start_q = chain.default_q()
    start = chain.fk(start_q)[:3, 3]
    r_start = float(np.hypot(start[0], start[1]))
    phi_start = float(np.arctan2(start[1], start[0]))
    edges = np.linspace(geo.r_min, geo.r_max, rings + 1)
    per_ring = np.full(rings, n // rings)
    per_ring[: n % rings] += 1
    if n < rings:  # fewer targets than rings: one each in rings spread from the inner to the outer
        per_ring[:] = 0
        per_ring[np.linspace(0, rings - 1, n).round().astype(int)] = 1
    xy_all, ring_all = [], []
    for k in range(rings):
        if per_ring[k] == 0:
            continue
        kept: list[np.ndarray] = []
        count = 0
        while count < per_ring[k]:
            m = max(64, 4 * int(per_ring[k]))
            r = rng.uniform(edges[k], edges[k + 1], m)
            d = rng.uniform(np.abs(r - r_start), r + r_start)
            cos_phi = (r * r + r_start**2 - d * d) / (2.0 * r * r_start)
            phi = phi_start + rng.choice([-1.0, 1.0], m) * np.arccos(np.clip(cos_phi, -1, 1))
            xy = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)
            _, ok = geo.ik(xy)
            ok &= np.linalg.norm(xy - start[:2], axis=1) >= min_start_distance
            kept.append(xy[ok])
            count += int(ok.sum())
        xy_all.append(np.concatenate(kept)[: per_ring[k]])
        ring_all.append(np.full(per_ring[k], k))
    xy = np.concatenate(xy_all)
    ring = np.concatenate(ring_all)
    q_ref, ok = geo.ik(xy)
    assert ok.all()
    positions = np.concatenate([xy, np.full((len(xy), 1), geo.height)], axis=1)
    return ScaraDatabase(
        positions=positions,
        distance_from_base=np.hypot(xy[:, 0], xy[:, 1]),
        distance_from_start=np.linalg.norm(positions - start, axis=1),
        ring=ring,
        reference_q=q_ref,
        start_q=start_q,
        seed=seed,
        rings=rings,
        r_min=geo.r_min,
        r_max=geo.r_max,
        min_start_distance=min_start_distance,
    )


@dataclass(frozen=True)
class ArmTargets:
    """Reachable arm targets: ``poses (N, 4, 4)`` in the base frame and the ``q (N, dof)``
    they were made from."""

    poses: np.ndarray
    q: np.ndarray

    def __len__(self) -> int:
        return int(self.poses.shape[0])

    @property
    def positions(self) -> np.ndarray:
        """``(N, 3)`` target positions (m)."""
        return self.poses[:, :3, 3]


def arm_targets(chain: Chain, n: int, seed: int = 0) -> ArmTargets:
    """``n`` tip poses of ``chain`` at joint vectors uniform inside the limits (seeded)."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    q = rng.uniform(lo, hi, size=(n, chain.dof))
    return ArmTargets(poses=chain.fk(q), q=q)
