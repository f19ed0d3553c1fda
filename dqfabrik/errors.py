"""The package's one exception type."""

from __future__ import annotations


class DQFabrikError(ValueError):
    """A robot description or a request that dqfabrik cannot use, with a message saying why.

    Raised for malformed or unsupported URDFs (naming the file, joint or link), for arrays of
    the wrong shape or with NaN/inf (saying the shape it got), and for solver options that make
    no sense. It derives from ``ValueError``, so ``except ValueError`` catches it too.
    """
