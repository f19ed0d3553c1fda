"""A session on a live viser server, driven through the server's own message path (no browser).

Gestures arrive as the browser sends them (drag start, updates, drag end), through viser's
incoming-message dispatch; the tests then look at what the panel and scene hold. The session
runs no thread of its own (``threaded=False``): its jobs wait until a test drains them, and Play
steps when a test ticks it, so every assertion is about an outcome, never about which thread
came first.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import viser

from app import plot
from app.latency import drag, grab, release
from app.poses import pose_parts, rpy_to_wxyz
from app.robot import shipped_specs, spec_from_arg
from app.session import Session


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    session = Session(server, specs, specs[0], threaded=False)
    assert session.wait_ready()
    yield server, session
    session.close()
    server.stop()


def _settle(session: Session) -> None:
    """Run every job the test's actions left waiting (the worker holds them)."""
    session.drain()
    assert not any(session.worker.pending(k) for k in session.worker.ran)


def _gesture(server, session: Session, to: np.ndarray, moves: int = 6) -> None:
    """A drag gesture from the target to ``to (4, 4)``, as the page sends it (each move's
    follow solve runs before the next move comes), then a settle."""
    a = session.lesson.target
    grab(server)
    for t in np.linspace(0, 1, moves + 1)[1:]:
        pose = to.copy()
        pose[:3, 3] = (1 - t) * a[:3, 3] + t * to[:3, 3]
        wxyz, pos = pose_parts(pose)
        drag(server, wxyz, pos)
        session.drain()
    release(server)
    _settle(session)


def test_first_solve_is_drawn(app):
    """On start the default robot solves toward the mid preset and the panel shows it."""
    _, s = app
    assert s.robot.spec.label == "puma560"
    assert "fabrik" in s.lesson.views and s.published
    assert "FABRIK" in s.ui_result.readout.content
    assert s.ui_steps.step.value == s.lesson.last_step()
    assert "Step" in s.ui_steps.text.content
    assert "Drag the gizmo" in s.ui_lesson.instructions.content


def test_gesture_leaves_a_convergence_on_screen(app):
    """After a whole gesture the panel shows the release's trace: iterations > 0, the slider
    over its steps, the step text at its end, the plot up to its last iteration."""
    server, s = app
    s.set_target(s.lesson.presets["mid"])
    _settle(s)
    grabbed = s.lesson.arm_q.copy()
    _gesture(server, s, s.lesson.presets["far"])
    res = s.lesson.solved["fabrik"].result
    assert res.iterations > 0
    np.testing.assert_allclose(s.lesson.solved["fabrik"].q0, grabbed)
    assert (
        s.ui_steps.step.max == s.lesson.last_step()
        and s.ui_steps.step.value == s.lesson.last_step()
    )
    assert f"iteration {res.iterations}" in s.ui_steps.text.content
    assert s.ui_result.plot.data[0][-1] == res.iterations
    kinds = [p.kind for p in s.published[-8:]]
    assert "follow" in kinds and kinds[-1] == "lesson"
    np.testing.assert_allclose(s.gizmo.position, s.lesson.presets["far"][:3, 3], atol=1e-6)


def test_burst_of_drags_newest_wins(app):
    """Moves that come faster than the worker never queue: the event loop only notes them, and
    after a burst of 30 moves the drag's start and the newest move wait (the older 29 folded
    away). Once they ran, one follow solve was drawn, for the newest move. Moves still waiting
    at the release are drawn first (the arm reaches the released pose at once), then the
    lesson's solve of the released pose."""
    server, s = app
    _settle(s)
    w = s.worker
    wxyz, p0 = pose_parts(s.lesson.presets["mid"])
    path = [p0 + [0.004 * i, 0.0, 0.0] for i in range(1, 31)]
    ran = w.ran["follow"]
    grab(server)
    for p in path:
        drag(server, wxyz, p)
    assert w.ran["follow"] == ran and w.pending("gesture")
    assert [e[0] for e in s._gestures] == ["start", "update"]  # 29 moves folded away
    np.testing.assert_allclose(s._gestures[-1][2], path[-1], atol=1e-12)
    n = len(s.published)
    assert s.drain() == 2  # the gestures, then one follow solve
    (pub,) = s.published[n:]
    assert pub.kind == "follow"
    np.testing.assert_allclose(pub.target[:3, 3], path[-1], atol=1e-12)
    assert s.lesson.dragging
    np.testing.assert_allclose(s._scene.main.robot.q, s.lesson.follow_q, atol=1e-12)
    back = path[::-1][:5]
    for p in back:
        drag(server, wxyz, p)
    release(server)
    assert [e[0] for e in s._gestures] == ["update", "end"]
    n = len(s.published)
    s.drain()
    last, pub = s.published[n:]  # the last move's follow solve, then the lesson's
    assert last.kind == "follow" and pub.kind == "lesson"
    np.testing.assert_allclose(last.target[:3, 3], back[-1], atol=1e-12)
    np.testing.assert_allclose(pub.target[:3, 3], back[-1], atol=1e-12)
    np.testing.assert_allclose(s.lesson.target[:3, 3], back[-1], atol=1e-9)
    np.testing.assert_allclose(s.ui_target.position.value, np.round(back[-1], 4), atol=1e-4)
    np.testing.assert_allclose(s._scene.main.robot.q, s.lesson.solved["fabrik"].result.q)


def test_bad_gizmo_messages_are_dropped(app):
    """A gizmo update with NaN or a far position changes nothing; the gizmo goes back."""
    server, s = app
    _settle(s)
    before = s.lesson.target.copy()
    n = len(s.published)
    drag(server, (1.0, 0.0, 0.0, 0.0), (float("nan"), 0.0, 0.5))
    drag(server, (1.0, 0.0, 0.0, 0.0), (1e9, 0.0, 0.5))
    drag(server, (0.0, 0.0, 0.0, 0.0), (0.3, 0.0, 0.5))
    _settle(s)
    np.testing.assert_allclose(s.lesson.target, before)
    assert len(s.published) == n
    assert np.all(np.isfinite(s.gizmo.position))
    np.testing.assert_allclose(s.gizmo.position, before[:3, 3], atol=1e-9)
    assert np.all(np.isfinite(s.ui_target.position.value))


def _typed(s: Session, handle, value) -> None:
    """A user's edit of a field, then Enter: the value lands, the callback runs with the client
    set (what viser does for a browser's update; a server-side assignment has
    ``client=None``), and the form's submit commits it (app.fields; tests/test_app_fields.py
    types key by key)."""
    handle.value = value
    s._on_pose_fields(SimpleNamespace(client="a browser tab", target=handle))
    s.fields.commit("target")


def test_typed_fields_move_the_gizmo(app):
    """Typing a position and orientation moves the gizmo and solves for it."""
    _, s = app
    pos = np.array([0.45, 0.1, 0.6])
    _typed(s, s.ui_target.rpy, (180.0, 0.0, 30.0))
    _typed(s, s.ui_target.position, tuple(pos))
    _settle(s)
    np.testing.assert_allclose(s.gizmo.position, pos, atol=1e-9)
    q = rpy_to_wxyz([180.0, 0.0, 30.0])
    assert min(np.abs(s.gizmo.wxyz - q).max(), np.abs(s.gizmo.wxyz + q).max()) < 1e-6


def test_field_echoes_do_not_move_the_target(app):
    """The page sending back a value the server showed (even an older one) is no edit."""
    _, s = app
    first, second = s.lesson.presets["near"], s.lesson.presets["far"]
    s.set_target(first)
    _settle(s)
    echo = s.ui_target.position.value
    s.set_target(second)
    _settle(s)
    n = len(s.published)
    _typed(s, s.ui_target.position, echo)  # a late echo of the first pose's field value
    _settle(s)
    assert len(s.published) == n
    np.testing.assert_allclose(s.gizmo.position, pose_parts(second)[1], atol=1e-9)


def test_bad_setting_values_get_a_message_and_are_undone(app):
    """A negative tolerance is refused next to its field, and the field shows the kept value."""
    _, s = app
    _settle(s)
    tol = s.lesson.settings.tol
    s.ui_solver.tol_mm.value = -5.0
    _settle(s)
    note = s.ui_solver.messages["tol_mm"]
    assert note.visible and "between" in note.content
    assert s.lesson.settings.tol == tol and s.ui_solver.tol_mm.value == pytest.approx(tol * 1e3)
    s.ui_solver.max_iter.value = 0
    _settle(s)
    assert s.ui_solver.messages["max_iter"].visible and s.lesson.settings.max_iter == 200
    s.ui_solver.tol_mm.value = 2.0
    _settle(s)
    assert not note.visible and s.lesson.settings.tol == pytest.approx(2e-3)
    s.ui_solver.tol_mm.value = 1.0
    _settle(s)


def test_presets_snap_and_reason(app):
    """The unreachable preset says why (with the reach sphere); snap puts the target on the
    end effector."""
    _, s = app
    s.set_target(s.lesson.presets["unreachable"])
    _settle(s)
    assert not s.lesson.solved["fabrik"].result.converged
    assert "<b>no</b>" in s.ui_result.readout.content
    assert "Out of reach" in s.ui_lesson.status.content and s._scene.reach.visible
    s._on_snap(None)
    _settle(s)
    np.testing.assert_allclose(s.gizmo.position, s.robot.chain.fk(s.lesson.arm_q)[:3, 3], atol=1e-9)
    assert not s._scene.reach.visible


def test_compare_side_by_side_from_one_start(app):
    """Compare: both methods from the same start, the CCD arm beside FABRIK's with a copy of
    the target, a readout column and curves for each, an iteration per step."""
    server, s = app
    s.set_target(s.lesson.presets["mid"])
    _settle(s)
    s.ui_setup.compare.value = True
    _settle(s)
    _gesture(server, s, s.lesson.presets["far"])
    assert set(s.lesson.solved) == {"fabrik", "ccd"}
    q0 = {m: v.q0 for m, v in s.lesson.solved.items()}
    np.testing.assert_allclose(q0["fabrik"], q0["ccd"])
    assert s._scene.other.visible and s._scene.other.target.visible
    assert np.linalg.norm(s._scene.other.root.position) > s.robot.chain.reach
    readout = s.ui_result.readout.content
    assert readout.index("FABRIK") < readout.index("CCD")
    labels = [x["label"] for x in s.ui_result.plot.series]
    assert "FABRIK position (mm)" in labels and "CCD position (mm)" in labels
    assert s.ui_result.plot.scales["y"]["distr"] == plot.Y_SCALE["distr"]  # NaN draws nothing
    s.ui_steps.step.value = 1
    assert "Iteration 1/" in s.ui_steps.text.content and "CCD" in s.ui_steps.text.content
    s.ui_setup.compare.value = False
    _settle(s)
    assert not s._scene.other.visible
    labels = [x["label"] for x in s.ui_result.plot.series]
    assert not any(label.startswith("CCD") for label in labels)


def test_beyond_the_paper_reruns_from_the_same_start(app):
    """Ticking "beyond the paper" re-runs the trace on screen from the same start pose."""
    server, s = app
    _gesture(server, s, s.lesson.presets["near"])
    start = s.lesson.solved["fabrik"].q0.copy()
    s.ui_setup.beyond.value = True
    _settle(s)
    np.testing.assert_allclose(s.lesson.solved["fabrik"].q0, start)
    assert s.lesson.solved["fabrik"].result.iterations > 0
    stages = set(s.lesson.views["fabrik"].stage.tolist())
    assert "forward-pose" in stages
    s.ui_setup.beyond.value = False
    _settle(s)


def test_step_changes_ghosts_text_and_robot(app):
    """Moving the slider redraws: fewer ghosts early on, a detached skeleton on forward steps."""
    _, s = app
    s.set_target(s.lesson.presets["far"])
    _settle(s)
    view = s.lesson.views["fabrik"]
    assert len(view) > 4
    last = len(view) - 1
    main = s._scene.main
    n_last = len(main.ghosts.links[0].batched_positions)
    fwd = int(np.flatnonzero(~view.attached)[0])
    s.ui_steps.step.value = fwd
    assert s.lesson.step == fwd
    assert "Forward reaching" in s.ui_steps.text.content
    assert main.step.gap.visible
    assert len(main.ghosts.links[0].batched_positions) <= n_last
    s._move_step(+1)
    assert s.lesson.step == fwd + 1 and "Backward reaching" in s.ui_steps.text.content
    np.testing.assert_allclose(main.robot.q, view.q[fwd + 1])
    moving = [f for f in main.robot.urdf._joint_frames if f.name.count("/") == 3]
    assert moving and not any(f.visible for f in moving)  # a translucent copy shows the step
    s.ui_steps.ghosts.value = False
    assert len(main.ghosts.links[0].batched_positions) == 1  # only the step's copy
    s.ui_steps.ghosts.value = True
    assert main.tip_path.visible  # the tip's path over the iterations so far
    s.ui_steps.step.value = last
    assert all(f.visible for f in moving)


def test_play_advances_and_stops_at_the_end(app):
    """Each tick of Play shows the next step; the tick that reaches the last step stops Play
    (the button says Play again) and later ticks do nothing; Play at the end starts again from
    step 0, and Next stops it."""
    _, s = app
    _settle(s)
    last = s.lesson.last_step()
    assert last > 5
    s.ui_steps.step.value = last - 4
    s._set_playing(True)
    assert s.playing and s.ui_steps.play.label == "Pause"
    for k in range(last - 3, last):
        assert s.play_tick()
        assert s.lesson.step == k and s.ui_steps.step.value == k
    assert not s.play_tick()
    assert s.lesson.step == last and s.ui_steps.step.value == last
    assert not s.playing and s.ui_steps.play.label == "Play"
    assert not s.play_tick() and s.lesson.step == last
    s._set_playing(True)
    assert s.lesson.step == 0 and s.playing
    assert s.play_tick() and s.lesson.step == 1
    s._move_step(1, stop=True)
    assert not s.playing and s.lesson.step == 2 and not s.play_tick()
    s.ui_steps.step.value = last


def test_play_timer_ticks_until_the_end(app, monkeypatch):
    """The player's timer (run here in the test's thread, with no pause) ticks until the last
    step and stops; the timer of an older Play stops without a step."""
    import app.session as session_mod

    _, s = app
    _settle(s)
    monkeypatch.setattr(session_mod, "PLAY_PERIOD", 0.0)
    last = s.lesson.last_step()
    s.ui_steps.step.value = last - 3
    s._set_playing(True)
    old = s._play_run - 1
    s._play_timer(old)
    assert s.lesson.step == last - 3 and s.playing
    s._play_timer(s._play_run)
    assert s.lesson.step == last and not s.playing


def test_circle_demo_leaves_two_trails(app):
    """The 30-degree circle solves 13 points with both methods and draws both trails, each
    starting at the arm's tip."""
    _, s = app
    s.set_target(s.lesson.presets["mid"])
    _settle(s)
    tip = s.robot.chain.fk(s.lesson.arm_q)[:3, 3]
    s.ui_circle.spacing.value = "30°"
    s._on_circle(None)
    assert s.ui_circle.run.label == "Stop circle"
    _settle(s)  # the whole demo runs here (a session without threads does not pause)
    assert s._circle is None and s.ui_circle.run.label == "Run circle"
    trails = s._scene.trails
    assert set(trails.paths) == {"fabrik", "ccd"}
    assert all(len(p) == 14 for p in trails.paths.values())  # the start and 13 points
    for m in ("fabrik", "ccd"):
        np.testing.assert_allclose(trails.paths[m][0][0], tip, atol=1e-9)
        assert trails.lines[m].visible
    assert "Point 13/13" in s.ui_circle.status.content
    s._on_clear_trails(None)
    assert not trails.lines["fabrik"].visible


def test_open_a_builtin_lesson_and_a_bad_file(app):
    """Opening a built-in situation switches robot, sets its settings and target and solves;
    a bad uploaded file is refused in the panel."""
    _, s = app
    title = "Fig. 7: KUKA with joint 5 about z"
    s.open_lesson(s._builtin[title])
    _settle(s)
    assert s.robot.spec.label == "kuka_kr_z5"
    np.testing.assert_allclose(s.lesson.target, s._builtin[title]["target"])
    assert s.lesson.solved["fabrik"].result.iterations > 0
    assert title in s.ui_lessons.note.content
    assert s.ui_solver.start.value.startswith("the initial pose")
    s._on_upload_lesson(SimpleNamespace(target=SimpleNamespace(
        value=SimpleNamespace(name="x.json", content=b'{"dqfabrik_lesson": 1, "robot": "nope"}')
    )))  # fmt: skip
    assert "Not opened" in s.ui_lessons.note.content
    s.ui_setup.robot.value = "puma560"
    _settle(s)
    s.change("start", "arm")
    _settle(s)


def test_teach_sliders_and_joint_bars(app):
    """The joint bars show the step's angles; moving a teach slider poses the arm, and "use as
    start pose" re-runs the lesson from it."""
    _, s = app
    _settle(s)
    sliders = s.ui_joints.sliders
    assert len(sliders) == s.robot.chain.dof
    assert s.robot.chain.joint_names[0] in s.ui_joints.bars.content
    sliders[1].value = sliders[1].value + 20.0
    assert s.lesson.teaching
    q = np.radians([x.value for x in sliders])
    np.testing.assert_allclose(s._scene.main.robot.q, s.robot.chain.clip(q), atol=1e-9)
    s._use_taught("start")
    _settle(s)
    assert not s.lesson.teaching
    np.testing.assert_allclose(s.lesson.solved["fabrik"].q0, s.robot.chain.clip(q), atol=1e-9)


def test_projector_mode(app):
    """Projector mode enlarges the panel's text and shows its step window with the step's
    caption; its step bar steps like Prev, Play and Next (tests/test_browser_fields.py looks at
    the page)."""
    from app.gui import STEP_BAR

    _, s = app
    s.ui_lesson.projector.value = True
    assert "font-size" in s.ui_lesson.style.content and s.ui_projector.panel.visible
    assert "FABRIK: iteration" in s.ui_projector.caption.content
    last = s.lesson.last_step()
    s.ui_steps.step.value = 0
    bar = s.ui_projector.bar
    for label, step in ((STEP_BAR[2], 1), (STEP_BAR[2], 2), (STEP_BAR[0], 1)):
        bar._impl.value = label  # as the page's click sends it
        s._on_step_bar(SimpleNamespace(target=bar, client="a tab"))
        assert s.lesson.step == step
    assert f"iteration {s.lesson.display().views['fabrik'].iteration[1]}" in (
        s.ui_projector.caption.content
    )
    bar._impl.value = STEP_BAR[1]
    s._on_step_bar(SimpleNamespace(target=bar, client="a tab"))
    assert s.playing
    while s.play_tick():
        pass
    assert s.lesson.step == last and not s.playing
    s.ui_lesson.projector.value = False
    assert s.ui_lesson.style.content == "" and not s.ui_projector.panel.visible


def test_switch_robot(app):
    """Choosing another robot rebuilds the scene and solves for it; a planar arm gets a gizmo
    that stays in its plane."""
    _, s = app
    s.ui_setup.robot.value = "iiwa7"
    _settle(s)
    assert s.robot.spec.label == "iiwa7" and s.robot.chain.dof == 7
    assert "7 joints" in s.ui_setup.info.content
    assert s.lesson.views["fabrik"].q.shape[1] == 7
    s.ui_setup.robot.value = "scara"
    _settle(s)
    assert s.gizmo.active_axes == (True, True, False) and s.gizmo.disable_rotations
    assert s.ui_solver.orientation.value is False and "planar" in s.ui_setup.info.content
    s.ui_setup.robot.value = "puma560"
    _settle(s)
    assert s.robot.chain.dof == 6 and s.ui_solver.orientation.value is True


def test_custom_mesh_urdf_session(tmp_path: Path):
    """A session on a URDF file with package:// meshes loads it and solves."""
    from tests.test_app_robot import make_mesh_arm

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    spec = spec_from_arg(str(make_mesh_arm(tmp_path)))
    s = Session(server, shipped_specs(), spec)
    try:
        assert s.wait_ready(60)
        assert s.robot.chain.joint_names == ("j1", "j2", "j3")
        assert spec.label in s.ui_setup.robot.options
    finally:
        s.close()
        server.stop()


def test_the_gizmo_is_drawn_over_the_meshes(app):
    """The target gizmo is never hidden inside the arm's meshes (a gripper's tip lies between
    its fingers, inside the hand): it is drawn without the depth test."""
    _, s = app
    assert s.gizmo.depth_test is False


def test_export_sends_a_page_that_plays_the_lesson(app):
    """ "Export this lesson (HTML)" sends the tab one page, saved at once, that holds the
    lesson on screen as a recording; the panel says how many steps and how large."""
    from app import export
    from app.lessons import check, snapshot

    _, s = app
    _settle(s)
    sent = {}

    def send(name, data, save_immediately=False):
        sent[name] = (data, save_immediately)

    s._on_export_lesson(SimpleNamespace(client=SimpleNamespace(send_file_download=send)))
    ((name, (data, at_once)),) = sent.items()
    assert name.endswith(".html") and at_once
    page = data.decode()
    assert "window.__VISER_EMBED_DATA__=" in page
    same = export.record(check(snapshot(s.lesson, s.robot.spec.label, title="exported lesson")))
    assert same.html == page  # the lesson on screen, nothing else
    assert f"{same.steps} steps" in s.ui_lessons.note.content


@pytest.mark.parametrize("setting", [("method", "dls"), ("paper_vs_beyond", True)])
def test_circle_demo_runs_beside_any_lesson_method(app, setting):
    """The circle demo (FABRIK's and CCD's trails) runs whatever the lesson shows: a Jacobian
    method, or the paper-and-beyond comparison."""
    _, s = app
    name, value = setting
    assert s.change(name, value)
    _settle(s)
    s.ui_circle.spacing.value = "30°"
    s._on_circle(None)
    _settle(s)
    assert "Point 13/13" in s.ui_circle.status.content
    assert set(s._scene.trails.paths) == {"fabrik", "ccd"}
    s._on_clear_trails(None)
    assert s.change(name, "fabrik" if name == "method" else False)
    _settle(s)


def test_a_closed_tab_gets_no_camera_move():
    """A tab closed while its robot loads: the load's camera framing is not sent to it (viser
    would warn of a message queued on a closed connection, as the CI run printed once)."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        specs = shipped_specs()
        session = Session(server, specs, specs[0], threaded=False)
        assert session.wait_ready()

        def tab():  # a tab's camera as viser keeps it, reported by the page (16:9)
            return SimpleNamespace(_state=SimpleNamespace(update_timestamp=1.0), aspect=16 / 9)

        session.target = SimpleNamespace(camera=tab())
        session._frame_camera()  # an open tab's camera is framed
        framed = set(vars(session.target.camera)) - {"_state", "aspect"}
        session.close()
        session.target = SimpleNamespace(camera=tab())
        session._frame_camera()
        assert framed == {"up_direction", "position", "look_at"}
        assert set(vars(session.target.camera)) == {"_state", "aspect"}
    finally:
        server.stop()
