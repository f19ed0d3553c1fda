"""From a gizmo pose to a solve, and from a solve's trace to what is drawn. No viser import.

* :class:`Settings` and :class:`SolveRequest`: what the GUI and the gizmo ask for.
* :class:`Runner`: solves a request with the chosen method(s), warm-started from each method's
  previous answer (continuity) or from the initial pose (the paper's experiments).
* :class:`TraceView`: one trace as arrays for the scene (link poses per row for the mesh ghosts,
  joint points for the skeletons, which joint moved most) and text for the GUI (what a step does,
  with the paper's equations).
* :func:`error_series`, :func:`readout_markdown`: the error plot's columns and the result table.
* :func:`circle_targets`, :func:`presets`: the Figure 6 demo's path and the preset targets.
* :class:`LatestWorker`: one thread that runs only the newest job of each kind, so slow solves
  never queue up behind each other.
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

import dqfabrik
from dqfabrik import dq

from .robot import shoulder

__all__ = [
    "METHODS",
    "METHOD_COLORS",
    "METHOD_LABELS",
    "STAGE_COLORS",
    "LatestWorker",
    "Runner",
    "Settings",
    "SolveRequest",
    "Solved",
    "TraceView",
    "circle_targets",
    "error_series",
    "pose_matrix",
    "pose_parts",
    "presets",
    "ramp",
    "stage_kind",
    "readout_markdown",
    "rpy_to_wxyz",
    "wxyz_to_rpy",
]

METHODS = ("fabrik", "ccd")
METHOD_LABELS = {"fabrik": "FABRIK", "ccd": "CCD"}
METHOD_COLORS = {"fabrik": (31, 119, 180), "ccd": (214, 39, 40)}
"""RGB per method: robots overlaid in compare mode, trails, plot curves."""

STAGE_COLORS = {
    "start": (60, 60, 60),
    "forward": (255, 127, 14),
    "backward": (31, 119, 180),
    "orientation": (148, 103, 189),
    "sweep": (214, 39, 40),
    "refine": (127, 127, 127),
    "restart": (140, 86, 75),
}
"""RGB per trace stage, for the skeletons."""

FOLDED_SUFFIX = "-pose"
"""FABRIK's folded passes (target frame carried along, beyond the paper) are named
``forward-pose`` and ``backward-pose``; they draw and read like ``forward`` and ``backward``."""


def stage_kind(stage: str) -> str:
    """The stage without the folded suffix: ``"forward-pose"`` -> ``"forward"``."""
    stage = str(stage)
    return stage[: -len(FOLDED_SUFFIX)] if stage.endswith(FOLDED_SUFFIX) else stage


ERROR_FLOOR = 1e-6
"""Errors below this are drawn at this value (the plot shows log10 of the errors)."""


# --------------------------------------------------------------------------- poses


def rpy_to_wxyz(rpy_deg: np.ndarray) -> np.ndarray:
    """Quaternion ``(4,)`` of URDF roll-pitch-yaw angles in degrees (``Rz(y) Ry(p) Rx(r)``)."""
    r, p, y = np.radians(np.asarray(rpy_deg, dtype=float))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rot = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    return dq.quat_from_matrix(rot)


def wxyz_to_rpy(wxyz: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw ``(3,)`` in degrees of a unit quaternion (inverse of :func:`rpy_to_wxyz`)."""
    m = dq.quat_to_matrix(np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz))
    pitch = math.asin(float(np.clip(-m[2, 0], -1.0, 1.0)))
    if abs(m[2, 0]) < 1 - 1e-9:
        roll = math.atan2(m[2, 1], m[2, 2])
        yaw = math.atan2(m[1, 0], m[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-m[0, 1], m[1, 1])
    return np.degrees([roll, pitch, yaw])


def pose_matrix(wxyz: np.ndarray, position: np.ndarray) -> np.ndarray:
    """``(4, 4)`` pose from a gizmo's quaternion (normalised here) and position."""
    q = np.asarray(wxyz, dtype=float)
    return dq.to_matrix(dq.from_rt(q / np.linalg.norm(q), np.asarray(position, dtype=float)))


def pose_parts(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(wxyz (4,), position (3,))`` of a ``(4, 4)`` pose, for a gizmo."""
    pose = np.asarray(pose, dtype=float)
    return dq.quat_from_matrix(pose[:3, :3]), pose[:3, 3].copy()


# ------------------------------------------------------------------------ requests


@dataclass(frozen=True)
class Settings:
    """The solver panel: which method(s), tolerances, budget and switches.

    ``continuity``: start each solve from the method's previous answer (else from the initial
    pose, as in the paper's experiments). ``paper_only``: ``refine=False,
    fold_orientation=False``.
    """

    method: str = "fabrik"
    compare: bool = False
    tol: float = 1e-3
    orientation_tol: float = 1e-3
    max_iter: int = 200
    limits: bool = True
    orientation: bool = True
    paper_only: bool = False
    continuity: bool = True

    def methods(self) -> tuple[str, ...]:
        """The methods to run, the selected one first."""
        if not self.compare:
            return (self.method,)
        return (self.method,) + tuple(m for m in METHODS if m != self.method)

    def solve_kwargs(self) -> dict[str, Any]:
        """Keyword arguments for :func:`dqfabrik.solve` (all but ``method`` and ``q0``)."""
        return dict(
            orientation=self.orientation,
            limits=self.limits,
            tol=self.tol,
            orientation_tol=self.orientation_tol,
            max_iter=int(self.max_iter),
            refine=not self.paper_only,
            fold_orientation=not self.paper_only,
            trace=True,
        )


@dataclass(frozen=True)
class SolveRequest:
    """One target to solve: a ``(4, 4)`` pose in the base frame, with the settings of the moment.

    ``seq`` numbers requests per session; ``t_request`` (``time.perf_counter``) is when the
    move arrived, for latency. ``fresh``: ignore continuity once (a new robot, a reset).
    """

    target: np.ndarray
    settings: Settings
    seq: int = 0
    t_request: float = 0.0
    fresh: bool = False

    @classmethod
    def from_gizmo(
        cls, wxyz: np.ndarray, position: np.ndarray, settings: Settings, seq: int = 0
    ) -> SolveRequest:
        """The request for a gizmo at ``wxyz``, ``position``."""
        return cls(pose_matrix(wxyz, position), settings, seq, time.perf_counter())


@dataclass(frozen=True)
class Solved:
    """One method's answer to a request: the result (with its trace), its start, its time."""

    method: str
    result: dqfabrik.IKResult
    q0: np.ndarray
    ms: float


class Runner:
    """Solves requests on one chain, keeping each method's last answer for warm starts."""

    def __init__(self, chain: dqfabrik.Chain) -> None:
        self.chain = chain
        self.last_q: dict[str, np.ndarray] = {}

    def start_q(self, method: str, settings: Settings, fresh: bool = False) -> np.ndarray:
        """The start of the next solve: the previous answer (continuity) or the initial pose."""
        q = self.last_q.get(method)
        if q is None or fresh or not settings.continuity:
            q = self.chain.default_q()
        if settings.limits:
            q = np.clip(q, self.chain.lower, self.chain.upper)
        return np.array(q, dtype=float)

    def current_q(self, method: str) -> np.ndarray:
        """The last answer of ``method`` (the initial pose before any solve)."""
        q = self.last_q.get(method)
        return self.chain.default_q() if q is None else q.copy()

    def solve(self, request: SolveRequest) -> dict[str, Solved]:
        """Solve ``request`` with each of its methods (selected first); one traced solve each."""
        out = {}
        for method in request.settings.methods():
            q0 = self.start_q(method, request.settings, request.fresh)
            t0 = time.perf_counter()
            res = dqfabrik.solve(
                self.chain, request.target, method=method, q0=q0, **request.settings.solve_kwargs()
            )
            ms = (time.perf_counter() - t0) * 1e3
            self.last_q[method] = res.q.copy()
            out[method] = Solved(method, res, q0, ms)
        return out


# ---------------------------------------------------------------------------- traces


FADE_TO = np.array([205.0, 205.0, 210.0])
"""Older skeletons fade toward this light grey (not white: the background is white)."""


def ramp(n: int, first=(210, 214, 228), last=(95, 110, 155)) -> np.ndarray:
    """``(n, 3)`` uint8 colours from ``first`` (oldest) to ``last`` (newest)."""
    t = np.linspace(0.0, 1.0, n)[:, None] if n > 1 else np.ones((n, 1))
    return np.round((1 - t) * np.array(first) + t * np.array(last)).astype(np.uint8)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def joint_angles(
    chain: dqfabrik.Chain, frames: np.ndarray, q: np.ndarray, base: np.ndarray
) -> np.ndarray:
    """``(S, dof)`` joint angles per trace row: ``q`` where known, else read from the frames.

    A forward-stage row has no ``q`` (its base has left its place), but each joint's angle is
    still the twist of ``offsets[j]^-1 F_{j-1}^-1 F_j`` about its axis, with ``F_{-1}`` the
    row's (detached) base pose.
    """
    out = np.array(q, dtype=float, copy=True)
    missing = np.isnan(out).any(axis=1)
    if np.any(missing):
        fr = frames[missing]
        prev = np.concatenate([base[missing][:, None, :], fr[:, :-2]], axis=1)
        rel = dq.mul(dq.conj(prev), fr[:, :-1])  # F_{j-1}^-1 F_j, j = 0..dof-1
        local = dq.mul(dq.conj(chain.offsets[: chain.dof]), rel)
        out[missing] = dq.angle_about_axis(local[..., :4], chain.axes)
    return out


@dataclass(frozen=True)
class TraceView:
    """One method's trace, as what the scene draws and the GUI says. ``S`` rows, ``L`` links.

    Attributes:
        method: ``"fabrik"`` or ``"ccd"``.
        stage, iteration, attempt: ``(S,)`` from the trace.
        attached: ``(S,)`` bool, rows that are joint configurations (not a forward stage).
        q: ``(S, dof)`` the trace's joint angles (NaN rows for forward stages).
        link_poses: ``(S, L, 8)`` poses of ``chain.link_names`` per row (detached rows too).
        points: ``(S, dof + 2, 3)`` skeleton points: the base origin (where a forward stage
            carried it), the joint origins, the tip.
        delta: ``(S, dof)`` each joint's turn (rad) since the last row where it was known.
        moved: ``(S,)`` index of the joint that turned most in the row (-1: none).
        base_gap: ``(S,)`` how far the base has left its place (m): FABRIK's detached base.
        position_error, orientation_error: ``(S,)`` m and rad.
    """

    method: str
    joint_names: tuple[str, ...]
    stage: np.ndarray
    iteration: np.ndarray
    attempt: np.ndarray
    attached: np.ndarray
    q: np.ndarray
    link_poses: np.ndarray
    points: np.ndarray
    delta: np.ndarray
    moved: np.ndarray
    base_gap: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    settings: Settings = field(default_factory=Settings)
    q0_label: str = "the previous solution"

    @classmethod
    def build(
        cls,
        chain: dqfabrik.Chain,
        trace: dqfabrik.Trace,
        method: str,
        settings: Settings | None = None,
        q0_label: str = "the previous solution",
    ) -> TraceView:
        """Turn ``trace`` into arrays (one vectorised pass over all rows)."""
        frames = np.asarray(trace.frames)
        attached = ~np.isnan(trace.q).any(axis=1)
        base_pose = np.asarray(trace.base)
        link_poses = chain.link_poses(frames, base_pose)
        joints = dq.translation(frames)  # (S, dof + 1, 3): joint origins and tip
        base = dq.translation(base_pose)[:, None, :]
        points = np.concatenate([base, joints], axis=1)
        base_gap = np.linalg.norm(base[:, 0], axis=-1)
        angles = joint_angles(chain, frames, trace.q, base_pose)
        delta = np.full_like(angles, np.nan)
        last = np.full(chain.dof, np.nan)
        for k in range(len(angles)):
            delta[k] = _wrap(angles[k] - last)
            known = ~np.isnan(angles[k])
            last[known] = angles[k][known]
        moved = np.full(len(angles), -1, dtype=np.intp)
        mag = np.abs(np.nan_to_num(delta, nan=0.0))
        has = mag.max(axis=1, initial=0.0) > 1e-9
        moved[has] = np.argmax(mag[has], axis=1)
        return cls(
            method=method,
            joint_names=chain.joint_names,
            stage=np.asarray(trace.stage).astype(str),
            iteration=np.asarray(trace.iteration),
            attempt=np.asarray(trace.attempt),
            attached=attached,
            q=np.asarray(trace.q),
            link_poses=link_poses,
            points=points,
            delta=delta,
            moved=moved,
            base_gap=base_gap,
            position_error=np.asarray(trace.position_error),
            orientation_error=np.asarray(trace.orientation_error),
            settings=settings or Settings(method=method),
            q0_label=q0_label,
        )

    def __len__(self) -> int:
        return int(self.stage.shape[0])

    def clamp(self, k: int) -> int:
        """``k`` as a valid row index."""
        return int(min(max(int(k), 0), len(self) - 1))

    def q_at(self, k: int) -> np.ndarray:
        """Joint angles of the last configuration at or before row ``k``."""
        rows = np.flatnonzero(self.attached[: self.clamp(k) + 1])
        return self.q[rows[-1]] if rows.size else self.q[np.flatnonzero(self.attached)[0]]

    def iteration_rows(self) -> np.ndarray:
        """Indices of the last configuration row of each iteration (the start row included)."""
        rows = np.flatnonzero(self.attached)
        it = self.iteration[rows]
        keep = np.append(it[1:] != it[:-1], True)
        return rows[keep]

    def ghost_rows(self, upto: int, count: int) -> np.ndarray:
        """Up to ``count`` iteration rows at or before row ``upto``, evenly spread, last kept."""
        rows = self.iteration_rows()
        rows = rows[rows <= self.clamp(upto)]
        if count <= 0 or rows.size == 0:
            return rows[:0]
        if rows.size > count:
            pick = np.unique(np.round(np.linspace(0, rows.size - 1, count)).astype(int))
            rows = rows[pick]
        return rows

    def stage_rows(self, ghost_rows: np.ndarray, upto: int) -> np.ndarray:
        """Every row (each stage) of the iterations of ``ghost_rows``, at or before ``upto``."""
        if ghost_rows.size == 0:
            return ghost_rows
        its = np.unique(self.iteration[ghost_rows])
        rows = np.flatnonzero(np.isin(self.iteration, its))
        return rows[rows <= self.clamp(upto)]

    def skeleton(self, rows: np.ndarray, fade: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Line segments ``(N, 2, 3)`` and colours ``(N, 2, 3)`` uint8 of the rows' skeletons.

        Consecutive skeleton points are joined (zero-length links skipped); the colour is the
        stage's, faded toward light grey for older rows.
        """
        segs, cols = [], []
        n = len(rows)
        for i, k in enumerate(rows):
            p = self.points[k]
            a, b = p[:-1], p[1:]
            ok = ~np.isnan(a).any(axis=1) & (np.linalg.norm(b - a, axis=1) > 1e-6)
            colour = np.array(STAGE_COLORS.get(stage_kind(self.stage[k]), (0, 0, 0)), float)
            if fade and n > 1:
                age = (n - 1 - i) / (n - 1)
                colour = colour + 0.55 * age * (FADE_TO - colour)
            segs.append(np.stack([a[ok], b[ok]], axis=1))
            cols.append(np.broadcast_to(colour, (int(ok.sum()), 2, 3)))
        if not segs:
            return np.zeros((0, 2, 3)), np.zeros((0, 2, 3), dtype=np.uint8)
        return np.concatenate(segs), np.round(np.concatenate(cols)).astype(np.uint8)

    def ghost_instances(
        self, rows: np.ndarray, links: tuple[int, ...]
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(wxyz (L', G, 4), position (L', G, 3))`` of links ``links`` in ghost rows ``rows``."""
        poses = self.link_poses[rows][:, list(links)]  # (G, L', 8)
        poses = np.swapaxes(poses, 0, 1)
        return dq.rotation(poses), dq.translation(poses)

    def describe(self, k: int) -> str:
        """One or two sentences (markdown) on what row ``k`` does, citing the paper."""
        k = self.clamp(k)
        stage = stage_kind(self.stage[k])
        folded = str(self.stage[k]).endswith(FOLDED_SUFFIX)
        it = int(self.iteration[k])
        err = (
            f"tip {self.position_error[k] * 1e3:.1f} mm"
            + (
                f" and {math.degrees(self.orientation_error[k]):.1f}°"
                if self.settings.orientation
                else ""
            )
            + " from the target"
        )
        j = int(self.moved[k])
        turn = ""
        if j >= 0:
            turn = (
                f" **{self.joint_names[j]}** (joint {j + 1}) turned most, "
                f"{math.degrees(self.delta[k, j]):+.1f}°;"
            )
        carried = " (the target's whole frame is carried along: beyond the paper)" if folded else ""
        head = f"**Step {k}/{len(self) - 1}, iteration {it}: {self.stage[k]}.** "
        if stage == "start":
            return (
                f"**Step 0, start.** The arm at its start pose ({self.q0_label}); {err}. "
                "Press next or play to watch the solver."
            )
        if stage == "forward":
            body = (
                "Forward reaching (eq. 20-27): the end effector is put on the target (eq. 21) "
                "and the chain hangs from it; from the tip down, each joint turns about its "
                "own axis to keep the links above it where they were"
                + carried
                + f". The base has left its place by {self.base_gap[k] * 1e3:.0f} mm (orange "
                "skeleton);" + turn + " the backward stage brings the base back."
            )
        elif stage == "backward":
            body = (
                "Backward reaching (eq. 28-31): the base goes back to its place (eq. 28), then "
                "from the base up each joint turns about its axis toward the forward stage's "
                "joints (eq. 29-31), within its limits (eq. 32-33)"
                + carried
                + ";"
                + turn
                + f" {err}."
            )
        elif stage == "orientation":
            body = (
                "Orientation control (Algorithm 2, eq. 34-38): the wrist joints swing and twist "
                "the end effector toward the target's orientation, each about its own axis;"
                + turn
                + f" {err}."
            )
        elif stage == "sweep":
            body = (
                "CCD sweep: from the last joint to the first, each joint turns by the angle "
                "that best aligns the end effector with the target;" + turn + f" {err}."
            )
        elif stage == "refine":
            body = (
                "Refine (damped least squares, beyond the paper): the method came close or "
                "slowed down, so one Levenberg-Marquardt step moves every joint at once;"
                + turn
                + f" {err}."
            )
        elif stage == "restart":
            body = (
                f"Restart (attempt {int(self.attempt[k]) + 1}): the method stalled, so it starts "
                f"again from a random pose inside the limits; {err}."
            )
        else:
            body = err + "."
        return head + body


# ------------------------------------------------------------------------ plot, readout


def _per_iteration(view: TraceView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows = view.iteration_rows()
    return (
        view.iteration[rows].astype(float),
        _log(view.position_error[rows]),
        _log(view.orientation_error[rows]),
    )


def _log(err: np.ndarray) -> np.ndarray:
    return np.log10(np.maximum(np.asarray(err, dtype=float), ERROR_FLOOR))


def error_series(
    views: dict[str, TraceView], step: tuple[str, int] | None = None
) -> tuple[np.ndarray, ...]:
    """The error plot's columns: ``(x, FABRIK pos, FABRIK ori, CCD pos, CCD ori, step)``.

    ``x`` is the union of both methods' iteration numbers; a method's error after each of its
    iterations as ``log10`` of metres and radians (floored at :data:`ERROR_FLOOR`; -3 is 1 mm
    or 1 mrad), NaN where a method has no value (not run, or already done). The plot draws
    these on a linear axis, so that its labels read as exponents. ``step = (method, row)`` puts
    one marker at the position error of the configuration shown at that row (for a forward
    stage: the configuration before it).
    """
    per = {m: _per_iteration(v) for m, v in views.items()}
    xs = [p[0] for p in per.values()]
    x = np.unique(np.concatenate(xs)) if xs else np.zeros(1)
    cols = [x]
    for m in METHODS:
        pos = np.full(x.shape, np.nan)
        ori = np.full(x.shape, np.nan)
        if m in per:
            idx = np.searchsorted(x, per[m][0])
            pos[idx] = per[m][1]
            ori[idx] = per[m][2]
            if not views[m].settings.orientation:
                ori[:] = np.nan
        cols += [pos, ori]
    marker = np.full(x.shape, np.nan)
    if step is not None and step[0] in views:
        v = views[step[0]]
        before = np.flatnonzero(v.attached[: v.clamp(step[1]) + 1])
        k = int(before[-1]) if before.size else 0
        i = np.searchsorted(x, float(v.iteration[k]))
        if i < x.size and x[i] == v.iteration[k]:
            marker[i] = _log(v.position_error[k])
    cols.append(marker)
    return tuple(cols)


def readout_markdown(solved: dict[str, Solved], chain: dqfabrik.Chain) -> str:
    """A markdown table with one column per method: iterations, time, errors, convergence."""
    methods = [m for m in METHODS if m in solved]
    head = "| | " + " | ".join(METHOD_LABELS[m] for m in methods) + " |"
    rule = "|---|" + "---|" * len(methods)

    def row(name: str, fn: Callable[[Solved], str]) -> str:
        return f"| {name} | " + " | ".join(fn(solved[m]) for m in methods) + " |"

    def limits(s: Solved) -> str:
        hit = [str(j + 1) for j in np.flatnonzero(s.result.limited)]
        return "none" if not hit else "joints " + ", ".join(hit)

    lines = [
        head,
        rule,
        row("converged", lambda s: "yes" if s.result.converged else "**no**"),
        row("iterations", lambda s: str(s.result.iterations)),
        row("time", lambda s: f"{s.ms:.0f} ms"),
        row("position err.", lambda s: f"{s.result.position_error * 1e3:.2f} mm"),
        row("orient. err.", lambda s: f"{math.degrees(s.result.orientation_error):.2f}°"),
        row("limits hit", limits),
        row("attempts", lambda s: str(s.result.attempts)),
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------- targets, demo


def presets(chain: dqfabrik.Chain, seed: int = 0, samples: int = 3000) -> dict[str, np.ndarray]:
    """Preset targets ``(4, 4)``: ``"mid"``, ``"near"`` the base, ``"far"`` and ``"unreachable"``.

    Reachable presets are tip poses of sampled configurations inside the limits (so position
    and orientation can both be met), chosen by their distance from the shoulder: 30% of the
    reach (near), 60% (mid), 90% (far), tip above the base plane when possible. Unreachable is
    the far pose pushed out to 140% of the reach.
    """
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
        out[name] = poses[int(np.argmin(np.abs(dist - frac * reach)))].copy()
    far = out["far"].copy()
    direction = far[:3, 3] - sh
    norm = np.linalg.norm(direction)
    direction = direction / norm if norm > 1e-9 else np.array([1.0, 0.0, 0.0])
    far[:3, 3] = sh + 1.4 * reach * direction
    out["unreachable"] = far
    return out


def circle_targets(start: np.ndarray, radius: float, step_deg: float) -> np.ndarray:
    """``(N, 4, 4)`` targets on a horizontal circle through ``start``'s position, orientation kept.

    The circle's centre is ``radius`` from the start toward the base's vertical axis, so it
    starts where the target is and swings inward; ``N = 360 / step_deg`` points (10 or 30
    degrees apart in the paper's Figure 6), then back to the start.
    """
    start = np.asarray(start, dtype=float)
    p = start[:3, 3]
    out_dir = np.array([p[0], p[1], 0.0])
    n = np.linalg.norm(out_dir)
    out_dir = out_dir / n if n > 1e-6 else np.array([1.0, 0.0, 0.0])
    centre = p - radius * out_dir
    side = np.cross([0.0, 0.0, 1.0], out_dir)
    count = max(int(round(360.0 / step_deg)), 3)
    ang = np.radians(step_deg) * np.arange(1, count + 1)
    pts = centre + radius * (np.cos(ang)[:, None] * out_dir + np.sin(ang)[:, None] * side)
    poses = np.broadcast_to(start, (count, 4, 4)).copy()
    poses[:, :3, 3] = pts
    return poses


def tip_path(view: TraceView) -> np.ndarray:
    """``(K, 3)`` tip positions through a solve (configuration rows only): a trail piece."""
    return view.points[view.attached, -1]


# ---------------------------------------------------------------------------- worker


class LatestWorker:
    """One thread that runs the newest pending job of each kind; older pending ones are dropped.

    ``handlers`` maps a kind to a function of the job's payload; when several kinds are
    pending they run in the order of ``handlers`` (a robot switch before a solve). A submit
    never blocks, and a job never runs twice in parallel: the newest target wins.
    """

    def __init__(self, handlers: dict[str, Callable[[Any], None]], name: str = "worker") -> None:
        self._handlers = dict(handlers)
        self._pending: dict[str, Any] = {}
        self._cond = threading.Condition()
        self._running = False
        self._closed = False
        self.submitted = {k: 0 for k in handlers}
        self.ran = {k: 0 for k in handlers}
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    @property
    def dropped(self) -> dict[str, int]:
        """Jobs replaced before they ran, per kind."""
        with self._cond:
            return {k: self.submitted[k] - self.ran[k] - int(k in self._pending) for k in self.ran}

    def submit(self, kind: str, payload: Any = None) -> None:
        """Queue ``payload`` as the newest job of ``kind`` (replacing a pending one)."""
        if kind not in self._handlers:
            raise KeyError(f"unknown job kind {kind!r}; known: {list(self._handlers)}")
        with self._cond:
            if self._closed:
                return
            self._pending[kind] = payload
            self.submitted[kind] += 1
            self._cond.notify_all()

    def pending(self, kind: str) -> bool:
        """Whether a job of ``kind`` waits (a long job can check this to give way)."""
        with self._cond:
            return kind in self._pending

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until nothing is pending or running; ``False`` on timeout."""
        end = time.monotonic() + timeout
        with self._cond:
            while self._pending or self._running:
                left = end - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)
            return True

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread after the job that runs (pending jobs are dropped)."""
        with self._cond:
            self._closed = True
            self._pending.clear()
            self._cond.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._pending and not self._closed:
                    self._cond.wait()
                if self._closed:
                    self._cond.notify_all()
                    return
                kind = next(k for k in self._handlers if k in self._pending)
                payload = self._pending.pop(kind)
                self._running = True
                self.ran[kind] += 1
            try:
                self._handlers[kind](payload)
            except Exception:  # a failing job must not kill the session's worker
                traceback.print_exc()
            finally:
                with self._cond:
                    self._running = False
                    self._cond.notify_all()


def with_settings(settings: Settings, **changes: Any) -> Settings:
    """``settings`` with ``changes`` (a thin, named wrapper of ``dataclasses.replace``)."""
    return replace(settings, **changes)
