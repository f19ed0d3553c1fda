"""Closed-form inverse kinematics where the geometry allows: Paden-Kahan subproblems.

The paper names the "Geometrical approach (Paden-Kahan subproblems)" beside the iterative
methods. For a 6-joint arm whose first two axes meet in a point (the shoulder) and whose last
three meet in another (a spherical wrist), as PUMA 560's do, Pieper's decoupling gives every
solution in closed form, written here with the product of exponentials (the chain's joint
screws at q = 0, read from the same :class:`~dqfabrik.chain.Chain`):

1. The wrist centre ``W`` stays put when the wrist joints turn, so ``exp(x1 t1) exp(x2 t2)
   exp(x3 t3) W = g_d g_0^-1 W = W_d``.
2. Turns about axes 1 and 2 keep distances to their common point ``P``, so
   ``|exp(x3 t3) W - P| = |W_d - P|``: subproblem 3 gives ``t3`` (up to two).
3. Then ``exp(x1 t1) exp(x2 t2) (exp(x3 t3) W) = W_d``: subproblem 2 gives ``t1, t2`` (up to
   two).
4. The wrist: ``exp(x4 t4) exp(x5 t5) exp(x6 t6) = g'``; a point on axis 6 off axis 5 gives
   ``t4, t5`` by subproblem 2 (up to two), and a point off axis 6 gives ``t6`` by
   subproblem 1.

Up to eight solutions; those inside the joint limits are returned. Other arms get a
:class:`NoClosedForm` that says which condition fails.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import dq
from .chain import Chain
from .errors import DQFabrikError

__all__ = ["NoClosedForm", "closed_form", "closed_form_reason"]

TOL = 1e-9


class NoClosedForm(DQFabrikError):
    """The arm has no closed form here; the message says why."""


@dataclass(frozen=True)
class _Screw:
    point: np.ndarray  # (3,) a point on the axis, base frame, q = 0
    axis: np.ndarray  # (3,) unit direction


def _rot(axis: np.ndarray, theta: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(theta) * k + (1 - np.cos(theta)) * (k @ k)


def _exp(s: _Screw, theta: float) -> np.ndarray:
    """The 4x4 rigid motion of a turn by ``theta`` about the screw's line."""
    g = np.eye(4)
    g[:3, :3] = _rot(s.axis, theta)
    g[:3, 3] = s.point - g[:3, :3] @ s.point
    return g


def _apply(g: np.ndarray, p: np.ndarray) -> np.ndarray:
    return g[:3, :3] @ p + g[:3, 3]


def _screws(chain: Chain) -> list[_Screw]:
    frames = chain.frames(np.zeros(chain.dof))
    origins = dq.translation(frames[: chain.dof])
    axes = chain.axes_in_base(frames)
    return [_Screw(o, a / np.linalg.norm(a)) for o, a in zip(origins, axes)]


def _meet(a: _Screw, b: _Screw) -> np.ndarray | None:
    """The point where two lines meet, or None (parallel lines or a gap over ``TOL``)."""
    n = np.cross(a.axis, b.axis)
    if np.linalg.norm(n) < TOL:
        return None
    # Closest points: solve a.point + s a.axis = b.point + t b.axis in least squares.
    m = np.stack([a.axis, -b.axis], axis=1)
    (s, t), *_ = np.linalg.lstsq(m, b.point - a.point, rcond=None)
    pa, pb = a.point + s * a.axis, b.point + t * b.axis
    return 0.5 * (pa + pb) if np.linalg.norm(pa - pb) < 1e-7 else None


def _on(p: np.ndarray, s: _Screw) -> bool:
    d = p - s.point
    return float(np.linalg.norm(d - (d @ s.axis) * s.axis)) < 1e-7


def closed_form_reason(chain: Chain) -> str | None:
    """Why ``chain`` has no closed form here, or None if it has one."""
    if chain.dof != 6:
        return f"a closed form needs 6 joints; this arm has {chain.dof}" + (
            " (a redundant arm has infinitely many solutions)" if chain.dof > 6 else ""
        )
    s = _screws(chain)
    shoulder = _meet(s[0], s[1])
    if shoulder is None:
        gap = _gap(s[0], s[1])
        return f"its first two axes do not meet ({gap * 1e3:.0f} mm apart): no shoulder point"
    wrist = _meet(s[3], s[4])
    if wrist is None or not _on(wrist, s[5]):
        return "its last three axes do not meet in one point: no spherical wrist"
    if _meet(s[4], s[5]) is None:
        return "its last two axes are parallel"
    return None


def _gap(a: _Screw, b: _Screw) -> float:
    n = np.cross(a.axis, b.axis)
    if np.linalg.norm(n) < TOL:
        d = b.point - a.point
        return float(np.linalg.norm(d - (d @ a.axis) * a.axis))
    return float(abs((b.point - a.point) @ n) / np.linalg.norm(n))


# ----------------------------------------------------------------------- the subproblems


def _sub1(s: _Screw, p: np.ndarray, q: np.ndarray) -> float | None:
    """theta with exp(s theta) p = q (None if the two points' projections differ)."""
    u, v = p - s.point, q - s.point
    up, vp = u - (u @ s.axis) * s.axis, v - (v @ s.axis) * s.axis
    if np.linalg.norm(up) < TOL:
        return 0.0
    return float(np.arctan2(s.axis @ np.cross(up, vp), up @ vp))


def _sub2(s1: _Screw, s2: _Screw, r: np.ndarray, p: np.ndarray, q: np.ndarray) -> list:
    """All (theta1, theta2) with exp(s1 theta1) exp(s2 theta2) p = q; the axes meet at r."""
    w1, w2 = s1.axis, s2.axis
    u, v = p - r, q - r
    c12 = w1 @ w2
    den = c12 * c12 - 1
    if abs(den) < TOL:
        return []
    alpha = (c12 * (w2 @ u) - (w1 @ v)) / den
    beta = (c12 * (w1 @ v) - (w2 @ u)) / den
    cross = np.cross(w1, w2)
    g2 = (u @ u - alpha**2 - beta**2 - 2 * alpha * beta * c12) / (cross @ cross)
    if g2 < -1e-9:
        return []
    out = []
    for gamma in {np.sqrt(max(g2, 0.0)), -np.sqrt(max(g2, 0.0))}:
        z = alpha * w1 + beta * w2 + gamma * cross + r
        t2 = _sub1(s2, p, z)
        t1 = _sub1(s1, z, q)
        out.append((t1, t2))
    return out


def _sub3(s: _Screw, p: np.ndarray, q: np.ndarray, delta: float) -> list:
    """All theta with |exp(s theta) p - q| = delta."""
    u, v = p - s.point, q - s.point
    up, vp = u - (u @ s.axis) * s.axis, v - (v @ s.axis) * s.axis
    d2 = delta**2 - (s.axis @ (p - q)) ** 2
    nu, nv = np.linalg.norm(up), np.linalg.norm(vp)
    if nu < TOL or nv < TOL:
        return []
    theta0 = np.arctan2(s.axis @ np.cross(up, vp), up @ vp)
    c = (nu**2 + nv**2 - d2) / (2 * nu * nv)
    if abs(c) > 1 + 1e-9:
        return []
    phi = np.arccos(np.clip(c, -1.0, 1.0))
    return sorted({float(theta0 - phi), float(theta0 + phi)})


def _wrap(q: np.ndarray, chain: Chain) -> np.ndarray | None:
    """``q`` with each angle moved by whole turns into the limits, or None."""
    out = q.copy()
    for j in range(len(q)):
        w = (q[j] + np.pi) % (2 * np.pi) - np.pi
        for cand in (w, w + 2 * np.pi, w - 2 * np.pi):
            if chain.lower[j] - 1e-9 <= cand <= chain.upper[j] + 1e-9:
                out[j] = cand
                break
        else:
            return None
    return out


def closed_form(chain: Chain, target: np.ndarray, limits: bool = True) -> np.ndarray:
    """Every joint vector ``(K, 6)`` (rad) that puts the tip on the ``(4, 4)`` ``target``
    (base frame), inside the limits when ``limits``; ``(0, 6)`` when none does (out of reach).
    :class:`NoClosedForm` when the arm's geometry has none (see :func:`closed_form_reason`)."""
    reason = closed_form_reason(chain)
    if reason is not None:
        raise NoClosedForm(f"no closed-form solution for this arm: {reason}")
    target = np.asarray(target, dtype=float)
    if target.shape != (4, 4) or not np.all(np.isfinite(target)):
        raise DQFabrikError(f"target must be a finite (4, 4) pose, got shape {target.shape}")
    s = _screws(chain)
    g0 = chain.fk(np.zeros(6))
    shoulder, wrist = _meet(s[0], s[1]), _meet(s[3], s[4])
    gd = target @ np.linalg.inv(g0)
    w_d = _apply(gd, wrist)
    out = []
    for t3 in _sub3(s[2], wrist, shoulder, float(np.linalg.norm(w_d - shoulder))):
        w3 = _apply(_exp(s[2], t3), wrist)
        for t1, t2 in _sub2(s[0], s[1], shoulder, w3, w_d):
            g123 = _exp(s[0], t1) @ _exp(s[1], t2) @ _exp(s[2], t3)
            g_rest = np.linalg.inv(g123) @ gd
            p6 = wrist + s[5].axis  # on axis 6, off axis 5
            for t4, t5 in _sub2(s[3], s[4], wrist, p6, _apply(g_rest, p6)):
                g45 = _exp(s[3], t4) @ _exp(s[4], t5)
                off = s[4].axis if abs(s[4].axis @ s[5].axis) < 0.9 else s[3].axis
                p = wrist + np.cross(s[5].axis, off)  # off axis 6
                t6 = _sub1(s[5], p, _apply(np.linalg.inv(g45) @ g_rest, p))
                q = np.array([t1, t2, t3, t4, t5, t6])
                q = _wrap(q, chain) if limits else (q + np.pi) % (2 * np.pi) - np.pi
                if q is None:
                    continue
                tip = chain.fk(q)
                if np.abs(tip - target).max() < 1e-6:  # the subproblems' own check
                    out.append(q)
    if not out:
        return np.zeros((0, 6))
    sols = np.array(out)
    keep = [0]
    for i in range(1, len(sols)):  # the same solution twice (a double root)
        if np.min(np.abs(sols[keep] - sols[i]).max(axis=1)) > 1e-6:
            keep.append(i)
    return sols[keep]
