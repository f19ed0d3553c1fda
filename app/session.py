"""One browser tab: the viser shell around a :class:`~app.lesson.Lesson`.

The shell binds widgets and scene nodes to the lesson and nothing more: every callback turns
a user's action into a lesson event, hands the job that comes out to the tab's
:class:`~app.worker.LatestWorker` (solves run there, never on viser's event loop), and draws
the lesson's :class:`~app.lesson.Display` when an answer is accepted. A session is built per
client in ``server.on_client_connect`` (two tabs never share state), or on the server itself
(all tabs; used by :mod:`app.latency`).

Built with ``threaded=False`` (tests), a session starts no thread of its own: its jobs wait
until :meth:`Session.drain` runs them in the caller's thread, and Play advances only when
:meth:`Session.play_tick` is called (the player's timer thread calls it otherwise), so that a
test drives every step and asserts outcomes, never which thread came first.
"""

from __future__ import annotations

import logging
import math
import re
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import viser

import dqfabrik
from dqfabrik import dq
from dqfabrik.options import FIELDS, Stage

from . import guard, projector
from . import gui as panel
from .experiment_panel import ExperimentPanel
from .fields import Commits, install_page_script
from .lesson import (
    Display,
    Job,
    Lesson,
    Settings,
    circle_path,
    circle_solve,
    circle_verdict,
    display_value,
    run_job,
)
from .lessons import builtin_lessons, check, dumps, file_slug, loads, snapshot
from .poses import BadPose, pose_parts, rpy_to_wxyz, wxyz_to_rpy
from .readout import compile_line, joint_bars_html, readout_html
from .robot import Robot, RobotSpec, load_robot
from .scene import (
    ArmLayers,
    CameraView,
    ClosedFormLayer,
    ReachLayer,
    TrailLayer,
    add_environment,
    arm_points,
    frame_points,
)
from .traceview import LESSON_METHODS, METHOD_LABELS, METHODS, arm_method
from .worker import LatestWorker, Turns

__all__ = ["Published", "Session"]

log = logging.getLogger(__name__)

PLAY_PERIOD = 1.0
"""Seconds per step at one step per second (the speed slider divides it)."""
CIRCLE_PAUSE = 0.15
"""Seconds between two circle points, so the demo can be watched."""
COMPARE_GAP = 1.3
"""Each compare arm stands this many robot sizes to the right of the one before it."""
PICTURE_SIZE = (1280, 720)
"""A picture of the 3D view for a slide (width, height)."""
PANEL_PERIOD = 0.2
"""Seconds between two updates of the typed pose fields and the joint bars during a drag."""
MAX_GESTURE_EVENTS = 16
"""Gizmo events that may wait for a tab's worker (updates and repeats are folded first)."""
SETUP_NAMES = ("method", "compare", "compare_with", "compare_third", "paper_vs_beyond", "points",
               "closed", "beyond")  # fmt: skip
"""The settings of the Robot and method folder: a refusal is said under them."""
TYPED = {"tol_mm": "tol", "orientation_tol_deg": "orientation_tol", "max_iter": "max_iter"}
"""The settings a person types (panel name: option), committed by :mod:`app.fields` (Enter,
leaving the field, a pause)."""


@dataclass(frozen=True)
class Published:
    """What one drawn job cost: for the latency script and the tests."""

    seq: int
    kind: str
    t_request: float
    t_done: float
    solve_ms: dict[str, float]
    iterations: dict[str, int]
    draw_ms: float
    target: np.ndarray  # (4, 4) the pose that was solved for

    @property
    def latency_ms(self) -> float:
        return (self.t_done - self.t_request) * 1e3


@dataclass
class _Scene:
    """The nodes that depend on the robot (rebuilt when it changes)."""

    robot: Robot
    env: list
    main: ArmLayers
    other: ArmLayers
    third: ArmLayers
    reach: ReachLayer
    trails: TrailLayer
    closed: ClosedFormLayer
    gizmo: viser.TransformControlsHandle
    offset: np.ndarray

    def remove(self) -> None:
        for layer in (self.main, self.other, self.third, self.reach, self.trails, self.closed):
            layer.remove()
        for node in (*self.env, self.gizmo):
            node.remove()


class Session:
    """The app for one ``target`` (a ``viser.ClientHandle``, or the server for all tabs)."""

    def __init__(
        self,
        target: viser.ViserServer | viser.ClientHandle,
        specs: list[RobotSpec],
        initial: RobotSpec,
        settings: Settings | None = None,
        *,
        threaded: bool = True,
        clock: Callable[[], float] = time.monotonic,
        turns: Turns | None = None,
    ) -> None:
        self.target = target
        self.threaded = threaded
        # Typed values commit when the typing is over (app.fields), on ``clock``.
        self.fields = Commits(clock=clock, threaded=threaded, name=f"dqfabrik-fields-{id(self):x}")
        self.specs = {s.label: s for s in specs}
        if initial.label not in self.specs:
            self.specs = {initial.label: initial, **self.specs}
        self.lock = threading.RLock()
        self.lesson: Lesson | None = None
        self._scene: _Scene | None = None
        self._published: list[Published] = []
        self._published_cond = threading.Condition()
        # Values the server last wrote into the typed pose fields: the page may send a field's
        # value back after the server set it, and such an echo is not a user's edit.
        self._shown: deque[tuple[float, ...]] = deque(maxlen=64)
        self._plot_labels: tuple[str, ...] = ()
        self._playing = False
        self._play_run = 0  # the player's number: a timer of an older Play stops
        self._circle: int | None = None  # the running circle demo's number
        self._circle_runs = 0
        self._closed = False
        # The widget the server is writing: viser fires its callback at once, in the writing
        # thread, and the callback must not take the server's value for a user's edit.
        self._writing: str | None = None
        self._settings = settings or Settings()
        self._kept: dict[str, object] = {}  # the value each refusal message says is kept
        self._clock = clock
        self._panel_at: dict[str, float] = {}  # when the drag's panel copies were last sent
        # Gizmo events from the event loop, waiting for the worker (see _on_gizmo).
        self._gestures: list[tuple] = []
        self._gestures_lock = threading.Lock()

        gui = target.gui
        # Every value the socket brings for this panel is checked against its widget (type,
        # options, range) before viser or a callback sees it; a bad one is dropped. Installed
        # before the first widget goes to the page, which may answer at once.
        guard.check_panel(gui)
        install_page_script(gui)  # Enter or leaving a typed field commits it
        projector.install(gui)  # projector mode's caption, step bar and keys
        self.ui_lesson = panel.lesson_folder(gui)
        self.ui_projector = panel.projector_panel(gui)
        self.ui_steps = panel.step_folder(gui)
        self.ui_joints = panel.joints_folder(gui)
        self.ui_result = panel.result_folder(gui)
        self.ui_setup = panel.setup_folder(gui, list(self.specs), initial.label, self._settings)
        self.ui_target = panel.target_folder(gui)
        self.ui_solver = panel.solver_folder(gui, self._settings)
        self.ui_circle = panel.circle_folder(gui)
        self.experiment = ExperimentPanel(
            target, lambda: self.lesson, self._set_target_from, commits=self.fields
        )
        self._builtin = builtin_lessons()
        self.ui_lessons = panel.lessons_folder(gui, list(self._builtin))
        self.worker = _worker(self, threaded, turns)
        self._wire()
        self.worker.submit("robot", initial)

    # ---------------------------------------------------------------------- public

    @property
    def robot(self) -> Robot | None:
        return None if self._scene is None else self._scene.robot

    @property
    def gizmo(self) -> viser.TransformControlsHandle | None:
        return None if self._scene is None else self._scene.gizmo

    @property
    def published(self) -> list[Published]:
        with self._published_cond:
            return list(self._published)

    def set_target(self, pose: np.ndarray) -> None:
        """Move the target to ``pose (4, 4)`` (gizmo and fields) and run the lesson's solve."""
        with self.lock:
            if self.lesson is None:
                return
            job = self.lesson.set_target(pose)
            self._show_target(pose)
            self._submit(job)  # under the lock: no one sees the new target without its job

    def _set_target_from(self, pose: np.ndarray, q0: np.ndarray, label: str) -> None:
        """A target solved from start pose ``q0`` (an experiment's target, from its run's)."""
        self._circle = None
        with self.lock:
            if self.lesson is None:
                return
            job = self.lesson.set_target_from(pose, q0, label)
            self._sync_settings()
            self._show_target(pose)
            self._submit(job)

    def open_lesson(self, saved: dict) -> None:
        """Open a checked saved lesson (:func:`app.lessons.check`): robot, target, start pose,
        settings and step (runs on the worker)."""
        self._circle = None
        self.worker.submit("open", saved)

    def change(self, name: str, value: object) -> bool:
        """Set a solver setting as the panel would (panel units); ``False`` if refused."""
        return self._change(name, value)

    def drain(self) -> int:
        """Commit the typed values that are due (Enter, leaving the field, or a pause over by
        the session's clock), then run the pending jobs now, in this thread (a session built
        with ``threaded=False``); returns how many jobs ran."""
        self.fields.run_due()
        return self.worker.run_pending()

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Block until no job is pending or running (without threads: run them now)."""
        return self.worker.wait_idle(timeout)

    def wait_ready(self, timeout: float = 60.0) -> bool:
        """Block until the robot is loaded and its first lesson solve drawn."""
        if not self.threaded:
            self.drain()
            return self.lesson is not None and bool(self.lesson.views)
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            lesson = self.lesson
            if lesson is not None and lesson.views and self.worker.wait_idle(0.2):
                return True
            time.sleep(0.05)
        return False

    def wait_published(self, seq: int, timeout: float = 30.0) -> Published | None:
        """Block until job ``seq`` (or a newer one) is drawn; ``None`` on timeout."""
        if not self.threaded:
            self.drain()
        end = time.monotonic() + timeout
        with self._published_cond:
            while True:
                done = [p for p in self._published if p.seq >= seq]
                if done:
                    return done[0]
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self._published_cond.wait(left)

    def close(self) -> None:
        """Stop the worker, the player and the demo (on disconnect)."""
        self._closed = True
        self._playing = False
        self._circle = None
        self.fields.close()
        self.experiment.close()
        self.worker.close()

    # ------------------------------------------------------------------ callbacks

    def _wire(self) -> None:
        sv, st, tg = self.ui_solver, self.ui_steps, self.ui_target
        fields = {
            "tol_mm": sv.tol_mm,
            "orientation_tol_deg": sv.orientation_tol_deg,
            "max_iter": sv.max_iter,
            "limits": sv.limits,
            "orientation": sv.orientation,
            "compare": self.ui_setup.compare,
            "paper_vs_beyond": self.ui_setup.paper_vs_beyond,
            "points": self.ui_setup.points,
            "closed": self.ui_setup.closed,
            "beyond": self.ui_setup.beyond,
        }
        self._fields = fields
        self._widgets = {
            **fields,
            "method": self.ui_setup.method,
            "compare_with": self.ui_setup.compare_with,
            "compare_third": self.ui_setup.compare_third,
            "start": sv.start,
            "granularity": st.granularity,
            "ccd_order": sv.ccd_order,
        }
        for name, handle in fields.items():
            handle.on_update(self._on_field(name))
        for name in TYPED:
            self.fields.watch(
                name, [fields[name]], lambda n=name: self._commit_setting(n), sv.forms[name]
            )
        choices = {
            "method": (self.ui_setup.method, {METHOD_LABELS[m]: m for m in LESSON_METHODS}),
            "compare_with": (
                self.ui_setup.compare_with,
                {METHOD_LABELS[m]: m for m in LESSON_METHODS},
            ),
            "compare_third": (
                self.ui_setup.compare_third,
                {panel.NO_THIRD: "", **{METHOD_LABELS[m]: m for m in LESSON_METHODS}},
            ),
            "start": (sv.start, _inverse(panel.START_LABELS)),
            "granularity": (st.granularity, _inverse(panel.GRANULARITY_LABELS)),
            "ccd_order": (sv.ccd_order, _inverse(panel.CCD_ORDER_LABELS)),
        }
        self._choices = {name: labels for name, (_, labels) in choices.items()}
        for name, (handle, labels) in choices.items():
            handle.on_update(self._on_choice(name, labels))
        self.fields.watch(
            "target", [tg.position, tg.rpy], self._commit_pose, tg.form, self._on_pose_fields
        )
        tg.snap.on_click(self._on_snap)
        for key, button in tg.presets.items():
            button.on_click(self._on_preset(key))
        st.step.on_update(self._on_step)
        st.prev.on_click(lambda _e: self._move_step(-1, stop=True))
        st.next.on_click(lambda _e: self._move_step(1, stop=True))
        st.play.on_click(lambda _e: self._set_playing(not self._playing))
        st.ghosts.on_update(lambda _e: self._redraw())
        st.count.on_update(lambda _e: self._redraw())
        self.ui_setup.robot.on_update(self._on_robot)
        self.ui_lesson.projector.on_update(lambda _e: self._on_projector())
        self.ui_lesson.beyond.on_click(lambda _e: self._change("beyond", True))
        self.ui_lesson.side_by_side.on_click(lambda _e: self._change("paper_vs_beyond", True))
        self.ui_projector.bar.on_click(self._on_step_bar)
        self.ui_circle.run.on_click(self._on_circle)
        self.ui_circle.clear.on_click(self._on_clear_trails)
        lessons = self.ui_lessons
        lessons.open.on_click(lambda _e: self.open_lesson(self._builtin[lessons.choice.value]))
        lessons.save.on_click(self._on_save_lesson)
        lessons.export.on_click(self._on_export_lesson)
        lessons.export_meshes.on_click(lambda e: self._on_export_lesson(e, meshes=True))
        lessons.picture.on_click(self._on_picture)
        lessons.plot_picture.on_click(self._on_plot_picture)
        lessons.upload.on_upload(self._on_upload_lesson)

    def _on_choice(self, name: str, labels: dict[str, str]):
        def callback(event: viser.GuiEvent) -> None:
            value = labels.get(event.target.value)
            if value is not None:
                self._change(name, value)

        return callback

    def _on_field(self, name: str):
        def callback(event: viser.GuiEvent) -> None:
            if name in TYPED and event.client is not None:
                return  # typed in the page: committed when the typing is over (self.fields)
            self._change(name, event.target.value)

        return callback

    def _commit_setting(self, name: str) -> None:
        """A typed setting's value, committed (:mod:`app.fields`)."""
        self._change(name, self._widgets[name].value)

    def _change(self, name: str, value: object) -> bool:
        with self.lock:
            lesson = self.lesson
            if lesson is None:
                return False
            if self._writing == name:
                return True  # the field showing the kept value again, not a user's edit
            was_arms = lesson.settings.methods()
            change = lesson.change(name, value)
            note = self.ui_solver.messages.get(name)
            if note is None and name in SETUP_NAMES:
                note = self.ui_setup.message
            if note is not None:
                note.content = "" if change.accepted else _refusal(lesson, name, value, change)
                self._kept[name] = display_value(lesson.settings, name)
                note.visible = not change.accepted
            if not change.accepted and name in self._fields:
                kept = display_value(lesson.settings, name)
                self._show_setting(name, kept)
            if not change.accepted and name in self._choices:
                self._show_setting(name, self._choice_label(name))
            if change.job is not None:
                self._submit(change.job)  # under the lock, with the setting it runs
            if change.accepted:
                self._sync_settings()
                if len(lesson.settings.methods()) != len(was_arms):
                    self._frame_camera()
        return change.accepted

    async def _on_gizmo(self, event: viser.TransformControlsEvent) -> None:
        """On viser's event loop, in order: a gesture's start, updates and end. Only noted here
        (the phase and the gizmo's pose as the page sent it), for the worker to handle in
        order under the lesson's lock (:meth:`_on_gestures`): the loop reads every tab's
        socket and must never wait while a tab draws. Updates that arrive while the worker is
        busy are kept as the newest only, so a tab whose worker falls behind follows at a
        lower rate instead of queueing; a repeated phase (a start after a start) is kept once,
        and at most :data:`MAX_GESTURE_EVENTS` events wait, the oldest dropped first."""
        self._circle = None
        scene = self._scene
        if scene is None or self._closed or event.target is not scene.gizmo:
            return
        if event.phase == "start":  # at once: a typed pose due meanwhile must not commit
            self.fields.cancel("target")  # the drag replaces a typed, uncommitted pose
        item = (event.phase, np.array(scene.gizmo.wxyz), np.array(scene.gizmo.position), scene)
        with self._gestures_lock:
            waiting = self._gestures
            if waiting and waiting[-1][0] == item[0]:
                waiting[-1] = item
            else:
                waiting.append(item)
            del waiting[:-MAX_GESTURE_EVENTS]
        self.worker.submit("gesture")

    def _on_gestures(self, _payload: object = None) -> None:
        """Worker job: the gizmo events noted since the last run, in order."""
        with self._gestures_lock:
            events, self._gestures = self._gestures, []
        for phase, wxyz, position, scene in events:
            self._gesture(phase, wxyz, position, scene)

    def _gesture(self, phase: str, wxyz: np.ndarray, position: np.ndarray, scene) -> None:
        with self.lock:
            lesson = self.lesson
            if lesson is None or scene is not self._scene:
                return  # the robot changed meanwhile: the event was for its old gizmo
            if phase == "start":
                lesson.gesture_start()
                self._draw()
                return
            try:
                pose = lesson.check_pose(wxyz, position)
            except BadPose as exc:
                log.warning("dqfabrik app: gizmo update refused: %s", exc)
                pose = None
                scene.gizmo.wxyz, scene.gizmo.position = pose_parts(lesson.target)
            if phase == "end":
                job = lesson.gesture_end(pose)
                if pose is not None:  # every tab's gizmo shows the released pose
                    scene.gizmo.wxyz, scene.gizmo.position = pose_parts(pose)
            elif pose is not None:
                job = lesson.gesture_update(pose)
            else:
                return
            if pose is not None and (phase == "end" or self._panel_due()):
                self._sync_fields(pose)
            if job is not None:
                self._submit(job)
            else:
                self._draw()

    def _on_pose_fields(self, event: viser.GuiEvent) -> None:
        """A value of the typed pose fields from the page: an edit (committed when the typing
        is over, :meth:`_commit_pose`), unless it echoes what the server showed."""
        if event.client is None:
            return  # the server's own write
        value = tuple(float(v) for v in event.target.value)
        if not self.fields.pending("target") and any(
            np.allclose(value, v, atol=1e-9) for v in self._shown
        ):
            return  # the page echoing a value the server showed, not an edit
        self.fields.edited("target")

    def _commit_pose(self) -> None:
        """The typed pose, committed: the target moves there, or the message says why not and
        the fields show the target in force."""
        tg = self.ui_target
        with self.lock:
            lesson = self.lesson
            if lesson is None:
                return
            try:
                pose = lesson.check_pose(rpy_to_wxyz(tg.rpy.value), tg.position.value)
            except (BadPose, ValueError) as exc:
                tg.message.content = f"*Target refused: {exc}; kept the target in force.*"
                tg.message.visible = True
                self._sync_fields(lesson.target)
                return
            tg.message.visible = False
            if np.allclose(pose, lesson.target, atol=1e-5):
                return
        self._circle = None
        self.set_target(pose)

    def _on_snap(self, _event: object) -> None:
        self.fields.flush()  # what was typed is in force before the button acts
        with self.lock:
            if self.lesson is None:
                return
            pose = self.lesson.chain.fk(self.lesson.arm_q)
        self._circle = None
        self.set_target(pose)

    def _on_preset(self, key: str):
        def callback(_event: object) -> None:
            self.fields.flush()
            lesson = self.lesson
            if lesson is not None:
                self._circle = None
                self.set_target(lesson.presets[key])

        return callback

    def _on_step(self, event: viser.GuiEvent) -> None:
        with self.lock:
            lesson = self.lesson
            if lesson is None or int(event.target.value) == lesson.step:
                return  # the server moved the slider itself
            lesson.set_step(int(event.target.value))
            self._draw()

    def _move_step(self, delta: int, stop: bool = False) -> bool:
        if stop:
            self._set_playing(False)
        with self.lock:
            lesson = self.lesson
            if lesson is None or lesson.dragging:
                return False
            before = lesson.step
            if lesson.set_step(before + delta) == before:
                return False
            self._draw()
            return True

    @property
    def playing(self) -> bool:
        """Whether Play is on."""
        return self._playing

    def play_tick(self) -> bool:
        """One tick of Play: the next step is shown, and at the last step Play stops. The
        player's timer thread calls it once a period; tests call it directly. Returns whether
        Play goes on."""
        if not self._playing or self._closed:
            return False
        with self.lock:
            lesson = self.lesson
            moved = self._move_step(1)
            at_end = lesson is None or lesson.step >= lesson.last_step()
        if not moved or at_end:
            self._set_playing(False)
            return False
        return True

    def _set_playing(self, playing: bool) -> None:
        was = self._playing
        self._playing = playing
        self.ui_steps.play.label = "Pause" if playing else "Play"
        self.ui_steps.play.icon = viser.Icon.PLAYER_PAUSE if playing else viser.Icon.PLAYER_PLAY
        if playing and not was:
            with self.lock:
                lesson = self.lesson
                if lesson is not None and lesson.step >= lesson.last_step():
                    lesson.set_step(0)
                    self._draw()
            self._play_run += 1
            if self.threaded:
                timer = threading.Thread(
                    target=self._play_timer, args=(self._play_run,), daemon=True
                )
                timer.start()

    def _play_timer(self, run: int) -> None:
        """Play's clock: a tick every period until Play stops (or a newer Play starts)."""
        while True:
            time.sleep(PLAY_PERIOD / max(float(self.ui_steps.speed.value), 0.1))
            if run != self._play_run or not self.play_tick():
                return

    def _on_robot(self, event: viser.GuiEvent) -> None:
        spec = self.specs.get(event.target.value)
        robot = self.robot
        if spec is None or (robot is not None and robot.spec == spec):
            return
        self._circle = None
        self.worker.submit("robot", spec)

    def _on_projector(self) -> None:
        on = bool(self.ui_lesson.projector.value)
        self.ui_lesson.style.content = panel.PROJECTOR_CSS if on else ""
        self.ui_projector.panel.visible = on
        self._redraw()  # the caption comes with the step drawn

    def _on_step_bar(self, event: viser.GuiEvent) -> None:
        """Projector mode's step bar: the same as Prev, Play and Next."""
        which = panel.STEP_BAR.index(event.target.value)
        if which == 1:
            self._set_playing(not self._playing)
        else:
            self._move_step(-1 if which == 0 else 1, stop=True)

    def _on_circle(self, _event: object) -> None:
        self.fields.flush()
        if self._circle is not None:
            self._circle = None
            self.ui_circle.run.label = "Run circle"
            return
        self._circle_runs += 1
        self._circle = self._circle_runs
        self.ui_circle.run.label = "Stop circle"
        self.worker.submit("circle", self._circle)

    def _on_save_lesson(self, event: viser.GuiEvent) -> None:
        self.fields.flush()  # the file holds what the panel shows
        with self.lock:
            if self.lesson is None or self.robot is None or event.client is None:
                return
            note = "The target, start pose, settings and step it was saved with."
            data = snapshot(self.lesson, self.robot.spec.label, title="Saved lesson", note=note)
        name = f"dqfabrik-lesson-{self.robot.spec.label}.json"
        event.client.send_file_download(name, dumps(data).encode(), save_immediately=True)

    def _on_export_lesson(self, event: viser.GuiEvent, meshes: bool = False) -> None:
        """The lesson on screen as a page that plays it from disk (:mod:`app.export`), sent
        to the tab; recorded in a session of its own, off this tab's lock. ``meshes``: with
        the robot's mesh files embedded (else each drawn as its bounding box)."""
        self.fields.flush()
        with self.lock:
            if self.lesson is None or self.robot is None or event.client is None:
                return
            spec = self.robot.spec
            data = snapshot(self.lesson, spec.label, title="exported lesson")
        client = event.client
        note = self.ui_lessons.note
        note.content = "*Recording the lesson for the page...*"

        def run() -> None:
            from .export import page_note, record

            try:
                rec = record(check(data, (spec.label,)), robot=spec, meshes=meshes)
            except Exception as exc:  # noqa: BLE001 - said on the panel, never a traceback
                note.content = f"*Not exported: {type(exc).__name__}: {exc}.*"
                return
            name = f"dqfabrik-lesson-{file_slug(spec.label)}.html"
            client.send_file_download(name, rec.html.encode(), save_immediately=True)
            note.content = page_note(name, rec)

        if self.threaded:
            threading.Thread(target=run, name="dqfabrik-export", daemon=True).start()
        else:
            run()

    def _on_picture(self, event: viser.GuiEvent) -> None:
        """The 3D view as this tab draws it now, as a PNG download (viser's ``get_render``:
        the tab's own renderer, from its camera)."""
        client, note = event.client, self.ui_lessons.note
        if client is None or self.lesson is None or self.robot is None:
            return
        with self.lock:
            step, robot = self.lesson.step, self.robot.spec.label
        name = f"dqfabrik-{file_slug(robot)}-step-{step}.png"

        def run() -> None:
            import imageio.v3 as iio

            w, h = PICTURE_SIZE
            try:
                pixels = client.get_render(h, w, transport_format="png", timeout=30.0)
                data = iio.imwrite("<bytes>", pixels, extension=".png")
            except Exception as exc:  # noqa: BLE001 - said on the panel, never a traceback
                note.content = f"*No picture: {type(exc).__name__}: {exc}.*"
                return
            client.send_file_download(name, data, save_immediately=True)
            note.content = f"*Sent {name}: the 3D view at step {step}, {w}x{h}.*"

        threading.Thread(target=run, name="dqfabrik-picture", daemon=True).start()

    def _on_plot_picture(self, event: viser.GuiEvent) -> None:
        """The lesson's error plot as a PNG download (:func:`app.export.save_plot`)."""
        self.fields.flush()
        client, note = event.client, self.ui_lessons.note
        with self.lock:
            if self.lesson is None or self.robot is None or client is None:
                return
            spec = self.robot.spec
            data = snapshot(self.lesson, spec.label, title="error plot")
        name = f"dqfabrik-{file_slug(data['robot'])}-error-plot.png"

        def run() -> None:
            import tempfile

            from .export import save_plot

            try:
                with tempfile.TemporaryDirectory() as tmp:
                    png = save_plot(check(data, (spec.label,)), Path(tmp) / name, spec)
                    png = png.read_bytes()
            except Exception as exc:  # noqa: BLE001 - said on the panel, never a traceback
                note.content = f"*No plot picture: {exc}.*"
                return
            client.send_file_download(name, png, save_immediately=True)
            note.content = f"*Sent {name}: the error plot of this lesson.*"

        if self.threaded:
            threading.Thread(target=run, name="dqfabrik-plot", daemon=True).start()
        else:
            run()

    def _on_upload_lesson(self, event: viser.GuiEvent) -> None:
        file = event.target.value
        try:
            saved = loads(file.content, tuple(self.specs))
            if saved["robot"] not in self.specs:
                raise ValueError(f"robot {saved['robot']!r} is not offered here")
        except ValueError as exc:
            self.ui_lessons.note.content = f"*Not opened: {exc}.*"
            return
        self.open_lesson(saved)

    def _on_clear_trails(self, _event: object) -> None:
        with self.lock:
            if self._scene is not None:
                self._scene.trails.clear()

    # --------------------------------------------------------------------- worker jobs

    def _submit(self, job: Job) -> None:
        if self._closed:
            return
        if job.kind == "lesson" and not (self.lesson is not None and self.lesson.releasing):
            # Superseded; but a release's last move still runs (a short job, before the
            # lesson's turn): the arm reaches the released target without waiting for it.
            self.worker.discard("follow")
        self.worker.submit(job.kind, job)

    def _run(self, job: Job) -> None:
        """Worker job: solve ``job`` and draw the answer if the lesson takes it."""
        lesson = self.lesson
        if lesson is None:
            return
        chain = lesson.chain
        solved = run_job(chain, job)
        t0 = time.perf_counter()
        with self.lock:
            if self.lesson is not lesson or lesson.chain is not chain:
                return
            if not lesson.accept(job, solved):
                return
            self._draw()
        t1 = time.perf_counter()
        self._record(job, solved, t0, t1)

    def _record(self, job: Job, solved: dict, t0: float, t1: float) -> None:
        record = Published(
            seq=job.seq,
            kind=job.kind,
            t_request=job.t_request,
            t_done=t1,
            solve_ms={m: s.ms for m, s in solved.items()},
            iterations={m: s.result.iterations for m, s in solved.items()},
            draw_ms=(t1 - t0) * 1e3,
            target=job.target,
        )
        with self._published_cond:
            self._published.append(record)
            del self._published[:-500]
            self._published_cond.notify_all()

    def _load(self, spec: RobotSpec, solve: bool = True) -> None:
        """Worker job: show ``spec``'s robot (replacing the current one) and solve once."""
        robot = load_robot(spec)
        target = self.target
        with self.lock:
            if self._closed:
                return  # the tab went while its robot loaded
            self._set_playing(False)
            self._circle = None
            if self._scene is not None:
                self._scene.remove()
            self.experiment.set_robot()
            if self.lesson is None:
                self.lesson = Lesson(robot.chain, self._settings)
                job = self.lesson.rerun()
            else:
                job = self.lesson.set_robot(robot.chain)
            lesson = self.lesson
            offset = self._compare_offset(robot)
            main = ArmLayers(target, robot, lesson.settings.methods()[0])
            other = ArmLayers(target, robot, "ccd", "/compare", offset)
            third = ArmLayers(target, robot, "dls", "/compare3", 2 * offset)
            other.visible = third.visible = False
            env = add_environment(target, robot)
            wxyz, pos = pose_parts(lesson.target)
            planar = lesson.planar
            gizmo = target.scene.add_transform_controls(
                "/target",
                scale=0.22 * robot.size,
                line_width=3.0,
                # Drawn over the meshes: a tip between a gripper's fingers (the panda's hand)
                # would otherwise hide the gizmo inside the hand.
                depth_test=False,
                wxyz=wxyz,
                position=pos,
                active_axes=(True, True, True) if planar is None else _plane_axes(planar),
                disable_rotations=planar is not None,
            )
            gizmo.on_update(self._on_gizmo)
            self._scene = _Scene(
                robot=robot,
                env=env,
                main=main,
                other=other,
                third=third,
                reach=ReachLayer(target, robot),
                trails=TrailLayer(target, robot),
                closed=ClosedFormLayer(target, robot),
                gizmo=gizmo,
                offset=offset,
            )
            self._sync_fields(lesson.target)
            self._sync_settings()
            self._build_teach(robot.chain)
            chain = robot.chain
            self.ui_setup.info.content = (
                f"{chain.dof} joints, reach {chain.reach:.2f} m, base `{chain.base_link}`, "
                f"tip `{chain.tip_link}`."
                + (
                    " A planar arm: the target moves in its plane, positions only."
                    if planar is not None
                    else ""
                )
            )
            self.ui_lessons.export_meshes.visible = bool(robot.mesh_links)
            if self.ui_setup.robot.value != spec.label:
                self.ui_setup.robot.value = spec.label  # _on_robot sees the same robot
            self._frame_camera()
            self._draw()
        if solve:
            self._submit(job)

    def _open(self, saved: dict) -> None:
        """Worker job: open a saved lesson (switching robots first if it needs another)."""
        spec = self.specs[saved["robot"]]
        if self.robot is None or self.robot.spec != spec:
            self._load(spec, solve=False)
        with self.lock:
            job = self.lesson.restore(saved)
            self._sync_settings()
            self._show_target(self.lesson.target)
            title = saved.get("title") or "Lesson"
            self.ui_lessons.note.content = f"**{title}.** {saved.get('note', '')}"
            self.ui_lesson.status.content = ""
            self._frame_camera()
        self._run(job)
        demo = saved.get("demo", "")
        if demo.startswith("circle-"):
            self.ui_circle.spacing.value = f"{demo.split('-')[1]}°"
            self._on_circle(None)

    def _circle_step(self, run: int) -> None:
        """Worker job: the circle demo, point by point, both methods, with trails."""
        with self.lock, self.target.atomic():
            lesson, scene = self.lesson, self._scene
            if lesson is None or scene is None or self._circle != run:
                return
            chain = lesson.chain
            step = panel.SPACINGS[self.ui_circle.spacing.value]
            targets = circle_path(chain, lesson.target[:3, :3], step, lesson.arm_q)
            tip = chain.fk(lesson.arm_q)[:3, 3]
            scene.trails.clear()
            scene.trails.set_targets(targets[:, :3, 3])
            q = {m: lesson.arm_q.copy() for m in METHODS}
            settings = lesson.settings
            for m in METHODS:
                scene.trails.extend(m, tip[None])
        totals = {m: 0 for m in METHODS}
        for i, pose in enumerate(targets):
            if self._circle != run or self._closed:
                break
            answers = {}
            for m in METHODS:
                res = circle_solve(chain, pose[:3, 3], m, q[m], settings)
                q[m] = res.q
                totals[m] += res.iterations
                answers[m] = res
            # Points and colours of a trail change together, in one batch: a frame drawn
            # between them would show segments without their colours.
            with self.lock, self.target.atomic():
                if self.lesson is not lesson or self._scene is not scene:
                    return
                for m, res in answers.items():
                    tr = res.trace
                    rows = ~np.isnan(tr.q).any(axis=1)
                    scene.trails.extend(m, chain.fk(tr.q[rows])[:, :3, 3])
                shown = arm_method(lesson.settings.methods()[0])
                scene.main.robot.update(q.get(shown, q[METHODS[0]]))  # the demo runs FABRIK, CCD
                wxyz, pos = pose_parts(pose)
                scene.gizmo.wxyz, scene.gizmo.position = wxyz, pos
                self.ui_circle.status.content = (
                    f"Point {i + 1}/{len(targets)}: "
                    + ", ".join(
                        f"{METHOD_LABELS[m]} {answers[m].iterations} it "
                        f"({answers[m].position_error * 1e3:.1f} mm)"
                        for m in METHODS
                    )
                    + " — mean so far: "
                    + ", ".join(f"{METHOD_LABELS[m]} {totals[m] / (i + 1):.2f}" for m in METHODS)
                    + (". " + circle_verdict(totals, len(targets)) if i + 1 == len(targets) else "")
                )
            if self.threaded:  # a pause for the eye; a test's session does not wait
                time.sleep(CIRCLE_PAUSE)
        with self.lock:
            if self._circle == run:
                self._circle = None
            self.ui_circle.run.label = "Run circle"

    # ------------------------------------------------------------------------ drawing

    def _redraw(self) -> None:
        with self.lock:
            self._draw()

    def _draw(self) -> None:
        """Draw the lesson's display (caller holds the lock)."""
        lesson, scene = self.lesson, self._scene
        if lesson is None or scene is None or self._closed:
            return  # nothing to draw, or the tab has gone (its messages would never arrive)
        d = lesson.display()
        methods = lesson.settings.methods()
        with self.target.atomic():
            scene.main.set_method(methods[0])
            comparing = len(methods) > 1
            arms = (scene.main, scene.other, scene.third)
            scene.main.label.visible = comparing
            for i, layers in enumerate(arms[1:], start=1):
                on = i < len(methods)
                if on:
                    layers.set_method(methods[i])
                layers.visible = on
                layers.label.visible = on
                layers.show_target(lesson.target if on else None)
            self.ui_steps.text.content = panel.step_html(d.text)
            if self.ui_lesson.projector.value:  # the caption in the step panel
                self.ui_projector.caption.content = panel.caption_html(_caption(d))
            shown = d.q[methods[0]]
            if not d.following or self._panel_due("bars"):
                self.ui_joints.bars.content = joint_bars_html(lesson.chain, shown)
            if not lesson.teaching and not d.following:
                # While a drag goes on the joint bars follow the arm (at most every
                # PANEL_PERIOD); the sliders (six or seven messages a move) catch up when the
                # drag ends.
                self._show_sliders(shown)
            scene.other.points.draw(None)
            scene.third.points.draw(None)
            scene.main.points.draw(None if d.points is None else d.points.points)
            self.ui_steps.points.content = panel.points_html(d.points_text, d.points_rows)
            self.ui_steps.points.visible = d.points is not None
            scene.closed.draw(None if d.following else d.closed)
            self.ui_steps.closed.content = panel.closed_html(d.closed_text)
            self.ui_steps.closed.visible = bool(d.closed_text)
            if d.following:
                for layers in arms[: len(methods)]:  # the hidden arms wait
                    layers.robot.update(shown)
                    layers.robot.show_moving(True)
                    layers.ghosts.hide()
                    layers.step.hide()
                    layers.tip_path.visible = False
                scene.reach.visible = False
                return
            pairs = list(zip(arms, methods))
            stepping = d.step < d.last_step
            for layers, m in pairs:
                view, k = d.views[m], d.rows[m]
                layers.robot.update(d.q[m])
                layers.robot.show_moving(not stepping)
                if self.ui_steps.ghosts.value:
                    rows = view.ghost_rows(k, int(self.ui_steps.count.value))
                    attached = np.flatnonzero(view.attached[: k + 1])
                    rows = rows[
                        rows != (k if stepping else (attached[-1] if attached.size else -1))
                    ]
                    skeleton = view.stage_rows(np.append(rows, k), k)
                    layers.ghosts.draw(view, rows, skeleton[skeleton != k], k if stepping else None)
                else:
                    none = np.zeros(0, dtype=np.intp)
                    layers.ghosts.draw(view, none, none, k if stepping else None)
                layers.step.draw(view, k, lesson.home)
                upto = np.flatnonzero(
                    view.attached[: k + 1] & (view.stage[: k + 1] != Stage.RESTART.value)
                )
                same = upto[view.attempt[upto] == view.attempt[k]]
                layers.draw_tip_path(view.points[same, -1])
            scene.reach.visible = d.out_of_reach
            if self.ui_steps.step.max != max(d.last_step, 1):
                self.ui_steps.step.max = max(d.last_step, 1)
            if self.ui_steps.step.value != d.step:
                self.ui_steps.step.value = d.step  # _on_step sees the lesson's own step
            st = lesson.settings
            self.ui_result.readout.content = readout_html(
                lesson.solved, lesson.chain, st.orientation, st.tol, st.orientation_tol
            )
            line = compile_line(dqfabrik.compile_status(), lesson.solved)
            self.ui_result.compiling.content = line
            self.ui_result.compiling.visible = bool(line)
            self.ui_lesson.status.content = _status(d)
            self.ui_lesson.beyond.visible = bool(d.offer)
            self.ui_lesson.side_by_side.visible = bool(d.offer)
            if d.offer:
                self.ui_lesson.beyond.label = panel.beyond_label(d.offer)
            self._draw_plot(d)

    def _draw_plot(self, d: Display) -> None:
        plot, data = self.ui_result.plot, d.plot
        if data is None:
            return
        if data.labels != self._plot_labels or plot.bands != data.bands:
            self._plot_labels = data.labels
            # Series and data change together in one message batch (the caller is atomic).
            plot.series = data.series
            plot.bands = data.bands
        plot.scales = panel.plot_scales(data.x_max)
        plot.data = data.columns

    # ------------------------------------------------------------------------- teach

    def _build_teach(self, chain) -> None:
        joints = self.ui_joints
        panel.teach_controls(self.target.gui, joints, chain)
        for slider in joints.sliders:
            slider.on_update(self._on_teach_slider)
        joints.use_start.on_click(lambda _e: self._use_taught("start"))
        joints.use_target.on_click(lambda _e: self._use_taught("target"))

    def _on_teach_slider(self, _event: object) -> None:
        if self._writing == "teach":
            return  # the server showing the arm's angles
        with self.lock:
            lesson = self.lesson
            if lesson is None or len(self.ui_joints.sliders) != lesson.chain.dof:
                return
            degrees = [float(s.value) for s in self.ui_joints.sliders]
            try:
                lesson.teach(np.radians(degrees))
            except ValueError as exc:
                log.warning("dqfabrik app: teach sliders refused: %s", exc)
                return
            self._draw()

    def _use_taught(self, what: str) -> None:
        with self.lock:
            lesson = self.lesson
            if lesson is None:
                return
            if not lesson.teaching:
                lesson.teach(lesson.arm_q)
            job = lesson.use_as_start() if what == "start" else lesson.use_as_target()
            self._sync_settings()
            self._show_target(lesson.target)
            self._submit(job)

    def _show_sliders(self, q: np.ndarray) -> None:
        """The teach sliders show ``q`` (their callbacks know it is the server's write)."""
        for slider, a in zip(self.ui_joints.sliders, np.degrees(q)):
            self._write("teach", slider, round(float(a), 1))

    # ----------------------------------------------------------------------- helpers

    def _show_target(self, pose: np.ndarray) -> None:
        scene = self._scene
        if scene is not None:
            wxyz, pos = pose_parts(pose)
            scene.gizmo.wxyz, scene.gizmo.position = wxyz, pos
        self._sync_fields(pose)

    def _panel_due(self, what: str = "fields") -> bool:
        """Whether the panel's copy of the drag (``"fields"``: the typed pose; ``"bars"``: the
        joint bars) is due again: at most every :data:`PANEL_PERIOD` while a drag goes on, so
        a move sends the arm's joints and little else (the release shows it all)."""
        now = self._clock()
        if now - self._panel_at.get(what, -math.inf) < PANEL_PERIOD:
            return False
        self._panel_at[what] = now
        return True

    def _sync_fields(self, pose: np.ndarray) -> None:
        if self.fields.pending("target"):
            return  # being typed in: its commit decides what the fields show
        wxyz, pos = pose_parts(pose)
        position = tuple(float(v) for v in np.round(pos, 4))
        rpy = tuple(float(v) for v in np.round(wxyz_to_rpy(wxyz), 2))
        self._shown.append(position)
        self._shown.append(rpy)
        self.ui_target.position.value = position
        self.ui_target.rpy.value = rpy

    def _sync_settings(self) -> None:
        """The panel shows the lesson's settings (a planar arm turns orientation off; a script
        may change them through :meth:`change`)."""
        settings = self.lesson.settings
        self.experiment.lesson_changed()
        for name in self._fields:
            self._show_setting(name, display_value(settings, name))
        for name, note in self.ui_solver.messages.items():
            if note.visible and self._kept.get(name) != display_value(settings, name):
                note.visible = False  # "kept ..." is no longer the value in force
        for name in self._choices:
            self._show_setting(name, self._choice_label(name))
        compare = settings.compare
        self.ui_setup.compare_with.visible = compare
        self.ui_setup.compare_third.visible = compare

    def _choice_label(self, name: str) -> str:
        """The label of choice ``name``'s value in force."""
        value = getattr(self.lesson.settings, name)
        return next(k for k, v in self._choices[name].items() if v == value)

    def _show_setting(self, name: str, value: object) -> None:
        """Write ``value`` into setting ``name``'s widget; its callback (which fires at once,
        in this thread) knows it is the server's write, not a user's edit. A field being
        typed in is not written: its commit decides what it shows."""
        if self.fields.pending(name):
            return
        self._write(name, self._widgets[name], value)

    def _write(self, name: str, handle: object, value: object) -> None:
        """``handle.value = value``, marked as the server's write of widget ``name``."""
        if handle.value == value:
            return
        self._writing = name
        try:
            handle.value = value
        finally:
            self._writing = None

    def _compare_offset(self, robot: Robot) -> np.ndarray:
        view = np.array([0.56, -0.66, 0.0])
        right = np.cross(-view, [0.0, 0.0, 1.0])
        return COMPARE_GAP * robot.size * right / np.linalg.norm(right)

    def _frame_camera(self) -> None:
        scene, lesson = self._scene, self.lesson
        if scene is None or lesson is None or self._closed:  # a closed tab: viser would warn
            return
        cam = lesson_camera(scene.robot, lesson, scene.offset, self._aspect())
        if isinstance(self.target, viser.ViserServer):
            self.target.initial_camera.position = tuple(cam.position)
            self.target.initial_camera.look_at = tuple(cam.look_at)
            self.target.initial_camera.up = tuple(cam.up)
            return
        camera = self.target.camera
        camera.up_direction = tuple(cam.up)
        camera.position = tuple(cam.position)
        camera.look_at = tuple(cam.look_at)

    def _aspect(self) -> float:
        """The tab's canvas width over height (16:9 until the tab has reported it)."""
        camera = getattr(self.target, "camera", None)
        deadline = time.monotonic() + 5.0  # the client reports its camera soon after connecting
        while camera is not None and camera._state.update_timestamp == 0.0:
            if time.monotonic() > deadline:
                return 16 / 9
            time.sleep(0.05)
        return camera.aspect if camera is not None and camera.aspect > 0 else 16 / 9


def lesson_camera(robot: Robot, lesson: Lesson, offset: np.ndarray, aspect: float) -> CameraView:
    """The camera for ``lesson``: the arm at the initial and the start pose, its presets and
    the lesson's target; in compare mode the other arms and their target copies too (each
    ``offset`` further to the side); top-down for a planar arm."""
    targets = [lesson.presets[k] for k in ("near", "mid", "far")] + [lesson.target]
    start = dq.translation(lesson.chain.frames(lesson.start_q()))  # where the steps begin
    points = np.concatenate([arm_points(robot, targets, lesson.planar), start])
    points = np.concatenate([points + i * offset for i in range(len(lesson.settings.methods()))])
    return frame_points(points, top=lesson.planar is not None, aspect=aspect)


def _worker(session: Session, threaded: bool, turns: Turns | None) -> LatestWorker:
    # Solves and the circle take turns with the other tabs' (a gesture's handling is short and
    # leads to its solve; a robot's loading and a lesson file's opening are rarer).
    return LatestWorker(
        {
            "robot": session._load,
            "gesture": session._on_gestures,
            "follow": session._run,  # a release's last move is drawn before its lesson
            "lesson": session._run,
            "circle": session._circle_step,
            "open": session._open,
        },
        name=f"dqfabrik-session-{id(session):x}",
        threaded=threaded,
        turns=turns,
        in_turn=("lesson", "follow", "circle"),
        urgent=("follow",),
    )


def _refusal(lesson: Lesson, name: str, value: object, change) -> str:
    """The message under setting ``name``'s field when ``value`` was refused: the value, why,
    and the value in force."""
    kept = display_value(lesson.settings, name)
    if name in TYPED:
        unit = FIELDS[TYPED[name]].unit
        return f"*{_typed(value)}: {change.message}; kept {_typed(kept)} {unit}.*"
    if isinstance(kept, bool):
        return f"*{change.message}; kept {'on' if kept else 'off'}.*"
    return f"*{change.message}; kept {kept}.*"


def _typed(value: object) -> str:
    """A typed number as the message under its field names it."""
    if isinstance(value, float) and value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return f"{value:g}" if isinstance(value, float) else str(value)


def _inverse(labels: dict[str, str]) -> dict[str, str]:
    """Panel label -> setting value."""
    return {label: key for key, label in labels.items()}


def _plane_axes(normal: np.ndarray) -> tuple[bool, bool, bool]:
    """The gizmo's translation axes for a planar arm whose joints turn about ``normal``."""
    return tuple(bool(abs(c) < 0.5) for c in normal)  # type: ignore[return-value]


def _caption(d: Display) -> str:
    """The step in a few words, for projector mode's caption."""
    if d.following or not d.views:
        return re.sub(r"\*+", "", d.text.split(".")[0])
    parts = []
    for m, view in d.views.items():
        k = d.rows[m]
        parts.append(
            f"{METHOD_LABELS[m]}: iteration {int(view.iteration[k])}, {view.stage_title(k)}, "
            f"{view.error_text(k)}"
        )
    return "\n".join(parts)


def _status(d: Display) -> str:
    """Why a target was not met, per method (empty when every method met it)."""
    lines = [f"**{METHOD_LABELS[m]}:** {r}" for m, r in d.reasons.items() if r]
    return "\n\n".join(lines)
