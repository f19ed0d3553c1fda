"""Original FABRIK (Aristidou and Lasenby 2011): joint positions as points on lines.

The algorithm the paper starts from, for the lesson's "why dual quaternions": it moves the
joint positions ``p_0 .. p_n`` (the joint origins and the tip) so that the tip reaches the
target while every link keeps its length, and knows nothing of the joints' axes or limits.

* Forward reaching: ``p_n`` onto the target; from ``n - 1`` down to 0, ``p_i`` onto the line
  through the new ``p_{i+1}`` and the old ``p_i``, at distance ``d_i`` from ``p_{i+1}``.
* Backward reaching: ``p_0`` back on the base; from 0 up, ``p_{i+1}`` onto the line through
  the new ``p_i`` and the old ``p_{i+1}``, at distance ``d_i``.
* A target farther from ``p_0`` than the summed lengths: every point onto the line from the
  base toward it (one iteration).

Gaps closed here: two points that coincide (a link of length 0, as between a spherical
wrist's joints) keep the link's last direction, or the base's x axis if it never had one.
"""

from __future__ import annotations

import math

from ._compile import kernel


@kernel(entry=True)
def point_fabrik(pts, lengths, t0, t1, t2, tol, max_iter, trace, dirs):
    """Original FABRIK on ``pts (n + 1, 3)`` (moved in place) toward the point ``t``.

    ``lengths (n,)``: the link lengths it keeps; ``dirs (n, 3)``: each link's last direction
    (scratch, read at coincident points). Writes the points after each iteration to
    ``trace[1 + k]`` (``trace[0]``: the start) while there is room. Returns the iterations.
    """
    n = lengths.shape[0]
    for i in range(n):
        link_direction(pts, i, dirs)
    keep(trace, 0, pts)
    b0, b1, b2 = pts[0, 0], pts[0, 1], pts[0, 2]
    reach = 0.0
    for i in range(n):
        reach += lengths[i]
    d0, d1, d2 = t0 - b0, t1 - b1, t2 - b2
    iters = 0
    if math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) > reach:  # out of reach: stretch toward it
        for i in range(n):
            place(pts, i + 1, i, t0, t1, t2, lengths[i], dirs, i)
        iters = 1
        keep(trace, 1, pts)
        return iters
    while iters < max_iter and tip_error(pts, t0, t1, t2) > tol:
        # Forward reaching: the tip on the target, then down the chain.
        pts[n, 0], pts[n, 1], pts[n, 2] = t0, t1, t2
        for i in range(n - 1, -1, -1):
            place(pts, i, i + 1, pts[i, 0], pts[i, 1], pts[i, 2], lengths[i], dirs, i)
        # Backward reaching: the base back in place, then up the chain.
        pts[0, 0], pts[0, 1], pts[0, 2] = b0, b1, b2
        for i in range(n):
            place(pts, i + 1, i, pts[i + 1, 0], pts[i + 1, 1], pts[i + 1, 2], lengths[i], dirs, i)
        iters += 1
        keep(trace, iters, pts)
    return iters


@kernel
def place(pts, moved, fixed, a0, a1, a2, length, dirs, link):
    """``pts[moved]`` = the point at ``length`` from ``pts[fixed]`` toward ``a``; at a
    coincidence, along link ``link``'s last direction (pointing from ``fixed`` to ``moved``
    when ``moved > fixed``)."""
    f0, f1, f2 = pts[fixed, 0], pts[fixed, 1], pts[fixed, 2]
    v0, v1, v2 = a0 - f0, a1 - f1, a2 - f2
    r = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if r > 1e-12:
        v0, v1, v2 = v0 / r, v1 / r, v2 / r
        sign = 1.0 if moved > fixed else -1.0
        dirs[link, 0], dirs[link, 1], dirs[link, 2] = sign * v0, sign * v1, sign * v2
    else:
        sign = 1.0 if moved > fixed else -1.0
        v0, v1, v2 = sign * dirs[link, 0], sign * dirs[link, 1], sign * dirs[link, 2]
    pts[moved, 0] = f0 + length * v0
    pts[moved, 1] = f1 + length * v1
    pts[moved, 2] = f2 + length * v2


@kernel
def link_direction(pts, i, dirs):
    """``dirs[i]``: the unit direction from ``pts[i]`` to ``pts[i + 1]`` (x if they meet)."""
    v0, v1, v2 = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1], pts[i + 1, 2] - pts[i, 2]
    r = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if r > 1e-12:
        dirs[i, 0], dirs[i, 1], dirs[i, 2] = v0 / r, v1 / r, v2 / r
    else:
        dirs[i, 0], dirs[i, 1], dirs[i, 2] = 1.0, 0.0, 0.0


@kernel
def tip_error(pts, t0, t1, t2):
    """Distance (m) from the tip ``pts[-1]`` to the target."""
    n = pts.shape[0] - 1
    d0, d1, d2 = pts[n, 0] - t0, pts[n, 1] - t1, pts[n, 2] - t2
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@kernel
def keep(trace, row, pts):
    """``trace[row] = pts`` if the trace has that row."""
    if row < trace.shape[0]:
        for r in range(pts.shape[0]):
            for k in range(3):
                trace[row, r, k] = pts[r, k]
