"""A session on a live viser server, driven through the server's own message path (no browser)."""

from __future__ import annotations

import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import viser

from app.latency import drag
from app.robot import shipped_specs, spec_from_arg
from app.runner import pose_parts, rpy_to_wxyz
from app.session import Session


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    session = Session(server, specs, specs[0])
    assert session.wait_ready(60)
    yield server, session
    session.close()
    server.stop()


def _settle(session: Session) -> None:
    time.sleep(0.05)
    assert session.worker.wait_idle(60)


def test_first_solve_is_drawn(app):
    """On start the default robot solves toward the mid preset and the panel shows it."""
    _, s = app
    assert s.robot.spec.label == "puma560"
    assert "fabrik" in s.views and s.published
    assert "| FABRIK |" in s.ui_result.readout.content
    assert s.ui_steps.step.value == len(s.views["fabrik"]) - 1
    assert "Step" in s.ui_steps.text.content


def test_drag_message_solves_for_the_new_pose(app):
    """A gizmo message moves the target; the solve for it is drawn; fields follow the gizmo."""
    server, s = app
    wxyz, pos = pose_parts(s._scene.presets["far"])
    before = len(s.published)
    drag(server, wxyz, pos)
    pub = s.wait_published(s._seq, 60)
    assert pub is not None and len(s.published) > before
    np.testing.assert_allclose(s.gizmo.position, pos)
    np.testing.assert_allclose(s.ui_target.position.value, np.round(pos, 4), atol=1e-4)
    res = s.solved["fabrik"].result
    if res.converged:
        np.testing.assert_allclose(s.robot.chain.fk(res.q)[:3, 3], pos, atol=2e-3)
    x, fpos = s.ui_result.plot.data[0], s.ui_result.plot.data[1]
    assert len(x) == len(fpos) and np.nanmin(fpos) >= -6


def test_burst_of_drags_newest_wins(app):
    """30 drags in a burst give fewer solves than drags, and the last drawn one is the newest."""
    server, s = app
    wxyz, p0 = pose_parts(s._scene.presets["mid"])
    start = s.worker.ran["solve"]
    path = [p0 + [0.004 * i, 0.0, 0.0] for i in range(30)]
    for p in path:
        drag(server, wxyz, p)
    _settle(s)
    ran = s.worker.ran["solve"] - start
    assert 1 <= ran < 30
    np.testing.assert_allclose(s.ui_target.position.value, np.round(path[-1], 4), atol=1e-4)


def _typed(s: Session, handle, value) -> None:
    """A user's edit of a field: the value lands, then the callback runs with the client set
    (what viser does for a browser's update; a server-side assignment has ``client=None``)."""
    handle.value = value
    s._on_fields(SimpleNamespace(client="a browser tab", target=handle))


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
    server, s = app
    first, second = s._scene.presets["near"], s._scene.presets["far"]
    s.set_target(first)
    _settle(s)
    echo = s.ui_target.position.value
    s.set_target(second)
    _settle(s)
    seq = s._seq
    _typed(s, s.ui_target.position, echo)  # a late echo of the first pose's field value
    _settle(s)
    assert s._seq == seq
    np.testing.assert_allclose(s.gizmo.position, pose_parts(second)[1], atol=1e-9)


def test_presets_and_snap(app):
    """Presets move the target there; snap puts it on the end effector."""
    _, s = app
    s.set_target(s._scene.presets["unreachable"])
    _settle(s)
    assert not s.solved["fabrik"].result.converged
    assert "**no**" in s.ui_result.readout.content
    s._on_snap(None)
    _settle(s)
    np.testing.assert_allclose(
        s.gizmo.position, s.robot.chain.fk(s._scene.main.q)[:3, 3], atol=1e-9
    )


def test_settings_compare_and_paper_only(app):
    """Compare solves both methods and shows the overlay; paper-only drops refine."""
    _, s = app
    s.ui_solver.start.value = "initial pose (paper)"
    s.ui_setup.compare.value = True
    _settle(s)
    s.set_target(s._scene.presets["far"])
    _settle(s)
    assert set(s.solved) == {"fabrik", "ccd"} and s._scene.other.visible
    assert "| FABRIK | CCD |" in s.ui_result.readout.content
    data = s.ui_result.plot.data
    assert not np.isnan(data[1]).all() and not np.isnan(data[3]).all()
    s.ui_solver.paper_only.value = True
    _settle(s)
    stages = set(s.views["fabrik"].stage.tolist())
    assert "refine" not in stages and "orientation" in stages
    s.ui_solver.paper_only.value = False
    s.ui_setup.compare.value = False
    s.ui_solver.start.value = "previous solution (continuity)"
    _settle(s)
    assert not s._scene.other.visible


def test_step_changes_ghosts_text_and_robot(app):
    """Moving the slider redraws: fewer ghosts early on, a detached skeleton on forward steps."""
    _, s = app
    s.ui_solver.start.value = "initial pose (paper)"
    s.set_target(s._scene.presets["far"])
    _settle(s)
    view = s.views["fabrik"]
    assert len(view) > 4
    last = len(view) - 1
    n_last = len(s._scene.ghosts.links[0].batched_positions)
    fwd = int(np.flatnonzero(~view.attached)[0])
    s.ui_steps.step.value = fwd
    assert s.step == fwd
    assert "Forward reaching" in s.ui_steps.text.content
    assert s._scene.step.gap.visible
    n_fwd = len(s._scene.ghosts.links[0].batched_positions)
    assert n_fwd <= n_last
    s._move_step(+1)
    assert s.step == fwd + 1 and "Backward reaching" in s.ui_steps.text.content
    np.testing.assert_allclose(s._scene.main.q, view.q[fwd + 1])
    moving = [f for f in s._scene.main.urdf._joint_frames if f.name.count("/") == 3]
    assert moving and not any(f.visible for f in moving)  # a translucent copy shows the step
    s.ui_steps.ghosts.value = False
    assert len(s._scene.ghosts.links[0].batched_positions) == 1  # only the step's copy
    s.ui_steps.ghosts.value = True
    s.ui_steps.step.value = last
    assert all(f.visible for f in moving)
    s.ui_solver.start.value = "previous solution (continuity)"
    _settle(s)


def test_play_advances_and_stops_at_the_end(app):
    """Play walks through the steps and stops at the last one."""
    import app.session as session_mod

    _, s = app
    old = session_mod.PLAY_PERIOD
    session_mod.PLAY_PERIOD = 0.01
    try:
        s.ui_steps.step.value = 0
        s._set_playing(True)
        deadline = time.monotonic() + 20
        while s._playing and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not s._playing
        assert s.step == len(s.views["fabrik"]) - 1
        assert "Play" in s.ui_steps.buttons.options
    finally:
        session_mod.PLAY_PERIOD = old


def test_circle_demo_leaves_two_trails(app):
    """The 30-degree circle solves 12 points with both methods and draws both trails."""
    import app.session as session_mod

    _, s = app
    session_mod.CIRCLE_PAUSE, old = 0.0, session_mod.CIRCLE_PAUSE
    try:
        s.set_target(s._scene.presets["mid"])
        _settle(s)
        s.ui_circle.spacing.value = "30°"
        s._on_circle(None)
        deadline = time.monotonic() + 120
        while s._circle is not None and time.monotonic() < deadline:
            time.sleep(0.05)
        _settle(s)
    finally:
        session_mod.CIRCLE_PAUSE = old
    trails = s._scene.trails
    assert set(trails.paths) == {"fabrik", "ccd"}
    assert all(len(p) == 12 for p in trails.paths.values())
    assert trails.lines["fabrik"].visible and trails.lines["ccd"].visible
    assert "Point 12/12" in s.ui_circle.status.content
    s._on_clear_trails(None)
    assert not trails.lines["fabrik"].visible


def test_switch_robot(app):
    """Choosing another robot rebuilds the scene and solves for it."""
    _, s = app
    s.ui_setup.robot.value = "iiwa7"
    _settle(s)
    assert s.robot.spec.label == "iiwa7" and s.robot.chain.dof == 7
    assert "7 joints" in s.ui_setup.info.content
    assert s.views["fabrik"].q.shape[1] == 7
    s.ui_setup.robot.value = "puma560"
    _settle(s)
    assert s.robot.chain.dof == 6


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
