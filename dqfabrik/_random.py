"""Restart samples as a function of (seed, target) only, the same in the numpy and compiled paths.

A target's restarts must not depend on the other targets of a batch, so that
``solve_batch(targets)[i]`` is ``solve(targets[i])``. Each target gets a 64-bit key, hashed from
the seed and the bits of the target exactly as the caller gave it (the float64 values of the
``(3,)``, ``(8,)`` or ``(4, 4)`` array, in order); sample ``k`` of that key is the splitmix64
finaliser of ``key + (k + 1) * golden``, whose top 53 bits give a uniform number in [0, 1).
Restart ``r`` (1 for the first restart) of a ``dof``-joint chain uses samples
``r * dof .. r * dof + dof - 1``. :mod:`dqfabrik._jit` has the same functions for numba, and a
test checks that both give the same bits.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GOLDEN", "target_keys", "uniforms"]

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_UNIT = 2.0**-53


def _mix(x: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser on uint64 arrays (wrapping arithmetic)."""
    x = x ^ (x >> _S30)
    x = x * _M1
    x = x ^ (x >> _S27)
    x = x * _M2
    return x ^ (x >> _S31)


_MASK = (1 << 64) - 1
_SMALL = 4  # up to this many targets, Python integers are faster than numpy's per-call cost


def _mix_int(x: int) -> int:
    """:func:`_mix` on one Python integer (the same bits)."""
    x ^= x >> 30
    x = (x * 0xBF58476D1CE4E5B9) & _MASK
    x ^= x >> 27
    x = (x * 0x94D049BB133111EB) & _MASK
    return x ^ (x >> 31)


def target_keys(seed: int, raw: np.ndarray) -> np.ndarray:
    """``(N,)`` uint64 keys of float64 targets ``raw (N, m)`` (``m`` = 3, 8 or 16) for ``seed``."""
    bits = np.ascontiguousarray(raw, dtype=np.float64).view(np.uint64)
    if len(bits) <= _SMALL:
        golden = int(GOLDEN)
        keys = []
        for row in bits.tolist():
            h = _mix_int((int(seed) + golden) & _MASK)
            for b in row:
                h = _mix_int(((h ^ b) + golden) & _MASK)
            keys.append(h)
        return np.array(keys, dtype=np.uint64)
    with np.errstate(over="ignore"):
        h = _mix(np.full(len(bits), np.uint64(seed), dtype=np.uint64) + GOLDEN)
        for col in range(bits.shape[1]):
            h = _mix((h ^ bits[:, col]) + GOLDEN)
    return h


def uniforms(keys: np.ndarray, first: np.ndarray, count: int) -> np.ndarray:
    """``(N, count)`` uniforms in [0, 1): samples ``first[i]`` onward of key ``i``."""
    k = np.asarray(first, dtype=np.uint64)[:, None] + np.arange(count, dtype=np.uint64)
    with np.errstate(over="ignore"):
        x = _mix(keys[:, None] + (k + np.uint64(1)) * GOLDEN)
    return (x >> _S11).astype(np.float64) * _UNIT
