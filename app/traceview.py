"""A solve's trace as what the scene draws and the panel says. No viser import.

:class:`TraceView` turns a :class:`dqfabrik.Trace` into arrays (link poses per row for the mesh
ghosts, joint points for the skeletons, which joint moved most) and sentences (what each step
does, citing the paper's equations). Colours per method and per stage live here too, so the
scene, the plot and the colour key agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import dqfabrik
from dqfabrik import dq
from dqfabrik.options import Method, Stage

__all__ = [
    "JACOBIAN_METHODS",
    "LESSON_METHODS",
    "METHODS",
    "css",
    "METHOD_COLORS",
    "METHOD_LABELS",
    "STAGE_COLORS",
    "TraceView",
    "VARIANTS",
    "arm_key",
    "arm_method",
    "arm_variant",
    "joint_angles",
    "ramp",
    "stage_kind",
]

METHODS = (Method.FABRIK.value, Method.CCD.value)  # the two the paper compares
LESSON_METHODS = tuple(m.value for m in Method)
"""Every method a lesson can run: the paper's two, and the Jacobian methods it names."""
JACOBIAN_METHODS = tuple(m for m in LESSON_METHODS if m not in METHODS)
METHOD_LABELS = {
    Method.FABRIK.value: "FABRIK",
    Method.CCD.value: "CCD",
    Method.DLS.value: "DLS",
    Method.PSEUDO_INVERSE.value: "Pseudo-inverse",
    Method.JACOBIAN_TRANSPOSE.value: "Jacobian transpose",
}
METHOD_COLORS = {
    Method.FABRIK.value: (31, 119, 180),
    Method.CCD.value: (214, 39, 40),
    Method.DLS.value: (188, 189, 34),
    Method.PSEUDO_INVERSE.value: (140, 86, 75),
    Method.JACOBIAN_TRANSPOSE.value: (23, 60, 110),
}
"""RGB per method: robots overlaid in compare mode, trails, plot curves."""

VARIANTS = ("paper", "beyond")
"""An arm of the side-by-side comparison of one method in the paper's form and beyond it: its
key is ``"<method>+paper"`` or ``"<method>+beyond"`` (:func:`arm_key`); an arm without a
suffix runs with the lesson's own Beyond the paper setting."""
_BEYOND_COLORS = {Method.FABRIK.value: (44, 160, 44), Method.CCD.value: (227, 119, 194)}
for _m in METHODS:
    METHOD_LABELS[f"{_m}+paper"] = f"{METHOD_LABELS[_m]} (paper)"
    METHOD_LABELS[f"{_m}+beyond"] = f"{METHOD_LABELS[_m]} (beyond)"
    METHOD_COLORS[f"{_m}+paper"] = METHOD_COLORS[_m]
    METHOD_COLORS[f"{_m}+beyond"] = _BEYOND_COLORS[_m]


def arm_key(method: str, variant: str) -> str:
    """The key of ``method``'s arm in the paper's form (``"paper"``) or beyond it."""
    return f"{method}+{variant}"


def arm_method(key: str) -> str:
    """The method an arm key runs (``"fabrik+beyond"`` -> ``"fabrik"``)."""
    return key.split("+", 1)[0]


def arm_variant(key: str) -> str | None:
    """``"paper"`` or ``"beyond"`` for a side-by-side arm, ``None`` for a plain method."""
    parts = key.split("+", 1)
    return parts[1] if len(parts) == 2 else None


STAGE_COLORS = {
    Stage.START.value: (60, 60, 60),
    Stage.FORWARD.value: (255, 127, 14),
    Stage.BACKWARD.value: (31, 119, 180),
    Stage.ORIENTATION.value: (148, 103, 189),
    Stage.SWEEP.value: (214, 39, 40),
    Stage.REFINE.value: (127, 127, 127),
    Stage.RESTART.value: (140, 86, 75),
    Stage.STEP.value: (188, 189, 34),
}
"""RGB per trace stage, for the skeletons."""

FOLDED_SUFFIX = "-pose"
"""FABRIK's folded passes (target frame carried along, beyond the paper) are named
``forward-pose`` and ``backward-pose``; they draw and read like ``forward`` and ``backward``."""


def css(rgb: tuple[int, int, int], alpha: float | None = None) -> str:
    """A colour of :data:`METHOD_COLORS` or :data:`STAGE_COLORS` for the page: ``#rrggbb``, or
    ``rgba(...)`` with ``alpha``."""
    if alpha is None:
        return "#{:02x}{:02x}{:02x}".format(*rgb)
    return f"rgba({rgb[0]}, {rgb[1]}, {rgb[2]}, {alpha})"


STAGE_TITLES = {
    Stage.START.value: "start",
    Stage.FORWARD.value: "forward reaching",
    Stage.BACKWARD.value: "backward reaching",
    Stage.ORIENTATION.value: "orientation control",
    Stage.SWEEP.value: "CCD sweep",
    Stage.REFINE.value: "refine",
    Stage.RESTART.value: "restart",
    Stage.STEP.value: "Jacobian step",
}
"""Names of the stages in the step text and the colour key."""


def stage_kind(stage: str) -> str:
    """The stage without the folded suffix: ``"forward-pose"`` -> ``"forward"``."""
    stage = str(stage)
    return stage[: -len(FOLDED_SUFFIX)] if stage.endswith(FOLDED_SUFFIX) else stage


MOVED_MIN = math.radians(0.05)
"""A joint that turned less than this in a step did not move, for the text and the dot."""

FADE_TO = np.array([205.0, 205.0, 210.0])
"""Older skeletons fade toward this light grey (not white: the background is white)."""


def ramp(n: int, first=(210, 214, 228), last=(95, 110, 155)) -> np.ndarray:
    """``(n, 3)`` uint8 colours from ``first`` (oldest) to ``last`` (newest)."""
    t = np.linspace(0.0, 1.0, n)[:, None] if n > 1 else np.ones((n, 1))
    return np.round((1 - t) * np.array(first) + t * np.array(last)).astype(np.uint8)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def pass_groups(chain: dqfabrik.Chain, options: dqfabrik.Options) -> tuple[tuple[int, ...], ...]:
    """The joints of each FABRIK forward/backward pass of one iteration, as the solver runs
    them (its tables): in the paper's method with orientation, one pass per group of position
    joints whose axes stay parallel (the paper's grouping by direction of rotation)."""
    from dqfabrik.kernel.tables import tables_for

    paper_passes = options.orientation and not options.fold_orientation
    passes = tables_for(chain, options.limits, paper_passes).passes
    return tuple(tuple(int(j) for j in row[1 : 1 + row[0]]) for row in passes)


def _pass_index(stage: np.ndarray, iteration: np.ndarray, attempt: np.ndarray) -> np.ndarray:
    """Per row, the FABRIK pass its forward or backward stage belongs to (-1 otherwise): a new
    pass begins where a forward stage follows a row of another stage, within an iteration."""
    out = np.full(len(stage), -1, dtype=np.int64)
    current, key, prev = -1, None, ""
    for k in range(len(stage)):
        kind = stage_kind(stage[k])
        here = (int(attempt[k]), int(iteration[k]))
        if here != key:
            current, key = -1, here
        if kind == "forward" and prev != "forward":
            current += 1
        if kind in ("forward", "backward"):
            out[k] = max(current, 0)
        prev = kind
    return out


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


def beside(value: float, tol: float, decimals: int) -> str:
    """``value`` with ``decimals`` decimals, or with up to four more until it no longer reads
    as its tolerance ``tol`` (same unit) does: 0.104 beside 0.1 is "0.104", not "0.1", so that
    a student sees on which side of the tolerance an error is."""
    for d in range(decimals, decimals + 5):
        shown = f"{value:.{d}f}"
        if value == tol or shown != f"{tol:.{d}f}":
            break
    return shown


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
        answer: the row holding the answer (the best configuration over all attempts).
        orientation: whether orientation was controlled (the text and plot leave it out if not).
        start_label: what the start pose was, for the first step's sentence.
        tol, orientation_tol: the tolerances the solve was held to (m, rad): an error is shown
            with the decimals that tell it from its tolerance (:func:`beside`).
        joint, turn, aim: a joint-level trace's ``(S,)`` joint per row (-1: none), its turn
            (rad) and ``(S, 2, 3)`` the point it turned and where it aimed it (base frame);
            ``None`` for a stage trace.
        groups: the joints of each FABRIK forward/backward pass of an iteration, in order (the
            paper's method: one pass per group of position joints with parallel axes; one pass
            of every joint otherwise). pass_index: ``(S,)`` which pass a forward or backward
            row belongs to (-1 for other rows).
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
    answer: int = 0
    orientation: bool = True
    start_label: str = "the start pose"
    joint: np.ndarray | None = None
    turn: np.ndarray | None = None
    aim: np.ndarray | None = None
    groups: tuple[tuple[int, ...], ...] = ()
    pass_index: np.ndarray | None = None
    damping: np.ndarray | None = None
    tol: float = 0.0
    orientation_tol: float = 0.0

    @classmethod
    def build(
        cls,
        chain: dqfabrik.Chain,
        trace: dqfabrik.Trace,
        method: str,
        orientation: bool = True,
        start_label: str = "the start pose",
        groups: tuple[tuple[int, ...], ...] = (),
        tol: float = 0.0,
        orientation_tol: float = 0.0,
    ) -> TraceView:
        """Turn ``trace`` into arrays (one vectorised pass over all rows). ``groups``: the
        joints of each FABRIK pass (:func:`pass_groups`)."""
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
        has = mag.max(axis=1, initial=0.0) > MOVED_MIN
        moved[has] = np.argmax(mag[has], axis=1)
        joint = getattr(trace, "joint", None)
        by_joint = joint is not None and np.any(np.asarray(joint) >= 0)
        if by_joint:  # a joint-level trace names the joint of each row itself
            moved = np.where(np.asarray(joint) >= 0, np.asarray(joint), -1).astype(np.intp)
        stages = np.asarray(trace.stage).astype(str)
        return cls(
            groups=tuple(tuple(int(j) for j in g) for g in groups),
            pass_index=_pass_index(stages, np.asarray(trace.iteration), np.asarray(trace.attempt)),
            damping=None if trace.damping is None else np.asarray(trace.damping),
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
            answer=int(trace.answer),
            orientation=orientation,
            start_label=start_label,
            tol=float(tol),
            orientation_tol=float(orientation_tol),
            joint=np.asarray(trace.joint) if by_joint else None,
            turn=np.asarray(trace.turn) if by_joint else None,
            aim=np.asarray(trace.aim) if by_joint else None,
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

    def refine_from(self, k: int) -> int | None:
        """The iteration at which refine took over in row ``k``'s attempt (``None``: it did not,
        up to row ``k``)."""
        k = self.clamp(k)
        same = np.flatnonzero(
            (self.attempt[: k + 1] == self.attempt[k]) & (self.stage[: k + 1] == "refine")
        )
        return int(self.iteration[same[0]]) if same.size else None

    def error_text(self, k: int) -> str:
        """``"tip 12.3 mm and 4.5° from the target"`` for row ``k`` (``"1.04 mm"`` beside a
        tolerance of 1 mm: :func:`beside`)."""
        k = self.clamp(k)
        mm = beside(self.position_error[k] * 1e3, self.tol * 1e3, 1)
        deg = beside(math.degrees(self.orientation_error[k]), math.degrees(self.orientation_tol), 1)
        ori = f" and {deg}°" if self.orientation else ""
        return f"tip {mm} mm{ori} from the target"

    def turn_text(self, k: int) -> str:
        """Which joint turned most in row ``k`` and by how much (empty if none did)."""
        j = int(self.moved[self.clamp(k)])
        if j < 0:
            return ""
        return (
            f" **{self.joint_names[j]}** (joint {j + 1}, yellow dot) turned most, "
            f"{math.degrees(self.delta[k, j]):+.1f}°."
        )

    def stage_title(self, k: int) -> str:
        """A short name for row ``k``'s stage, e.g. ``"backward reaching"``."""
        stage = stage_kind(self.stage[self.clamp(k)])
        return STAGE_TITLES.get(stage, stage)

    def joint_text(self, k: int) -> str:
        """For a joint-level row: which joint turned, by how much, and what it aimed."""
        j = int(self.joint[k])
        stage = stage_kind(self.stage[k])
        name = f"**{self.joint_names[j]}** (joint {j + 1})"
        turn = f"{math.degrees(self.turn[k]):+.1f}°"
        what = {
            "sweep": self._sweep_aim_text(k),
            "forward": "so that the link below it points at where the joint below used to be "
            "(cyan dot: where that point was carried, magenta: where it aims)",
            "backward": "so that the link above it points at where the forward stage put the "
            "next joint (cyan dot: the point it turned, magenta: where it aims)",
            "orientation": "to swing or twist the end effector's frame toward the target's "
            "(cyan: a point of the tip frame, magenta: where the target frame puts it)",
        }.get(stage, "")
        return f"{name} turned {turn} about its own axis {what}."

    def _sweep_aim_text(self, k: int) -> str:
        """What a CCD joint's dots are, from the row's own points: the cyan dot is the tip (as
        it was before the turn) or, when the tip lies on the joint's axis, the end of one of
        the tip frame's axes; with orientation control the turn is a least-squares aim."""
        tip_before = self.points[k - 1, -1] if k > 0 else self.points[k, -1]
        on_tip = self.aim is not None and np.linalg.norm(self.aim[k, 0] - tip_before) < 1e-9
        if not self.orientation:
            return "to aim the end effector (cyan dot) at the target (magenta dot)"
        if on_tip:
            return (
                "to carry the end effector's frame toward the target's, in least squares over "
                "the tip and its three axis points (cyan dot: the tip; magenta: the target)"
            )
        return (
            "to carry the end effector's frame toward the target's, in least squares over the "
            "tip and its three axis points; the tip lies on this joint's axis, so the dots are "
            "the end of one of the tip frame's axes (cyan) and where the target's frame puts it "
            "(magenta)"
        )

    def _jacobian_text(self, k: int) -> str:
        """What a Jacobian method's step did (``J``: the tip's Jacobian, ``r``: its error)."""
        method = arm_method(self.method)
        if method == Method.DLS.value:
            lam = np.nan if self.damping is None else float(self.damping[k])
            return (
                "Damped least squares: every joint moves at once by J^T (J J^T + λ² I)^-1 r "
                f"(J: the tip's Jacobian, r: its error to the target), with damping λ = "
                f"{lam * 1e3:.3g} mm; the damping shrinks after a step that lowers the error and "
                "grows after one that would not, which is then not taken."
            )
        if method == Method.PSEUDO_INVERSE.value:
            return (
                "Pseudo-inverse (Newton-Raphson): every joint moves at once by J^+ r (J: the "
                "tip's Jacobian, r: its error to the target), at most 0.5 rad per joint, within "
                "its limits."
            )
        return (
            "Jacobian transpose: every joint moves at once along J^T r (J: the tip's Jacobian, "
            "r: its error to the target), by the length that most lowers the error along that "
            "direction to first order, at most 0.5 rad per joint, within its limits."
        )

    def pass_text(self, k: int) -> str:
        """For a forward or backward row when an iteration has several passes: which pass, and
        its joints (the paper's grouping by direction of rotation)."""
        p = -1 if self.pass_index is None else int(self.pass_index[self.clamp(k)])
        if p < 0 or len(self.groups) < 2 or p >= len(self.groups):
            return ""
        names = ", ".join(self.joint_names[j] for j in self.groups[p])
        return (
            f" Pass {p + 1} of {len(self.groups)} in this iteration: the paper groups the position "
            f"joints by direction of rotation, one forward and backward pass per group of "
            f"parallel axes; this pass turns {names}."
        )

    def describe(self, k: int, head: str | None = None) -> str:
        """What row ``k`` does (markdown), citing the paper's equations; ``head`` replaces the
        bold step header."""
        k = self.clamp(k)
        stage = stage_kind(self.stage[k])
        folded = str(self.stage[k]).endswith(FOLDED_SUFFIX)
        it = int(self.iteration[k])
        err = self.error_text(k)
        turn = self.turn_text(k)
        carried = " The target's whole frame is carried along (beyond the paper)." if folded else ""
        if head is None:
            head = f"**Step {k}/{len(self) - 1}, iteration {it}: {self.stage_title(k)}.** "
        if self.joint is not None and self.joint[k] >= 0 and stage != "refine":
            return head + self.joint_text(k) + f" {err[0].upper() + err[1:]}." + self.pass_text(k)
        if stage == "start":
            return (
                f"**Step 0, start.** The arm at {self.start_label}; {err}. "
                "Press Next or Play to watch the solver, one stage at a time."
            )
        if stage == "forward":
            body = (
                "Forward reaching (eq. 20-27): the end effector is put on the target (eq. 21) "
                "and the chain hangs from it. From the tip down, each joint turns about its own "
                "axis so that the link below it points at where the joint below used to be "
                f"(orange skeleton).{carried} The base has left its place by "
                f"{self.base_gap[k] * 1e3:.0f} mm (thin orange line): the backward stage brings "
                f"it back.{turn}{self.pass_text(k)}"
            )
        elif stage == "backward":
            body = (
                "Backward reaching (eq. 28-31): the base goes back to its place (eq. 28); from "
                "the base up, each joint turns about its axis so that the link above it points "
                "at where the forward stage put the next joint (eq. 29-31), within its limits "
                f"(eq. 32-33).{carried} {err[0].upper() + err[1:]}.{turn}{self.pass_text(k)}"
            )
        elif stage == "orientation":
            body = (
                "Orientation control (Algorithm 2, eq. 34-38): the wrist joints swing and twist "
                "the end effector toward the target's orientation, each about its own axis. "
                f"{err[0].upper() + err[1:]}.{turn}"
            )
        elif stage == "sweep":
            body = (
                "CCD sweep: from the last joint to the first, each joint in turn rotates by the "
                "angle that best aligns the end effector with the target. "
                f"{err[0].upper() + err[1:]}.{turn}"
            )
        elif stage == "refine":
            since = self.refine_from(k)
            body = (
                f"Refine (beyond the paper) took over at iteration {since}: the method came "
                "close or slowed down, so a damped least-squares step moves every joint at once. "
                f"{err[0].upper() + err[1:]}.{turn}"
            )
        elif stage == "step":
            body = self._jacobian_text(k) + f" {err[0].upper() + err[1:]}.{turn}"
        elif stage == "restart":
            body = (
                f"Restart (attempt {int(self.attempt[k]) + 1}): the last attempt stalled, so the "
                f"solver starts again from a random pose inside the limits; {err}."
            )
        else:
            body = err + "."
        if k == len(self) - 1 and self.answer != k:
            body += (
                f" The answer shown is step {self.answer} (iteration "
                f"{int(self.iteration[self.answer])}), the best pose over all attempts."
            )
        return head + body
