"""The "Experiment (Table 1)" folder and the targets' point cloud: viser around app.experiment.

The panel binds widgets and one scene node to :mod:`app.experiment`: the run goes to an
:class:`~app.experiment.ExperimentRunner` (its own thread, not the session's solve worker, so
a drag is never queued behind a run); its progress, Table 1, histogram and cloud are drawn when
the runner reports. The session tells the panel when the robot changes (:meth:`set_robot`) and
when a setting changed (:meth:`lesson_changed`), and gives it a callback that loads a target
into the lesson (``Session.set_target``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

from dqfabrik.bench.experiment import Experiment

from .experiment import (
    RUN_START_LABEL,
    ExperimentRunner,
    check_index,
    check_n,
    colour_key_html,
    colours,
    csv_bytes,
    describe_target,
    histogram_columns,
    nearest_to_ray,
    pick,
    replay_note,
    run_start,
    table_html,
    target_pose,
)
from .fields import HINT, Commits
from .lesson import Lesson
from .traceview import JACOBIAN_METHODS, METHOD_COLORS, METHOD_LABELS, METHODS, css

__all__ = ["CLOUD_NAME", "ExperimentPanel"]

CLOUD_NAME = "/experiment/targets"
KIND_LABELS = {
    "auto": "auto (rings on a SCARA)",
    "random": "FK of random joints",
    "rings": "Table 1 rings (SCARA)",
}
COLOUR_LABELS = {"iterations": "iterations (lesson's method)", "fewer": "which needed fewer"}
PICK_LABELS = {
    "slowest-fabrik": "Slowest FABRIK target",
    "slowest-ccd": "Slowest CCD target",
    "difference": "Biggest FABRIK-CCD difference",
}
DEFAULT_N = 1000
HISTOGRAM_PERCENTILE = 98.0
"""The histogram's x axis ends at this percentile of all iteration counts (a note says how
many solves needed more), so that the bulk of the targets is not squeezed to the left."""
POINT_SIZE = 0.009
"""Cloud points' size, as a share of the arm's reach."""
INTRO = (
    "Solve many reachable targets with **FABRIK and CCD** (and, ticked, the Jacobian methods) "
    "in the current solver settings, from "
    "the initial pose (as the paper's experiments do), and compare them as in the paper's "
    "Table 1. The run goes on in the background: drag the target meanwhile. The targets then "
    "show in the scene, coloured; load one into the lesson below, or **shift-click** a point."
)


def _shown(value: object) -> str:
    """A typed number as its refusal message names it (``5``, not ``5.0``)."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value) if isinstance(value, str) else str(value)


def _rgb(m: str, alpha: float | None = None) -> str:
    return css(METHOD_COLORS[m], alpha)


class ExperimentPanel:
    """The experiment folder of one session ``target`` (a client, or the server for all tabs).

    ``lesson()`` returns the session's lesson (``None`` while the first robot loads);
    ``load_target(pose (4, 4), q0 (dof,), label)`` sets it as the lesson's target, solved from
    ``q0`` (step 0 calls it ``label``). With ``commits`` (the session's
    :class:`~app.fields.Commits`), numbers typed in the page take effect when the typing is
    over; without, at every value the page sends. A value assigned on the server
    (``p.n.value = 100``, a script's or a test's) takes effect at once either way.
    """

    def __init__(
        self,
        target: viser.ViserServer | viser.ClientHandle,
        lesson: Callable[[], Lesson | None],
        load_target: Callable[[np.ndarray, np.ndarray, str], None],
        commits: Commits | None = None,
    ) -> None:
        self.target = target
        self._commits = commits
        self._lesson = lesson
        self._load_target = load_target
        self._lock = threading.RLock()
        self.experiment: Experiment | None = None
        self.cloud: viser.PointCloudHandle | None = None
        self._n = DEFAULT_N
        self._index = 0
        self._reverting = False
        self._coloured: tuple[str, str] | None = None
        self._point_size = 0.01
        self._started = False  # a run this panel started is going (cleared by a new robot)
        self.runner = ExperimentRunner(on_progress=self._on_progress, on_done=self._on_done)
        self._build(target.gui)
        self._wire()
        target.scene.on_click(modifier="shift")(self._on_scene_click)

    # ---------------------------------------------------------------------- widgets

    def _build(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Experiment (Table 1)", expand_by_default=False):
            self.intro = gui.add_markdown(INTRO)
            with gui.add_form(None) as self.n_form:  # Enter or leaving commits (app.fields)
                self.n = gui.add_number(
                    "Targets (N)", DEFAULT_N, step=1,
                    hint=f"10 to 50,000 reachable targets. {HINT}",
                )  # fmt: skip
                self.n_message = gui.add_markdown("", visible=False)
            self.kind = gui.add_dropdown(
                "Target kind",
                tuple(KIND_LABELS.values()),
                initial_value=KIND_LABELS["auto"],
                hint="Random: tip poses at random joints inside the limits (full poses when "
                "orientation control is on). Rings: the Table 1 database for a SCARA "
                "(positions, at least 24 targets).",
            )
            self.jacobian = gui.add_checkbox(
                "With the Jacobian methods", False,
                hint="Also DLS, pseudo-inverse and Jacobian transpose on the same targets, "
                "beside FABRIK and CCD in the table",
            )  # fmt: skip
            self.run = gui.add_button("Run experiment", icon=viser.Icon.PLAYER_PLAY)
            self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.status = gui.add_markdown("")
            self.table = gui.add_html("")
            self.histogram = gui.add_uplot(
                data=(np.array([0.0, 1.0]), np.full(2, np.nan), np.full(2, np.nan)),
                series=(
                    {"label": "iterations"},
                    {
                        "label": "FABRIK",
                        "stroke": _rgb("fabrik"),
                        "width": 2,
                        "fill": _rgb("fabrik", 0.12),
                        "points": {"show": False},
                    },
                    {
                        "label": "CCD",
                        "stroke": _rgb("ccd"),
                        "width": 2,
                        "fill": _rgb("ccd", 0.12),
                        "points": {"show": False},
                    },
                ),  # fmt: skip
                scales={"x": {"time": False, "auto": True}, "y": {"auto": True}},
                axes=(
                    {"label": "iterations"},
                    {"label": "% of targets per iteration", "size": 50},
                ),
                title="Iterations per target",
                aspect=1.3,
                visible=False,
            )
            self.histogram_note = gui.add_markdown("", visible=False)
            self.download = gui.add_button("Download CSV", icon=viser.Icon.DOWNLOAD, disabled=True)
            self.show_cloud = gui.add_checkbox("Show targets in the scene", True)
            self.colour_by = gui.add_dropdown(
                "Colour targets by",
                tuple(COLOUR_LABELS.values()),
                initial_value=COLOUR_LABELS["iterations"],
            )
            self.key = gui.add_html("")
            self.picks = {
                key: gui.add_button(label, disabled=True) for key, label in PICK_LABELS.items()
            }
            with gui.add_form(None) as self.index_form:
                self.index = gui.add_number("Target #", 0, step=1, disabled=True, hint=HINT)
                self.index_message = gui.add_markdown("", visible=False)
            self.load = gui.add_button("Load target #", icon=viser.Icon.TARGET, disabled=True)
            self.picked = gui.add_markdown("")

    def _wire(self) -> None:
        self.n.on_update(self._on_n)
        self.index.on_update(self._on_index)
        if self._commits is not None:
            self._commits.watch("n", [self.n], lambda: self._take_n(self.n.value), self.n_form)
            self._commits.watch(
                "index", [self.index], lambda: self._take_index(self.index.value), self.index_form
            )
        self.run.on_click(lambda _e: self._on_run())
        self.download.on_click(self._on_download)
        self.show_cloud.on_update(lambda _e: self._show_cloud())
        self.colour_by.on_update(lambda _e: self._recolour())
        for key, button in self.picks.items():
            button.on_click(self._on_pick(key))
        self.load.on_click(lambda _e: self._on_load())

    # ------------------------------------------------------------------- public

    @property
    def running(self) -> bool:
        return self.runner.running

    def start(self) -> bool:
        """Run an experiment as the Run button does; ``False`` if none could start."""
        if self._commits is not None:
            self._commits.flush()  # a typed N (and typed settings) in force first
        lesson = self._lesson()
        if lesson is None:
            self.status.content = "*The robot is still loading.*"
            return False
        kind = {v: k for k, v in KIND_LABELS.items()}.get(self.kind.value)
        if kind is None:  # not one of the dropdown's options: a page cannot send that
            self.status.content = "*Unknown target kind.*"
            return False
        chain = lesson.chain
        robot = Path(chain.source).stem if getattr(chain, "source", None) else None
        with self._lock:
            try:
                methods = METHODS + (JACOBIAN_METHODS if self.jacobian.value else ())
                self.runner.start(
                    chain, self._n, kind, lesson.settings, lesson.initial_q, robot=robot,
                    methods=methods,
                )  # fmt: skip
            except ValueError as exc:
                self.status.content = f"*Could not run: {exc}.*"
                return False
            self._started = True
            self.n_message.visible = False
            self.run.label = "Cancel"
            self.run.icon = viser.Icon.PLAYER_STOP
            self.progress.value = 0.0
            self.progress.visible = True
            names = [METHOD_LABELS[m] for m in methods]
            listed = ", ".join(names[:-1]) + " and " + names[-1]
            self.status.content = f"Solving {self._n:,} targets with {listed}..."
        return True

    def cancel(self) -> None:
        """Stop the run at its next chunk; the targets done so far are shown."""
        self.runner.cancel()
        self.status.content = "Cancelling..."

    def wait(self, timeout: float = 120.0) -> bool:
        """Block until no run is going and its results are drawn."""
        return self.runner.wait(timeout)

    def set_robot(self) -> None:
        """A new robot: stop a run without showing it, clear the results and the cloud."""
        self.runner.reset()
        with self._lock:
            self._started = False
            self.experiment = None
            self._remove_cloud()
            self._idle_button()
            self.progress.visible = False
            self.status.content = ""
            self.table.content = ""
            self.histogram.visible = False
            self.histogram_note.visible = False
            self.key.content = ""
            self.picked.content = ""
            self._enable(False)

    def lesson_changed(self) -> None:
        """A lesson setting changed: colours by iterations follow the lesson's method."""
        self._recolour()

    def load_index(self, i: int) -> bool:
        """Load target ``i`` of the last run into the lesson; ``False`` if there is none."""
        with self._lock:
            exp, lesson = self.experiment, self._lesson()
            if exp is None or lesson is None or not 0 <= int(i) < len(exp):
                return False
            pose = target_pose(exp, int(i), lesson.target)
            note = replay_note(exp, lesson.settings, int(i))
            self.picked.content = describe_target(exp, int(i)) + " " + note
            self._show_index(int(i))
        # The run's start pose, so that the lesson solves the target as the run did.
        self._load_target(pose, run_start(exp), RUN_START_LABEL)  # takes the session's lock
        return True

    def close(self) -> None:
        self.runner.reset()

    # ---------------------------------------------------------------- callbacks

    def _typed_in_page(self, event: viser.GuiEvent) -> bool:
        """Whether ``event`` is a page's value that :attr:`_commits` commits later."""
        return self._commits is not None and event.client is not None

    def _on_n(self, event: viser.GuiEvent) -> None:
        if self._reverting or self._typed_in_page(event):
            return
        self._take_n(event.target.value)

    def _take_n(self, value: object) -> None:
        try:
            self._n = check_n(value)
        except ValueError as exc:
            self.n_message.content = f"*{_shown(value)}: {exc}; kept {self._n:,}.*"
            self.n_message.visible = True
            self._write(self.n, self._n)
            return
        self.n_message.visible = False

    def _on_index(self, event: viser.GuiEvent) -> None:
        if self._reverting or self._typed_in_page(event):
            return
        self._take_index(event.target.value)

    def _take_index(self, value: object) -> None:
        exp = self.experiment
        if exp is None:
            return
        try:
            self._index = check_index(exp, value)
        except ValueError as exc:
            self.index_message.content = f"*{_shown(value)}: {exc}; kept {self._index}.*"
            self.index_message.visible = True
            self._write(self.index, self._index)
            return
        self.index_message.visible = False

    def _on_load(self) -> None:
        if self._commits is not None:
            self._commits.flush("index")  # a typed target # in force first
        self.load_index(self._index)

    def _on_run(self) -> None:
        if self.runner.running:
            self.cancel()
        else:
            self.start()

    def _on_pick(self, key: str):
        def callback(_event: object) -> None:
            exp = self.experiment
            if exp is not None:
                self.load_index(pick(exp, key))

        return callback

    def _on_download(self, event: viser.GuiEvent) -> None:
        exp = self.experiment
        if exp is None:
            return
        client = getattr(event, "client", None)
        if client is None:
            self.status.content = "*No browser tab to send the CSV to.*"
            return
        name = f"experiment_{exp.robot}_{exp.kind}_{len(exp)}.csv"
        client.send_file_download(name, csv_bytes(exp), save_immediately=True)

    def _on_scene_click(self, event: viser.SceneClickEvent) -> None:
        exp = self.experiment
        if exp is None or self.cloud is None or not self.show_cloud.value:
            return
        k = nearest_to_ray(
            exp.positions, event.ray_origin, event.ray_direction, 1.5 * self._point_size
        )
        if k is not None:
            self.load_index(k)

    def _on_progress(self, done: int, total: int, seconds: float) -> None:
        if not self._started:
            return  # a new robot came meanwhile
        self.progress.value = 100.0 * done / max(total, 1)
        self.status.content = f"Solved {done:,} of {total:,} targets ({seconds:.1f} s)..."

    def _on_done(self, exp: Experiment | None, error: str) -> None:
        with self._lock:
            if not self._started or (exp is not None and self.runner.result is not exp):
                return  # a new robot reset the run meanwhile
            self._started = False
            self._idle_button()
            self.progress.visible = False
            if exp is None:
                self.status.content = f"*Could not run: {error}*" if error else ""
                return
            self.experiment = exp
            self.status.content = (
                f"**Cancelled** after {len(exp):,} of {exp.n_requested:,} targets."
                if exp.cancelled
                else f"Done: {len(exp):,} targets in {exp.wall_seconds:.1f} s."
            )
            self.table.content = table_html(exp)
            self._draw_histogram(exp)
            self._draw_cloud(exp)
            self._enable(True)
            self.index.max = len(exp) - 1
            self._index = min(self._index, len(exp) - 1)

    # ------------------------------------------------------------------ drawing

    def _draw_histogram(self, exp: Experiment) -> None:
        x, f, c = histogram_columns(exp)
        its = np.concatenate([r.iterations for r in exp.runs.values()])
        top = max(float(np.percentile(its, HISTOGRAM_PERCENTILE)) + 1.0, 10.0)
        beyond = int(np.sum(its >= top))
        with self.target.atomic():
            self.histogram.scales = {
                "x": {"time": False, "auto": False, "range": (0.0, top)},
                "y": {"auto": True},
            }
            self.histogram.data = (x, f, c)
            self.histogram.visible = True
        note = f"Median: FABRIK {np.median(exp.runs['fabrik'].iterations):g}, CCD " + (
            f"{np.median(exp.runs['ccd'].iterations):g} iterations."
        )
        if beyond:
            note += (
                f" Cut at {top:.0f} iterations: {beyond} solves needed more "
                f"(up to {int(its.max())})."
            )
        self.histogram_note.content = note
        self.histogram_note.visible = True

    def _draw_cloud(self, exp: Experiment) -> None:
        lesson = self._lesson()
        reach = lesson.chain.reach if lesson is not None else 1.0
        self._point_size = POINT_SIZE * reach
        self._remove_cloud()
        by, method = self._colouring()
        self.cloud = self.target.scene.add_point_cloud(
            CLOUD_NAME,
            points=exp.positions.astype(np.float32),
            colors=colours(exp, by, method),
            point_size=self._point_size,
            point_shape="circle",
            precision="float32",
            point_shading="flat",
            visible=bool(self.show_cloud.value),
        )
        self._coloured = (by, method)
        self.key.content = colour_key_html(exp, by, method)

    def _colouring(self) -> tuple[str, str]:
        by = {v: k for k, v in COLOUR_LABELS.items()}.get(self.colour_by.value, "iterations")
        lesson = self._lesson()
        method = lesson.settings.method if lesson is not None else "fabrik"
        # A run without the lesson's (Jacobian) method shows FABRIK's iterations.
        exp = self.experiment
        return by, method if exp is not None and method in exp.runs else "fabrik"

    def _recolour(self) -> None:
        with self._lock:
            exp, cloud = self.experiment, self.cloud
            if exp is None or cloud is None:
                return
            by, method = self._colouring()
            if (by, method) == self._coloured:
                return
            cloud.colors = colours(exp, by, method)
            self._coloured = (by, method)
            self.key.content = colour_key_html(exp, by, method)

    def _show_cloud(self) -> None:
        with self._lock:
            if self.cloud is not None:
                self.cloud.visible = bool(self.show_cloud.value)

    def _remove_cloud(self) -> None:
        if self.cloud is not None:
            self.cloud.remove()
            self.cloud = None
            self._coloured = None

    # ------------------------------------------------------------------ helpers

    def _idle_button(self) -> None:
        self.run.label = "Run experiment"
        self.run.icon = viser.Icon.PLAYER_PLAY

    def _enable(self, on: bool) -> None:
        self.download.disabled = not on
        self.index.disabled = not on
        self.load.disabled = not on
        for button in self.picks.values():
            button.disabled = not on

    def _show_index(self, i: int) -> None:
        self._index = i
        self.index_message.visible = False
        self._write(self.index, i)

    def _write(self, handle, value) -> None:
        """Write ``value`` into ``handle``; its callback (run at once, in this thread) knows
        it is the server's write."""
        name = "n" if handle is self.n else "index"
        if handle.value == value or (self._commits is not None and self._commits.pending(name)):
            return  # the same, or being typed in (its commit decides what it shows)
        self._reverting = True
        try:
            handle.value = value
        finally:
            self._reverting = False
