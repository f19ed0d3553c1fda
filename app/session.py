"""One browser tab's app: its scene, its panel, its solver worker, wired together.

A :class:`Session` is built per client in ``server.on_client_connect`` (so two tabs never share
state), or on the server itself (all tabs, used by :mod:`app.latency`). Every callback is
cheap: it reads the gizmo or the panel and hands a job to the session's
:class:`~app.runner.LatestWorker`, which loads robots, solves and redraws on one thread. A drag
that arrives while a solve runs replaces any waiting one: the newest target wins.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import viser

from dqfabrik import dq

from . import gui as panel
from .robot import Robot, RobotSpec, load_robot
from .runner import (
    METHOD_COLORS,
    LatestWorker,
    Runner,
    Settings,
    Solved,
    SolveRequest,
    TraceView,
    circle_targets,
    error_series,
    pose_matrix,
    pose_parts,
    presets,
    readout_markdown,
    rpy_to_wxyz,
    tip_path,
    wxyz_to_rpy,
)
from .scene import GhostLayer, RobotLayer, StepLayer, TrailLayer, add_environment, camera_pose

__all__ = ["Published", "Session"]

PLAY_PERIOD = 0.35
"""Seconds per step while playing."""
CIRCLE_PAUSE = 0.15
"""Seconds between two circle points, so the demo can be watched."""


@dataclass(frozen=True)
class Published:
    """What one drawn request cost: for the latency script and the tests."""

    seq: int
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
    main: RobotLayer
    other: RobotLayer
    ghosts: GhostLayer
    step: StepLayer
    trails: TrailLayer
    gizmo: viser.TransformControlsHandle
    presets: dict[str, np.ndarray]
    runner: Runner
    home0: np.ndarray

    def remove(self) -> None:
        for layer in (self.main, self.other, self.ghosts, self.step, self.trails):
            layer.remove()
        for node in self.env:
            node.remove()
        self.gizmo.remove()


@dataclass
class _Circle:
    run: int
    targets: np.ndarray
    index: int = 0


@dataclass
class _State:
    solved: dict[str, Solved] = field(default_factory=dict)
    views: dict[str, TraceView] = field(default_factory=dict)
    step: int = 0
    plot_x_max: float = -1.0


class Session:
    """The app for one ``target`` (a ``viser.ClientHandle``, or the server for all tabs)."""

    def __init__(
        self,
        target: viser.ViserServer | viser.ClientHandle,
        specs: list[RobotSpec],
        initial: RobotSpec,
        settings: Settings | None = None,
    ) -> None:
        self.target = target
        self.specs = {s.label: s for s in specs}
        if initial.label not in self.specs:
            self.specs = {initial.label: initial, **self.specs}
        self.lock = threading.RLock()
        self._local = threading.local()
        self._seq = 0
        self._published: list[Published] = []
        # Values the server last wrote into the typed pose fields. The page may send a field's
        # value back after the server set it; such an echo (of this or an older value) is not
        # a user's edit and must not move the target back.
        self._shown_position: deque[tuple[float, ...]] = deque(maxlen=64)
        self._shown_rpy: deque[tuple[float, ...]] = deque(maxlen=64)
        self._published_cond = threading.Condition()
        self._scene: _Scene | None = None
        self._state = _State()
        self._playing = False
        self._player: threading.Thread | None = None
        self._circle: _Circle | None = None
        self._circle_runs = 0
        self._closed = False

        gui = target.gui
        settings = settings or Settings()
        self.ui_setup = panel.setup_folder(gui, list(self.specs), initial.label, settings)
        self.ui_target = panel.target_folder(gui)
        self.ui_steps = panel.step_folder(gui)
        self.ui_result = panel.result_folder(gui)
        self.ui_solver = panel.solver_folder(gui, settings)
        self.ui_circle = panel.circle_folder(gui, 0.15)
        self.worker = LatestWorker(
            {"robot": self._load, "solve": self._solve, "circle": self._circle_step},
            name=f"dqfabrik-session-{id(self):x}",
        )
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
    def views(self) -> dict[str, TraceView]:
        return self._state.views

    @property
    def solved(self) -> dict[str, Solved]:
        return self._state.solved

    @property
    def step(self) -> int:
        return self._state.step

    @property
    def published(self) -> list[Published]:
        with self._published_cond:
            return list(self._published)

    def settings(self) -> Settings:
        """The solver panel's current values."""
        return panel.read_settings(self.ui_setup, self.ui_solver)

    def request_solve(self, fresh: bool = False) -> int:
        """Solve for the gizmo's current pose (newest wins); returns the request's number."""
        scene = self._scene
        if scene is None or self._closed:
            return -1
        with self.lock:
            self._seq += 1
            seq = self._seq
        req = SolveRequest.from_gizmo(scene.gizmo.wxyz, scene.gizmo.position, self.settings(), seq)
        if fresh:
            req = SolveRequest(req.target, req.settings, seq, req.t_request, fresh=True)
        self.worker.submit("solve", req)
        return seq

    def set_target(self, pose: np.ndarray, solve: bool = True, sync: bool = True) -> int:
        """Move the gizmo to ``pose (4, 4)``, the typed fields too (``sync``), and solve."""
        scene = self._scene
        if scene is None:
            return -1
        wxyz, pos = pose_parts(pose)
        scene.gizmo.wxyz = wxyz
        scene.gizmo.position = pos
        if sync:
            self._sync_fields(pose)
        return self.request_solve() if solve else -1

    def wait_drawn(self, position: np.ndarray, timeout: float = 30.0) -> Published | None:
        """Block until a solve for a target at ``position`` (m) is drawn and nothing newer is
        pending; ``None`` on timeout. What a test waits for after a drag from the page, whose
        messages reach the server in their own time."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            done = self.published
            last = done[-1] if done else None
            if (
                last is not None
                and np.allclose(last.target[:3, 3], position, atol=1e-6)
                and last.seq == self._seq
                and self.worker.wait_idle(0.05)
            ):
                return last
            time.sleep(0.02)
        return None

    def wait_published(self, seq: int, timeout: float = 30.0) -> Published | None:
        """Block until request ``seq`` (or a newer one) is drawn; ``None`` on timeout."""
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

    def wait_ready(self, timeout: float = 60.0) -> bool:
        """Block until the robot is loaded and its first solve drawn."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self._scene is not None and self._state.views and self.worker.wait_idle(0.2):
                return True
            time.sleep(0.05)
        return False

    def show_step(self, k: int) -> None:
        """Draw trace row ``k`` of the selected method (robot, ghosts, skeleton, text, plot)."""
        with self.lock:
            scene = self._scene
            views = self._state.views
            method = self.settings().method
            view = views.get(method) or next(iter(views.values()), None)
            if scene is None or view is None:
                return
            k = view.clamp(k)
            self._state.step = k
            before = np.flatnonzero(view.attached[: k + 1])
            attached = int(before[-1]) if before.size else -1
            # While stepping, the real robot gives way to a translucent copy of the step's
            # pose (in the stage's colour) so that the skeletons inside it stay visible; at
            # the last step the solid robot shows the answer.
            stepping = k < len(view) - 1
            current = k if stepping else None
            scene.main.update(view.q_at(k))
            scene.main.show_moving(not stepping)
            none = np.zeros(0, dtype=np.intp)
            if self.ui_steps.ghosts.value:
                rows = view.ghost_rows(k, int(self.ui_steps.count.value))
                rows = rows[rows != (k if stepping else attached)]
                skeleton = view.stage_rows(np.append(rows, k), k)
                scene.ghosts.draw(view, rows, skeleton[skeleton != k], current)
            else:
                scene.ghosts.draw(view, none, none, current)
            scene.step.draw(view, k, scene.home0)
            # The other method's answer is overlaid at the last step only: stepping through
            # the selected method's iterations is clearer without it.
            scene.other.visible = len(self._state.solved) > 1 and k == len(view) - 1
            self.ui_steps.text.content = view.describe(k)
            data = error_series(views, (view.method, k))
            x_max = max(float(data[0][-1]), 1.0)
            if x_max != self._state.plot_x_max:
                # uPlot's own x range went wrong after some updates in the browser; an
                # explicit range per trace is robust (and the y range is fixed anyway).
                self._state.plot_x_max = x_max
                self.ui_result.plot.scales = panel.plot_scales(x_max)
            self.ui_result.plot.data = data

    def close(self) -> None:
        """Stop the worker, the player and the demo (on disconnect)."""
        self._closed = True
        self._playing = False
        self._circle = None
        self.worker.close()

    # ------------------------------------------------------------------ callbacks

    @contextmanager
    def _quiet(self) -> Iterator[None]:
        """Assignments inside do not trigger this session's callbacks (same thread)."""
        self._local.quiet = getattr(self._local, "quiet", 0) + 1
        try:
            yield
        finally:
            self._local.quiet -= 1

    def _is_quiet(self) -> bool:
        return getattr(self._local, "quiet", 0) > 0

    def _wire(self) -> None:
        s, t, st, c = self.ui_solver, self.ui_target, self.ui_steps, self.ui_circle

        for handle in (
            self.ui_setup.method,
            self.ui_setup.compare,
            s.start,
            s.tol_mm,
            s.tol_mrad,
            s.max_iter,
            s.limits,
            s.orientation,
            s.paper_only,
        ):
            handle.on_update(self._on_settings)
        t.position.on_update(self._on_fields)
        t.rpy.on_update(self._on_fields)
        t.snap.on_click(self._on_snap)
        t.presets.on_click(self._on_preset)
        st.step.on_update(self._on_step)
        st.buttons.on_click(self._on_step_button)
        st.ghosts.on_update(self._on_ghosts)
        st.count.on_update(self._on_ghosts)
        self.ui_setup.robot.on_update(self._on_robot)
        c.run.on_click(self._on_circle)
        c.clear.on_click(self._on_clear_trails)

    def _on_settings(self, _event: object) -> None:
        if self._is_quiet():
            return
        self.request_solve()

    async def _on_gizmo(self, _event: object) -> None:
        # On viser's event loop, in order: the fields follow, the worker gets the newest pose.
        self._circle = None
        scene = self._scene
        if scene is not None:
            self._sync_fields(pose_matrix(scene.gizmo.wxyz, scene.gizmo.position))
        self.request_solve()

    def _on_fields(self, event: viser.GuiEvent) -> None:
        scene = self._scene
        if self._is_quiet() or scene is None or event.client is None:
            return  # set by the server itself
        shown = self._shown_position if event.target is self.ui_target.position else self._shown_rpy
        if any(np.allclose(event.target.value, v, atol=1e-9) for v in shown):
            return  # the page echoing a value the server showed, not an edit
        pose = pose_matrix(rpy_to_wxyz(self.ui_target.rpy.value), self.ui_target.position.value)
        current = pose_matrix(scene.gizmo.wxyz, scene.gizmo.position)
        if np.allclose(pose, current, atol=1e-5):
            return  # the fields were only following the gizmo
        self._circle = None
        self.set_target(pose, sync=False)  # the fields are the source

    def _on_snap(self, _event: object) -> None:
        scene = self._scene
        if scene is None:
            return
        self._circle = None
        self.set_target(scene.robot.chain.fk(scene.main.q))

    def _on_preset(self, event: viser.GuiEvent) -> None:
        scene = self._scene
        if scene is None:
            return
        name = {"Near base": "near", "Far": "far", "Unreachable": "unreachable"}[event.target.value]
        self._circle = None
        self.set_target(scene.presets[name])

    def _on_step(self, _event: object) -> None:
        if self._is_quiet():
            return
        self.show_step(int(self.ui_steps.step.value))

    def _on_ghosts(self, _event: object) -> None:
        if self._is_quiet():
            return
        self.show_step(self._state.step)

    def _on_step_button(self, event: viser.GuiEvent) -> None:
        value = event.target.value
        if value in ("Play", "Pause"):
            self._set_playing(not self._playing)
        else:
            self._set_playing(False)
            self._move_step(-1 if value.startswith("◀") else 1)

    def _move_step(self, delta: int) -> bool:
        view = self._primary_view()
        if view is None:
            return False
        k = view.clamp(self._state.step + delta)
        if k == self._state.step:
            return False
        with self._quiet():
            self.ui_steps.step.value = k
        self.show_step(k)
        return True

    def _set_playing(self, playing: bool) -> None:
        self._playing = playing
        self.ui_steps.buttons.options = (
            panel.STEP_BUTTONS[0],
            "Pause" if playing else "Play",
            panel.STEP_BUTTONS[2],
        )
        if playing and (self._player is None or not self._player.is_alive()):
            view = self._primary_view()
            if view is not None and self._state.step >= len(view) - 1:
                with self._quiet():
                    self.ui_steps.step.value = 0
                self.show_step(0)
            self._player = threading.Thread(target=self._play, daemon=True)
            self._player.start()

    def _play(self) -> None:
        while self._playing and not self._closed:
            time.sleep(PLAY_PERIOD)
            if not self._playing or not self._move_step(1):
                break
        if self._playing:
            self._set_playing(False)

    def _on_robot(self, _event: object) -> None:
        if self._is_quiet():
            return
        spec = self.specs[self.ui_setup.robot.value]
        self._circle = None
        self.worker.submit("robot", spec)

    def _on_circle(self, _event: object) -> None:
        scene = self._scene
        if scene is None:
            return
        if self._circle is not None:
            self._circle = None
            self.ui_circle.run.label = "Run circle"
            return
        step = 10.0 if self.ui_circle.spacing.value.startswith("10") else 30.0
        start = pose_matrix(scene.gizmo.wxyz, scene.gizmo.position)
        targets = circle_targets(start, float(self.ui_circle.radius.value), step)
        self._circle_runs += 1
        self._circle = _Circle(self._circle_runs, targets)
        with self.lock:
            scene.trails.clear()
            scene.trails.set_targets(targets[:, :3, 3])
        self.ui_circle.run.label = "Stop circle"
        with self._quiet():
            self.ui_setup.compare.value = True
        self.worker.submit("circle", self._circle.run)

    def _on_clear_trails(self, _event: object) -> None:
        with self.lock:
            if self._scene is not None:
                self._scene.trails.clear()

    def _primary_view(self) -> TraceView | None:
        views = self._state.views
        return views.get(self.settings().method) or next(iter(views.values()), None)

    # --------------------------------------------------------------------- worker jobs

    def _load(self, spec: RobotSpec) -> None:
        """Worker job: show ``spec``'s robot (replacing the current one) and solve once."""
        robot = load_robot(spec)
        target = self.target
        with self.lock:
            self._playing = False
            self._circle = None
            if self._scene is not None:
                self._scene.remove()
            self._state = _State()
            size = robot.size
            env = add_environment(target, robot)
            main = RobotLayer(target, robot, "/robot")
            rgb = METHOD_COLORS["ccd"]
            other = RobotLayer(
                target, robot, "/compare", color=(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255, 0.35)
            )
            other.visible = False
            ghosts = GhostLayer(target, robot)
            step = StepLayer(target, robot)
            trails = TrailLayer(target, robot)
            marks = presets(robot.chain)
            wxyz, pos = pose_parts(marks["mid"])
            gizmo = target.scene.add_transform_controls(
                "/target", scale=0.22 * size, line_width=3.0, wxyz=wxyz, position=pos
            )
            gizmo.on_update(self._on_gizmo)
            self._sync_fields(marks["mid"])
            self._scene = _Scene(
                robot=robot,
                env=env,
                main=main,
                other=other,
                ghosts=ghosts,
                step=step,
                trails=trails,
                gizmo=gizmo,
                presets=marks,
                runner=Runner(robot.chain),
                home0=dq.translation(robot.chain.offsets[0]),
            )
            chain = robot.chain
            self.ui_setup.info.content = (
                f"{chain.dof} joints, reach {chain.reach:.2f} m, base `{chain.base_link}`, "
                f"tip `{chain.tip_link}`."
            )
            if self.ui_setup.robot.value != spec.label:
                with self._quiet():
                    self.ui_setup.robot.value = spec.label
            with self._quiet():
                self.ui_circle.radius.value = round(0.15 * chain.reach, 3)
            self._set_camera(robot, list(marks.values())[:3])
        self.request_solve(fresh=True)

    def _set_camera(self, robot: Robot, targets: list[np.ndarray]) -> None:
        position, look_at = camera_pose(robot, targets)
        if isinstance(self.target, viser.ViserServer):
            self.target.initial_camera.position = tuple(position)
            self.target.initial_camera.look_at = tuple(look_at)
        else:
            camera = self.target.camera
            deadline = time.monotonic() + 5.0  # the client reports its camera soon after connecting
            while camera._state.update_timestamp == 0.0 and time.monotonic() < deadline:
                time.sleep(0.05)
            camera.up_direction = (0.0, 0.0, 1.0)
            camera.position = tuple(position)
            camera.look_at = tuple(look_at)

    def _solve(self, req: SolveRequest) -> None:
        """Worker job: solve ``req`` and draw the answer."""
        scene = self._scene
        if scene is None:
            return
        solved = scene.runner.solve(req)
        self._publish(req, scene, solved)

    def _circle_step(self, run: int) -> None:
        """Worker job: solve the demo's next circle point with both methods, extend the trails."""
        circle, scene = self._circle, self._scene
        if circle is None or circle.run != run or scene is None:
            return
        target = circle.targets[circle.index]
        wxyz, pos = pose_parts(target)
        scene.gizmo.wxyz = wxyz
        scene.gizmo.position = pos
        with self.lock:
            self._seq += 1
            seq = self._seq
        settings = Settings(**{**self.settings().__dict__, "compare": True, "continuity": True})
        req = SolveRequest(target, settings, seq, time.perf_counter())
        self._sync_fields(target)  # the demo moves the target itself
        solved = scene.runner.solve(req)
        views = self._publish(req, scene, solved)
        with self.lock:
            for method, view in views.items():
                scene.trails.extend(method, tip_path(view))
        circle.index += 1
        done = circle.index >= len(circle.targets)
        self.ui_circle.status.content = f"Point {circle.index}/{len(circle.targets)}: " + ", ".join(
            f"{m.upper()} {s.result.iterations} it, {s.result.position_error * 1e3:.1f} mm"
            for m, s in solved.items()
        )
        if done:
            self._circle = None
            self.ui_circle.run.label = "Run circle"
            return
        time.sleep(CIRCLE_PAUSE)
        if self._circle is circle and not self.worker.pending("solve"):
            self.worker.submit("circle", run)

    def _sync_fields(self, pose: np.ndarray) -> None:
        wxyz, pos = pose_parts(pose)
        position = tuple(float(v) for v in np.round(pos, 4))
        rpy = tuple(float(v) for v in np.round(wxyz_to_rpy(wxyz), 2))
        self._shown_position.append(position)
        self._shown_rpy.append(rpy)
        with self._quiet():
            self.ui_target.position.value = position
            self.ui_target.rpy.value = rpy

    def _publish(
        self, req: SolveRequest, scene: _Scene, solved: dict[str, Solved]
    ) -> dict[str, TraceView]:
        t0 = time.perf_counter()
        chain = scene.robot.chain
        label = (
            "the previous solution"
            if req.settings.continuity and not req.fresh and self._state.solved
            else "the initial pose"
        )
        views = {
            m: TraceView.build(chain, _upto_answer(s.result.trace), m, req.settings, label)
            for m, s in solved.items()
        }
        with self.lock:
            if self._scene is not scene:
                return views  # the robot changed meanwhile
            self._state.solved = solved
            self._state.views = views
            primary = views[req.settings.methods()[0]]
            last = len(primary) - 1
            with self.target.atomic():
                with self._quiet():
                    self.ui_steps.step.max = max(last, 1)
                    self.ui_steps.step.value = last
                secondary = [m for m in solved if m != primary.method]
                if secondary:
                    scene.other.update(solved[secondary[0]].result.q)
                self.ui_result.readout.content = readout_markdown(solved, chain)
                self.show_step(last)
        t1 = time.perf_counter()
        record = Published(
            seq=req.seq,
            t_request=req.t_request,
            t_done=t1,
            solve_ms={m: s.ms for m, s in solved.items()},
            iterations={m: s.result.iterations for m, s in solved.items()},
            draw_ms=(t1 - t0) * 1e3,
            target=req.target,
        )
        with self._published_cond:
            self._published.append(record)
            del self._published[:-500]
            self._published_cond.notify_all()
        return views


def _upto_answer(trace):
    """The trace's rows up to its answer (interim: the lesson controller shows every attempt)."""
    import dataclasses

    n = trace.answer + 1
    cut = {
        f.name: getattr(trace, f.name)[:n] for f in dataclasses.fields(trace) if f.name != "answer"
    }
    return dataclasses.replace(trace, **cut)
