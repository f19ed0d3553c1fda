"""Shared test helpers: seeded samplers and pose comparisons."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dqfabrik import dq

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"


def random_quats(rng: np.random.Generator, shape: tuple[int, ...] = ()) -> np.ndarray:
    """Uniformly random unit quaternions of shape ``shape + (4,)``."""
    q = rng.normal(size=tuple(shape) + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_poses(rng: np.random.Generator, shape: tuple[int, ...] = ()) -> np.ndarray:
    """Random unit DQs of shape ``shape + (8,)``, translations within about 1 m."""
    return dq.from_rt(random_quats(rng, shape), rng.normal(size=tuple(shape) + (3,)))


def assert_dq_close(a: np.ndarray, b: np.ndarray, atol: float = 1e-9) -> None:
    """Assert DQs are the same pose: equal as whole 8-vectors up to one overall sign."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    same = np.max(np.abs(a - b), axis=-1)
    flipped = np.max(np.abs(a + b), axis=-1)
    worst = float(np.max(np.minimum(same, flipped)))
    assert worst <= atol, f"poses differ by {worst:g} (atol {atol:g})"


def joint_samples(chain, rng: np.random.Generator, n: int) -> np.ndarray:
    """``(n, dof)`` joint vectors uniformly inside the limits (continuous: within +-pi)."""
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, chain.dof))
