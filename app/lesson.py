"""The lesson: one tab's state and what every user action means. No viser import.

A :class:`Lesson` holds the robot's chain, the settings, the target, the pose the next solve
starts from, each method's traced solve and the step on screen. Events go in as method calls
(a gesture's start, updates and end; a target set by a preset, snap or the typed fields; a
setting changed; the step moved; a robot chosen); what to solve comes out as a :class:`Job`
and what to show as a :class:`Display`. The viser shell (:mod:`app.session`) only binds
widgets and scene nodes to it, and runs jobs on its worker thread.

What the events mean (the rules a class relies on):

* While dragging, the arm follows: each update is a warm-started, untraced solve of the
  primary method from the previous update's answer (with refine on, so that the arm keeps up
  with the hand); the newest target wins. The gesture's start only remembers the arm's pose.
* On release, the trace on screen is the solve of the released target from the pose the arm
  had when the gesture began (or from the initial pose, when the start setting says so): a
  real convergence, never a re-solve of a target just solved.
* A setting change re-runs the trace from that same start pose, so what changes on screen is
  the effect of the switch. A rejected value leaves the previous one in force, with a message.
* Compare runs two or three methods from the same start pose and steps them together by
  iteration.
* The lesson starts in the paper's method; "beyond the paper" switches on the folded
  orientation passes and the refine stage.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from dataclasses import field as dataclass_field
from typing import Any

import numpy as np

import dqfabrik
from dqfabrik import dq
from dqfabrik.options import DEFAULT, FIELDS, PAPER, CcdOrder, Method, Options, Stage
from dqfabrik.points import PointResult

from .closedview import Closed, closed_solutions, closed_text
from .diagnosis import Diagnosis, diagnose
from .plot import PlotData, build_plot
from .pointview import PointsShown, points_shown, points_text, solve_points
from .poses import checked_pose
from .targets import circle_targets, plane_normal, presets
from .traceview import (
    LESSON_METHODS,
    METHOD_LABELS,
    METHODS,
    TraceView,
    arm_key,
    arm_method,
    arm_variant,
    pass_groups,
)

__all__ = ["Change", "Display", "Job", "Lesson", "Settings", "Solved", "run_job"]

ARM_LABEL = "its pose before this target was set"
"""Step 0's name for the start pose when it is the arm's pose at the time the target was set."""
START_CHOICES = ("arm", "initial")
"""Where a lesson's solve starts: the arm's pose when the target was set, or the initial pose."""
GRANULARITIES = ("iteration", "stage", "joint")
"""What one step of the slider is: a whole iteration, a stage (FABRIK's forward, backward,
orientation; a CCD sweep; a refine step), or a single joint's turn (``trace="joint"``)."""
CCD_ORDERS = tuple(o.value for o in CcdOrder)


@dataclass(frozen=True)
class Settings:
    """The solver settings of a lesson (SI units inside: metres and radians).

    ``beyond``: beyond the paper: FABRIK's folded orientation passes and the refine stage
    (``fold_orientation=True, refine=True``); off, the paper's Algorithm 1 and 2 and DQ CCD.
    ``compare``: the chosen method and ``compare_with`` (and ``compare_third``, when not
    ``""``) side by side, the chosen method at the gizmo; ``paper_vs_beyond``: the chosen
    method in the paper's form and beyond the paper side by side (at most one of the two is
    on).
    ``start``: ``"arm"`` or ``"initial"`` (see :data:`START_CHOICES`). ``granularity``: one
    of :data:`GRANULARITIES`. ``ccd_order``: CCD's sweep, from the tip (the paper's) or from
    the base. ``points``: original point FABRIK drawn over DQ FABRIK's arm, stepped together
    (method FABRIK, no comparison). ``closed``: the target's closed-form solutions drawn as
    faint arms, and which one each method ended at.
    """

    method: str = "fabrik"
    compare: bool = False
    compare_with: str = "ccd"
    compare_third: str = ""
    paper_vs_beyond: bool = False
    tol: float = 1e-3
    orientation_tol: float = math.radians(0.1)
    max_iter: int = 200
    limits: bool = True
    orientation: bool = True
    beyond: bool = False
    start: str = "arm"
    granularity: str = "stage"
    ccd_order: str = "tip-first"
    points: bool = False
    closed: bool = False

    def methods(self) -> tuple[str, ...]:
        """The arms to run, by key: the method; when comparing, the method and the one or two
        it is compared with (distinct, the method first); the method's paper and beyond arms
        (:func:`~app.traceview.arm_key`) side by side."""
        if self.paper_vs_beyond:
            return (arm_key(self.method, "paper"), arm_key(self.method, "beyond"))
        if not self.compare:
            return (self.method,)
        out = [self.method]
        for m in (self.compare_with, self.compare_third):
            if m and m not in out:
                out.append(m)
        if len(out) == 1:  # compared with itself: the paper's other method
            out.append(next(m for m in METHODS if m != self.method))
        return tuple(out)

    @property
    def comparing(self) -> bool:
        """Two arms side by side (either comparison)."""
        return self.compare or self.paper_vs_beyond

    def arm_options(self, key: str) -> Options:
        """The solver options of the arm ``key``: :meth:`options` with its method, and for a
        paper or beyond arm the refine stage and the folded passes off or on."""
        out = self.options().replace(method=arm_method(key))
        variant = arm_variant(key)
        if variant is not None:
            on = variant == "beyond"
            out = out.replace(refine=on, fold_orientation=on)
        return out

    def options(self) -> Options:
        """The solver options: the paper's method (:data:`dqfabrik.PAPER`), or beyond the paper
        the library's default (:data:`dqfabrik.DEFAULT`), with this lesson's method,
        tolerances, budget, limits, orientation and CCD order."""
        return (DEFAULT if self.beyond else PAPER).replace(
            method=self.method,
            orientation=self.orientation,
            limits=self.limits,
            tol=self.tol,
            orientation_tol=self.orientation_tol,
            max_iter=int(self.max_iter),
            ccd_order=self.ccd_order,
        )

    def solve_kwargs(self) -> dict[str, Any]:
        """:meth:`options` as keyword arguments of :func:`dqfabrik.solve` (without method and
        seed, which each call sets)."""
        kw = self.options().to_dict()
        del kw["method"], kw["seed"]
        return kw


def default_differences() -> str:
    """What the app's defaults change from the library's preset of the same method, as a
    sentence for the panel (empty if nothing)."""
    mine = Settings().options()
    parts = []
    for name, (app_value, lib_value) in mine.differences(PAPER).items():
        field = FIELDS.get(name)
        if field is None:
            parts.append(f"{name} {app_value} (library {lib_value})")
            continue
        unit = f" {field.unit}" if field.unit and field.unit != "iterations" else ""
        parts.append(
            f"{field.label.lower()} {field.shown(app_value):.4g}{unit} "
            f"(library {field.shown(lib_value):.4g}{unit})"
        )
    if not parts:
        return ""
    return "The app's defaults differ from `dqfabrik.PAPER`: " + ", ".join(parts) + "."


# The panel's number fields and the options they show (units and ranges: dqfabrik.options
# FIELDS). Numbers are range-checked here, on the server, whatever the page sent.
_NUMBERS = {"tol_mm": "tol", "orientation_tol_deg": "orientation_tol", "max_iter": "max_iter"}
_FLAGS = ("compare", "paper_vs_beyond", "points", "closed", "limits", "orientation", "beyond")


def display_value(settings: Settings, name: str) -> Any:
    """The value of panel field ``name`` in the panel's units."""
    if name in _NUMBERS:
        attr = _NUMBERS[name]
        return FIELDS[attr].shown(getattr(settings, attr))
    return getattr(settings, name)


@dataclass(frozen=True)
class Change:
    """The outcome of a setting change: accepted or not, a message for the panel, a job."""

    accepted: bool
    message: str
    job: Job | None


@dataclass(frozen=True)
class Job:
    """A solve to run: ``kind`` is ``"follow"`` (during a drag: untraced, primary method) or
    ``"lesson"`` (traced, every method of the settings, from ``q0``)."""

    kind: str
    seq: int
    target: np.ndarray  # (4, 4) base frame
    q0: np.ndarray  # (dof,) rad
    settings: Settings
    t_request: float


@dataclass(frozen=True)
class Solved:
    """One method's answer to a job: the result (with its trace for lesson jobs), its time,
    and for a lesson job that missed its target, why (:func:`app.diagnosis.diagnose`); with
    point FABRIK on, its traced run from the same start (FABRIK's arm only)."""

    method: str
    result: dqfabrik.IKResult
    q0: np.ndarray
    ms: float
    diagnosis: Diagnosis = Diagnosis()
    points: PointResult | None = None


def run_job(chain: dqfabrik.Chain, job: Job, compiled: bool | None = None) -> dict[str, Solved]:
    """Solve ``job`` on ``chain`` (pure: no lesson state is touched). ``compiled``: as
    :func:`dqfabrik.solve`'s (``None``: whichever path is ready; both give the same answers)."""
    keys = job.settings.methods() if job.kind == "lesson" else (job.settings.methods()[0],)
    out = {}
    for key in keys:
        options = job.settings.arm_options(key)
        if job.kind == "follow":
            # Following a drag is the arm keeping up with the hand, not the lesson: it uses the
            # quickest settings (refine and folded passes on); the release shows the chosen
            # method.
            options = options.replace(refine=True, fold_orientation=True)
        t0 = time.perf_counter()
        res = dqfabrik.solve(
            chain, job.target, options, q0=job.q0, trace=_trace_mode(job), compiled=compiled
        )
        ms = (time.perf_counter() - t0) * 1e3
        why = Diagnosis()
        if job.kind == "lesson" and not res.converged:  # the checks its reason names
            why = diagnose(chain, res, job.target, job.q0, options, compiled)
        points = None
        if job.kind == "lesson" and job.settings.points and key == Method.FABRIK.value:
            s = job.settings
            points = solve_points(chain, job.target, job.q0, s.tol, s.max_iter)
        out[key] = Solved(key, res, job.q0, ms, why, points)
    return out


def _trace_mode(job: Job) -> bool | str:
    if job.kind != "lesson":
        return False
    return "joint" if job.settings.granularity == "joint" else True


@dataclass(frozen=True)
class Display:
    """What the page shows now.

    Attributes:
        following: a drag is in progress: the arms follow, no trace is shown.
        q: each arm's configuration (rad), the primary method first; in compare mode FABRIK's
            arm stands at the gizmo and CCD's beside it.
        views: each method's trace view (empty before the first lesson solve).
        rows: the trace row shown per method.
        step, last_step: the step slider (rows in single mode, iterations in compare mode).
        text: what the step does (markdown). reasons: per method, why the target was not met
            ("" when it was). out_of_reach: draw the reach sphere.
        plot: the error plot. offer: per method that failed in the paper's method where
            Beyond the paper converges from the same start, its iterations (the panel offers
            the switch).
        points: point FABRIK at this step (None when it is off); points_text, points_rows:
            what the panel says of it (:func:`app.pointview.points_text`).
        closed: the closed-form solutions (None when they are off); closed_text: what the
            panel says of them (:func:`app.closedview.closed_text`).
    """

    following: bool
    q: dict[str, np.ndarray]
    views: dict[str, TraceView]
    rows: dict[str, int]
    step: int
    last_step: int
    text: str
    reasons: dict[str, str]
    out_of_reach: bool
    plot: PlotData | None
    offer: dict[str, int] = dataclass_field(default_factory=dict)
    points: PointsShown | None = None
    points_text: str = ""
    points_rows: list[list[str]] = dataclass_field(default_factory=list)
    closed: Closed | None = None
    closed_text: str = ""


class Lesson:
    """One tab's lesson on ``chain``; see the module docstring for what each event means."""

    def __init__(self, chain: dqfabrik.Chain, settings: Settings | None = None) -> None:
        self.settings = settings or Settings()
        self._orientation_wanted = self.settings.orientation
        self._seq = 0
        self._lesson_seq = 0
        self.set_robot(chain)

    # ------------------------------------------------------------------ robot, target

    def set_robot(self, chain: dqfabrik.Chain) -> Job:
        """A new robot: everything restarts at its initial pose, target on its "mid" preset."""
        self.chain = chain
        self.initial_q = chain.clip(chain.default_q())
        self.arm_q = self.initial_q.copy()
        self.origin_q = self.initial_q.copy()
        self.origin_label = "the initial pose"
        self.follow_q: np.ndarray | None = None
        self.dragging = False
        self.releasing = False  # let go; the release's lesson solve not yet taken
        self._grab_seq = 0
        self._grab_target = np.eye(4)
        self._pending_step: int | None = None
        self.teaching = False
        self.teach_q = self.initial_q.copy()
        self._origin_before = (self.origin_q, self.origin_label)
        self._arm_before = self.arm_q
        self.solved: dict[str, Solved] = {}
        self.views: dict[str, TraceView] = {}
        self.closed: Closed | None = None
        self.step = 0
        self.home = dq.translation(chain.offsets[0])
        self.bound = 3.0 * (chain.reach + float(np.linalg.norm(self.home))) + 1.0
        self.planar = plane_normal(chain)
        self.presets = presets(chain)
        # A planar arm cannot hold an orientation out of its plane: position targets; the
        # choice comes back with the next spatial arm.
        wanted = self._orientation_wanted and self.planar is None
        self.settings = replace(self.settings, orientation=wanted)
        self.target = self.presets["mid"].copy()
        return self._lesson_job()

    def set_target(self, pose: np.ndarray) -> Job:
        """A target from a preset, snap, the typed fields or a lone gizmo update: solve it from
        the arm's pose now. The target on screen again (a preset clicked twice) replays the
        lesson from its start instead of re-solving from its own answer."""
        self.dragging = False
        self.teaching = False
        if self.views and np.allclose(pose, self.target, atol=1e-12):
            return self.rerun()
        self.origin_q = self.arm_q.copy()
        self.origin_label = ARM_LABEL
        self.target = np.array(pose, dtype=float)
        return self._lesson_job()

    def set_target_from(self, pose: np.ndarray, q0: np.ndarray, label: str) -> Job:
        """A target solved from the start pose ``q0`` (rad), which step 0 calls ``label``: a
        target loaded from an experiment, from the pose the run started at."""
        self.dragging = False
        self.teaching = False
        self.target = np.array(pose, dtype=float)
        self.origin_q = np.array(q0, dtype=float)
        self.origin_label = label
        if self.settings.start == "initial" and not np.array_equal(self.origin_q, self.initial_q):
            self.settings = replace(self.settings, start="arm")
        return self._lesson_job()

    def restore(self, saved: dict) -> Job:
        """Open a checked saved lesson (:func:`app.lessons.check`) on this robot: its settings,
        target and start pose; the step is shown once its solve is in."""
        settings = replace(Settings(), **saved["settings"])
        self._orientation_wanted = settings.orientation
        if self.planar is not None:
            settings = replace(settings, orientation=False)
        self.settings = settings
        self.target = np.array(saved["target"], dtype=float)
        q = saved.get("start_q")
        if q is not None and np.shape(q) == (self.chain.dof,):
            self.origin_q = np.array(q, dtype=float)
            self.origin_label = "the saved lesson's start pose"
            if self.settings.start == "initial" and not np.array_equal(
                self.origin_q, self.initial_q
            ):  # saved from another initial pose: the saved pose is the start
                self.settings = replace(self.settings, start="arm")
        else:
            self.origin_q = self.arm_q.copy()
            self.origin_label = ARM_LABEL
        self.dragging = False
        self.teaching = False
        self._pending_step = int(saved.get("step", 0))
        return self._lesson_job()

    def check_pose(self, wxyz: object, position: object) -> np.ndarray:
        """The ``(4, 4)`` target of an untrusted gizmo pose (raises :class:`BadPose`)."""
        return checked_pose(wxyz, position, self.bound)

    # ------------------------------------------------------------------------ gesture

    # ------------------------------------------------------------------------- teach

    def teach(self, q: object) -> np.ndarray:
        """Pose the arm by hand at joint angles ``q`` (rad; clipped to the limits when they are
        on); the lesson's trace waits until a target or a start pose is chosen."""
        try:
            arr = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("joint angles must be numbers") from None
        if arr.shape != (self.chain.dof,) or not np.all(np.isfinite(arr)):
            raise ValueError(f"joint angles must be {self.chain.dof} finite numbers")
        self.teach_q = self.chain.clip(arr) if self.settings.limits else arr
        self.teaching = True
        return self.teach_q

    def use_as_start(self) -> Job:
        """The taught pose becomes the start pose: the lesson re-runs from it."""
        self.origin_q = self.teach_q.copy()
        self.origin_label = "the pose set on the Joints sliders (Use as start pose)"
        self.settings = replace(self.settings, start="arm")
        self.teaching = False
        return self._lesson_job()

    def use_as_target(self) -> Job:
        """The taught pose's tip becomes the target, solved from the arm's pose before."""
        self.teaching = False
        return self.set_target(self.chain.fk(self.teach_q))

    def gesture_start(self) -> None:
        """The user grabbed the gizmo: remember the arm's pose (the release solves from it)."""
        self.teaching = False
        self.dragging = True
        self._origin_before = (self.origin_q.copy(), self.origin_label)
        self._arm_before = self.arm_q.copy()
        self.origin_q = self.arm_q.copy()
        self.origin_label = "its pose when the drag began"
        self.follow_q = self.arm_q.copy()
        self._grab_target = self.target.copy()
        self._grab_seq = self._seq

    def gesture_update(self, pose: np.ndarray) -> Job:
        """The gizmo moved to ``pose (4, 4)``: the arm follows (warm-started, untraced). An
        update outside a gesture (a script, a test) is a target of its own."""
        if not self.dragging:
            return self.set_target(pose)
        self.target = np.array(pose, dtype=float)
        self._seq += 1
        q0 = self.follow_q if self.follow_q is not None else self.arm_q
        return Job("follow", self._seq, self.target, q0.copy(), self.settings, time.perf_counter())

    def gesture_end(self, pose: np.ndarray | None = None) -> Job | None:
        """The user let go at ``pose`` (or the last update's pose): the traced solve of the
        released target from the pose the gesture began at. A grab and release without a move
        solves nothing: the trace on screen stays."""
        was_dragging = self.dragging
        self.dragging = False
        if pose is not None:
            self.target = np.array(pose, dtype=float)
        if not was_dragging:
            self.origin_q = self.arm_q.copy()
            self.origin_label = ARM_LABEL
        elif np.allclose(self.target, self._grab_target, atol=1e-12) and self.views:
            # Nothing moved: the lesson is as it was before the grab.
            (self.origin_q, self.origin_label), self.arm_q = self._origin_before, self._arm_before
            self.follow_q = None
            return None
        job = self._lesson_job()
        self.releasing = was_dragging
        return job

    # ----------------------------------------------------------------------- settings

    def change(self, name: str, value: Any) -> Change:
        """Set panel field ``name`` (panel units: mm, degrees) after checking it; an accepted
        change re-runs the trace from the same start pose."""
        try:
            new = self._changed(name, value)
        except ValueError as exc:
            return Change(False, str(exc), None)
        if name == "orientation":
            self._orientation_wanted = new.orientation
        if new == self.settings:
            return Change(True, "", None)
        self.settings = new
        return Change(True, "", self._lesson_job())

    def _changed(self, name: str, value: Any) -> Settings:
        if name in _NUMBERS:
            attr = _NUMBERS[name]
            if isinstance(value, bool | np.bool_):
                raise ValueError(f"{value!r} is not a number")
            try:
                number = float(value)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f"{value!r} is not a number") from None
            return replace(self.settings, **{attr: FIELDS[attr].si(number)})
        if name == "method":
            if value not in LESSON_METHODS:
                raise ValueError(f"must be one of {', '.join(LESSON_METHODS)}")
            # The paper and beyond arms differ for FABRIK and CCD only.
            old = self.settings
            side = old.paper_vs_beyond and value in METHODS
            points = old.points and value == Method.FABRIK.value
            # The arm that had the new method takes the old one: the compared set stays.
            other = old.method if old.compare_with == value else old.compare_with
            third = old.method if old.compare_third == value else old.compare_third
            return replace(
                old, method=value, paper_vs_beyond=side, points=points, compare_with=other,
                compare_third=third,
            )  # fmt: skip
        if name in ("compare_with", "compare_third"):
            allowed = LESSON_METHODS if name == "compare_with" else ("",) + LESSON_METHODS
            if value not in allowed:
                raise ValueError(f"must be one of {', '.join(m or 'none' for m in allowed)}")
            s = self.settings
            if value == s.method:
                raise ValueError(f"{METHOD_LABELS[value]} is the method")
            # Each of the two may not be the other one's method.
            if name == "compare_with" and value and value == s.compare_third:
                raise ValueError(f"{METHOD_LABELS[value]} is the third arm already")
            if name == "compare_third" and value and value == s.compare_with:
                raise ValueError(f"{METHOD_LABELS[value]} is compared already")
            return replace(s, **{name: value})
        for choice, options in (
            ("start", START_CHOICES),
            ("granularity", GRANULARITIES),
            ("ccd_order", CCD_ORDERS),
        ):
            if name == choice:
                if value not in options:
                    raise ValueError(f"must be one of {', '.join(options)}")
                return replace(self.settings, **{name: value})
        if name in _FLAGS:
            if not isinstance(value, bool | np.bool_):
                raise ValueError("must be on or off")
            if name == "orientation" and value and self.planar is not None:
                raise ValueError("a planar arm follows positions only")
            new = replace(self.settings, **{name: bool(value)})
            if value and name == "paper_vs_beyond" and new.method not in METHODS:
                raise ValueError(
                    f"Beyond the paper changes FABRIK and CCD only (refine and the folded "
                    f"passes): {METHOD_LABELS[new.method]} is the same either way"
                )
            if value and name == "points" and new.method != Method.FABRIK.value:
                raise ValueError(
                    "point FABRIK is drawn beside DQ FABRIK: choose FABRIK as the method first"
                )
            if value and name == "compare":  # one comparison at a time
                new = replace(new, paper_vs_beyond=False, points=False)
            elif value and name == "paper_vs_beyond":
                new = replace(new, compare=False, points=False)
            elif value and name == "points":
                new = replace(new, compare=False, paper_vs_beyond=False)
            return new
        raise ValueError(f"unknown setting {name!r}")

    # -------------------------------------------------------------------------- jobs

    def start_q(self) -> np.ndarray:
        """Where the next lesson solve starts (inside the limits when they are on)."""
        q = self.origin_q if self.settings.start == "arm" else self.initial_q
        return self.chain.clip(q) if self.settings.limits else q.copy()

    def start_label(self) -> str:
        """What the start pose is, for step 0's sentence."""
        if self.settings.start == "initial":
            return "the initial pose (as in the paper's experiments)"
        return self.origin_label

    def _lesson_job(self) -> Job:
        self._seq += 1
        self._lesson_seq = self._seq
        self.releasing = False
        return Job(
            "lesson", self._seq, self.target.copy(), self.start_q(), self.settings,
            time.perf_counter(),
        )  # fmt: skip

    def rerun(self) -> Job:
        """The lesson's solve again (the same target, settings and start pose)."""
        return self._lesson_job()

    def accept(self, job: Job, solved: dict[str, Solved]) -> bool:
        """Take ``job``'s answer; ``False`` (and nothing changes) if a newer job superseded it
        or the robot changed meanwhile."""
        if any(s.result.q.shape != (self.chain.dof,) for s in solved.values()):
            return False
        if job.kind == "follow":
            # A move of the drag on, or of the drag just let go of while its lesson waits
            # (the arm shows it until the lesson comes); not one a newer lesson superseded.
            if not (
                (self.dragging and job.seq > self._lesson_seq)
                or (self.releasing and self._grab_seq < job.seq < self._lesson_seq)
            ):
                return False
            first = next(iter(solved.values()))
            self.follow_q = first.result.q.copy()
            self.arm_q = self.follow_q.copy()
            return True
        if job.seq != self._lesson_seq:
            return False
        self.releasing = False
        self.solved = solved
        label = self.start_label()
        self.views = {
            m: TraceView.build(
                self.chain, s.result.trace, m, orientation=job.settings.orientation,
                start_label=label, groups=pass_groups(self.chain, job.settings.arm_options(m)),
                tol=job.settings.tol, orientation_tol=job.settings.orientation_tol,
            )
            for m, s in solved.items()
        }  # fmt: skip
        answer = solved[job.settings.methods()[0]].result.q.copy()
        if self.dragging:
            # A new drag began before this lesson came: the arm goes on following the hand;
            # a grab let go without a move comes back to this answer.
            self._arm_before = answer
        else:
            self.arm_q = answer
            self.follow_q = None
        s = job.settings
        self.closed = (
            closed_solutions(self.chain, job.target, s.orientation, s.limits) if s.closed else None
        )
        self.step = self.last_step()
        if self._pending_step is not None:
            self.set_step(self._pending_step)
            self._pending_step = None
        return True

    # -------------------------------------------------------------------------- steps

    @property
    def comparing(self) -> bool:
        return len(self.views) > 1

    def step_rows(self) -> np.ndarray:
        """One method: the trace row of each step (every row, or one per iteration)."""
        (view,) = self.views.values()
        if self.settings.granularity == "iteration":
            # The last configuration of each iteration, and each restart (which begins the
            # next attempt) as a step of its own.
            restart = view.stage == Stage.RESTART.value
            config = np.flatnonzero(view.attached & ~restart)
            its = view.iteration[config]
            ends = config[np.append(its[1:] != its[:-1], True)]
            return np.unique(np.concatenate([ends, np.flatnonzero(restart)]))
        return np.arange(len(view))

    def last_step(self) -> int:
        """The slider's end: the last step (one method) or the last iteration (compare)."""
        if not self.views:
            return 0
        if self.comparing:
            return max(int(v.iteration.max()) for v in self.views.values())
        return len(self.step_rows()) - 1

    def set_step(self, k: int) -> int:
        """Show step ``k`` (clamped); returns the step shown."""
        self.step = int(min(max(int(k), 0), self.last_step()))
        return self.step

    def rows(self) -> dict[str, int]:
        """The trace row on screen per method at the current step."""
        if not self.comparing:
            rows = self.step_rows()
            row = int(rows[min(self.step, len(rows) - 1)])
            return {m: row for m in self.views}
        out = {}
        for m, v in self.views.items():
            upto = np.flatnonzero(v.iteration <= self.step)
            out[m] = int(upto[-1]) if upto.size else 0
        return out

    # ------------------------------------------------------------------------ display

    def display(self) -> Display:
        """What the page should show now."""
        methods = self.settings.methods()
        if self.teaching:
            tip = self.chain.fk(self.teach_q)
            wxyz_deg = np.degrees(self.teach_q)
            text = (
                "**Teach:** the arm at the sliders' angles ("
                + ", ".join(f"{a:.1f}°" for a in wxyz_deg)
                + f"); its tip at ({tip[0, 3]:.3f}, {tip[1, 3]:.3f}, {tip[2, 3]:.3f}) m. Use it "
                "as the start pose or as the target."
            )
            q = {m: self.teach_q for m in methods}
            return Display(True, q, {}, {}, 0, 0, text, {}, False, None)
        if self.dragging or self.releasing or not self.views:
            if self.dragging:
                text = (
                    "**Dragging:** the arm follows the target (each move is solved from the "
                    "last one). Let go to see the solver's convergence from the pose the drag "
                    "began at."
                )
            elif self.releasing:
                text = (
                    "**Let go:** the arm shows the drag's last move; the solve from the pose "
                    "the drag began at is on its way."
                )
            else:
                text = "Solving..."
            q = {m: self.arm_q for m in methods}
            return Display(True, q, {}, {}, 0, 0, text, {}, False, None)
        rows = self.rows()
        last = self.last_step()
        q = {}
        for m, v in self.views.items():
            k = rows[m]
            at_end = self.step >= last
            q[m] = self.solved[m].result.q if at_end else v.q_at(k)
        if self.comparing:
            text = self._compare_text(rows)
            marks = {m: min(self.step, int(v.iteration.max())) for m, v in self.views.items()}
        else:
            ((m, v),) = self.views.items()
            head = None
            if self.settings.granularity != "stage":
                unit = (
                    "an iteration" if self.settings.granularity == "iteration" else "a joint turn"
                )
                head = (
                    f"**Step {self.step}/{last} ({unit} per step), iteration "
                    f"{int(v.iteration[rows[m]])}: {v.stage_title(rows[m])}.** "
                )
            text = v.describe(rows[m], head)
            marks = {m: int(v.iteration[rows[m]])}
        reasons = {m: s.diagnosis.text for m, s in self.solved.items()}
        far = self.target_distance() > self.chain.reach + self.settings.tol
        plot = build_plot(self.views, marks, self.settings.orientation)
        offer = {} if self.settings.beyond else beyond_offer(self.solved)
        if self.settings.paper_vs_beyond:  # its beyond arm is on screen already
            offer = {}
        shown, note, table = self._points(rows, last)
        closed, closed_note = self.closed, ""
        if closed is not None:
            answers = {m: (s.q0, s.result.q, s.result.converged) for m, s in self.solved.items()}
            closed_note = closed_text(closed, answers)
        return Display(
            False, q, dict(self.views), rows, self.step, last, text, reasons, far, plot, offer,
            shown, note, table, closed, closed_note,
        )  # fmt: skip

    def _points(self, rows: dict[str, int], last: int):
        """Point FABRIK at the step shown: the iteration DQ FABRIK's row is in, and its own
        last iteration at the last step (it may need more or fewer iterations)."""
        solved = self.solved.get(Method.FABRIK.value)
        if self.comparing or solved is None or solved.points is None:
            return None, "", []
        pr = solved.points
        view = self.views[Method.FABRIK.value]
        it = pr.iterations if self.step >= last else int(view.iteration[rows[Method.FABRIK.value]])
        shown = points_shown(self.chain, pr, solved.q0, self.target, it, view.tol)
        res = solved.result
        note, table = points_text(shown, res.iterations if res.converged else None)
        return shown, note, table

    def _compare_text(self, rows: dict[str, int]) -> str:
        parts = []
        for m, v in self.views.items():
            k = rows[m]
            done = int(v.iteration.max())
            if self.step > done:
                state = f"finished at iteration {done}"
            else:
                state = v.stage_title(k)
            parts.append(f"**{METHOD_LABELS[m]}**: {state}, {v.error_text(k)}")
        every = "both" if len(self.views) == 2 else f"all {len(self.views)}"
        head = f"**Iteration {self.step}/{self.last_step()}** ({every} from the same start pose). "
        tail = ""
        if self.settings.granularity != "iteration":
            unit = "stage" if self.settings.granularity == "stage" else "joint turn"
            tail = (
                f" (Compare steps {every} methods by whole iterations: stepping by {unit} "
                "applies when one method is shown.)"
            )
        return head + " | ".join(parts) + "." + tail

    def target_distance(self) -> float:
        """The target's distance from the first joint (m)."""
        return float(np.linalg.norm(self.target[:3, 3] - self.home))

    def iterations(self, method: str) -> int:
        """Iterations of ``method``'s lesson solve, over all attempts."""
        return int(self.solved[method].result.iterations)


def beyond_offer(solved: dict[str, Solved]) -> dict[str, int]:
    """Per method that failed in the paper's method where Beyond the paper converges from the
    same start: the iterations that takes (the panel offers the switch)."""
    return {
        m: s.diagnosis.beyond_iterations
        for m, s in solved.items()
        if s.diagnosis.beyond_iterations is not None
    }


# ------------------------------------------------------------------------ circle demo


def circle_path(
    chain: dqfabrik.Chain, rotation: np.ndarray, step_deg: float, q: np.ndarray
) -> np.ndarray:
    """The circle demo's targets (:func:`app.targets.circle_targets`), starting at the point
    nearest the tip of the arm at ``q`` (so the first leg is short) and back to it."""
    targets = circle_targets(chain, rotation, step_deg)
    tip = chain.fk(q)[:3, 3]
    first = int(np.argmin(np.linalg.norm(targets[:-1, :3, 3] - tip, axis=1)))
    return np.concatenate([np.roll(targets[:-1], -first, axis=0), targets[[first]]])


def circle_solve(
    chain: dqfabrik.Chain,
    position: np.ndarray,
    method: str,
    q0: np.ndarray,
    settings: Settings,
    compiled: bool | None = None,
) -> dqfabrik.IKResult:
    """One circle point: a traced position solve from the method's previous answer ``q0``."""
    options = settings.options().replace(method=method, orientation=False)
    return dqfabrik.solve(chain, position, options, q0=q0, trace=True, compiled=compiled)


def circle_verdict(totals: dict[str, int], points: int) -> str:
    """Which method needed fewer iterations per point over the whole circle (as computed)."""
    means = {m: totals[m] / max(points, 1) for m in totals}
    (a, ma), (b, mb) = sorted(means.items(), key=lambda kv: kv[1])
    if ma == mb:
        return f"Both needed {ma:.2f} iterations per point on average"
    return (
        f"{METHOD_LABELS[a]} needed fewer iterations per point on this circle: {ma:.2f} "
        f"against {METHOD_LABELS[b]}'s {mb:.2f}"
    )
