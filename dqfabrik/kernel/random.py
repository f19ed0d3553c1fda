"""Restart samples as a function of (seed, target) only.

A target's restarts must not depend on the other targets of a batch, so that
``solve_batch(targets)[i]`` is ``solve(targets[i])``. Each target gets a 64-bit key, hashed
from the seed and the bits of the target as the caller gave it (the float64 values of the
``(3,)``, ``(8,)`` or ``(4, 4)`` array, in order); sample ``k`` of a key is the splitmix64
finaliser of ``key + (k + 1) * golden``, whose top 53 bits give a uniform number in [0, 1).
Restart ``r`` (1 for the first) of a ``dof``-joint chain uses samples ``r * dof`` to
``r * dof + dof - 1``. (In plain Python numpy's uint64 scalars wrap as numba's integers do;
the caller silences numpy's overflow warning.)
"""

from __future__ import annotations

import numpy as np

from ._compile import kernel

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
M1 = np.uint64(0xBF58476D1CE4E5B9)
M2 = np.uint64(0x94D049BB133111EB)
S30, S27, S31, S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
ONE = np.uint64(1)


@kernel
def mix(x):
    """The splitmix64 finaliser (wrapping uint64 arithmetic)."""
    x = x ^ (x >> S30)
    x = x * M1
    x = x ^ (x >> S27)
    x = x * M2
    return x ^ (x >> S31)


@kernel
def target_key(seed, raw):
    """The restart key of one target as given (``raw``: its float64 values in order)."""
    bits = raw.view(np.uint64)
    h = mix(seed + GOLDEN)
    for i in range(bits.shape[0]):
        h = mix((h ^ bits[i]) + GOLDEN)
    return h


@kernel
def uniform(key, k):
    """Sample ``k`` of ``key``, in [0, 1)."""
    x = mix(key + (np.uint64(k) + ONE) * GOLDEN)
    return float(x >> S11) * (2.0**-53)
