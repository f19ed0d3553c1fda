"""The named tuples the kernel passes around: a chain's tables, the settings of a solve, the
scratch arrays of one solve, and where a traced solve writes its rows.

Plain named tuples, so that numba compiles attribute access on them and plain Python reads
them as they are.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

Tables = namedtuple(
    "Tables", ["axes", "offsets", "lim", "samp", "passes", "wrist", "is_wrist", "shoulder"]
)
Tables.__doc__ = """A chain as arrays (base frame, metres, radians).

``axes (dof, 3)``: each joint's unit axis in its own frame. ``offsets (dof + 1, 8)``: the fixed
DQ before each joint, then the tip's. ``lim (dof, 8)`` per joint: limited (1/0), the middle
of its range as a pair (re, im), cos and sin of a quarter of the range, the middle's angle,
lower and upper limit. ``samp (dof, 2)``: the range restarts sample. ``passes (P, dof + 1)``:
the joints of each FABRIK forward/backward pass (count, then the joints, ascending).
``wrist (W,)``: the joints Algorithm 2 turns; ``is_wrist (dof,)`` the same as flags.
``shoulder (3,)``: the first joint's origin (reach is measured from it).
"""

Settings = namedtuple(
    "Settings",
    [
        "method", "orientation", "fold", "refine", "base_first", "classic",
        "tol", "half_sin_tol", "scale", "reach", "max_iter", "max_attempts", "patience",
        "slow_patience", "slow_ratio", "refine_near", "refine_damping", "min_damping",
        "residual_damping", "accept_margin", "trace",
    ],
)  # fmt: skip
Settings.__doc__ = """What one solve call fixes (see :class:`dqfabrik.options.Options`):
``method`` (a :class:`~dqfabrik.options.Method` code), whether orientation is controlled,
the options beyond the paper, the CCD variant, tolerances (m, and the sine of half the
orientation tolerance), the frame points' ``scale`` and the arm's ``reach`` (m), the budget,
the restart and refine rules, and the trace mode (0 none, 1 stages, 2 joints)."""

Scratch = namedtuple(
    "Scratch",
    [
        "frames", "shape", "rowf", "trial_frames", "base", "ident", "tmp", "conj", "m",
        "old", "pts", "goal", "axes_b", "have", "want", "wpts", "vsrc", "vdst", "aim",
        "jac", "jac2", "res", "lin_a", "lin_y", "step", "z", "trial", "best_z", "blocked",
        "order", "tgt", "rows",
    ],
)  # fmt: skip
Scratch.__doc__ = """The arrays one solve works in (made once per solve or per batch chunk)."""

SCRATCH_ELEMENTS = (
    "base", "ident", "tmp", "conj", "m", "old", "pts", "goal", "axes_b", "have", "want",
    "wpts", "vsrc", "vdst", "aim", "jac", "jac2", "res", "lin_a", "lin_y", "step", "blocked",
    "order", "tgt", "rows",
)  # fmt: skip
"""The scratch arrays that the kernel only indexes element by element (never a row of)."""

TABLE_ELEMENTS = ("axes", "lim", "samp", "wrist", "is_wrist", "shoulder")
"""The same for a chain's tables (``offsets`` and ``passes`` are read a row at a time)."""


def element_views(t: tuple, names: tuple[str, ...]) -> tuple:
    """The named tuple ``t`` with its arrays ``names`` replaced by memoryviews of the same
    memory: for plain Python only, which reads a memoryview's element as a Python float about
    twice as fast as a numpy array's (40 against 95 ns in a timeit), with the same bits. The
    compiled kernel gets the arrays themselves. A row of a 2-D memoryview cannot be taken
    (``NotImplementedError``), so only the arrays read element by element are listed."""
    return t._replace(**{name: memoryview(getattr(t, name)) for name in names})


TraceCtx = namedtuple("TraceCtx", ["tr", "mode", "rows", "q0", "tgt", "has_ori", "lim"])
TraceCtx.__doc__ = """Where rows go (:mod:`.trace`): the trace arrays, the mode, ``rows``
(row count, iteration, attempt), and what a row's errors and angles need."""


def trace_arrays(rows: int, dof: int) -> tuple:
    """Empty trace arrays for ``rows`` rows of a ``dof``-joint chain."""
    return (
        np.empty((rows, dof + 1, 8)),
        np.empty((rows, 8)),
        np.empty((rows, 4), dtype=np.int64),
        np.empty((rows, 2)),
        np.empty((rows, dof)),
        np.empty(rows),
        np.empty((max(rows, 1), 2, 3)),  # row 0 doubles as the "no aim" placeholder
        np.empty(rows),
    )
