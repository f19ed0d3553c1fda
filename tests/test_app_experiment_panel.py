"""The experiment panel in a session on a live viser server (no browser).

The session runs no thread of its own (``threaded=False``: the tests drain its jobs); a run has
its thread, and the tests wait for it to end (a join), or hold it at its first progress report
when it must still be going.
"""

from __future__ import annotations

import threading
from types import SimpleNamespace

import numpy as np
import pytest
import viser

from app.experiment import colours, pick, target_pose
from app.experiment_panel import CLOUD_NAME
from app.latency import drag, grab, release
from app.poses import pose_parts
from app.robot import shipped_specs, spec_from_arg
from app.session import Session


@pytest.fixture(scope="module")
def app():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = Session(server, shipped_specs(), spec_from_arg("scara"), threaded=False)
    assert session.wait_ready()
    yield server, session
    session.close()
    server.stop()


def _run(session: Session, n: int) -> None:
    p = session.experiment
    p.n.value = n  # as the page sends a typed number
    assert p.start()
    assert p.wait(120)  # the run's thread has ended: its results are drawn
    assert p.experiment is not None


def _load_robot(session: Session, name: str) -> None:
    session.worker.submit("robot", spec_from_arg(name))
    session.drain()
    assert session.robot.spec.label == name and session.wait_ready()


def test_run_shows_table_histogram_and_cloud(app):
    """A run of 60 SCARA targets: Table 1 beside the paper, the histogram, a cloud node of
    60 points coloured by the lesson's method's iterations, the picks enabled."""
    _, s = app
    _run(s, 60)
    p = s.experiment
    exp = p.experiment
    assert exp is not None and len(exp) == 60 and exp.kind == "rings"
    assert "Done: 60 targets" in p.status.content and not p.progress.visible
    assert "11.66" in p.table.content and "FABRIK" in p.table.content
    assert p.histogram.visible and len(p.histogram.data[0]) == len(p.histogram.data[1])
    assert p.cloud is not None and p.cloud.name == CLOUD_NAME
    assert p.cloud.points.shape == (60, 3)
    np.testing.assert_allclose(p.cloud.points, exp.positions, atol=1e-6)
    np.testing.assert_array_equal(p.cloud.colors, colours(exp, "iterations", "fabrik"))
    assert not p.download.disabled and not p.picks["slowest-ccd"].disabled
    assert p.run.label == "Run experiment"


def test_colours_follow_the_lesson_method_and_the_dropdown(app):
    """Switching the lesson to CCD recolours the cloud by CCD's iterations; 'which needed
    fewer' colours blue, red and grey; the checkbox hides the cloud."""
    _, s = app
    p = s.experiment
    exp = p.experiment
    assert s.change("method", "ccd")
    np.testing.assert_array_equal(p.cloud.colors, colours(exp, "iterations", "ccd"))
    assert "CCD iterations" in p.key.content
    p.colour_by.value = "which needed fewer"
    np.testing.assert_array_equal(p.cloud.colors, colours(exp, "fewer", "ccd"))
    assert "tie" in p.key.content
    p.show_cloud.value = False
    assert not p.cloud.visible
    p.show_cloud.value = True
    p.colour_by.value = "iterations (lesson's method)"
    # A Jacobian method's lesson: the experiment ran FABRIK and CCD, and shows FABRIK's.
    assert s.change("method", "dls")
    np.testing.assert_array_equal(p.cloud.colors, colours(exp, "iterations", "fabrik"))
    assert "FABRIK iterations" in p.key.content
    assert s.change("method", "fabrik")
    s.drain()


def test_loading_a_target_moves_the_lesson_and_solves(app):
    """The 'slowest FABRIK target' button loads that target (its position, the current
    rotation) as the lesson's target and the lesson solves it."""
    _, s = app
    p = s.experiment
    exp = p.experiment
    s.drain()
    before = s.published[-1].seq
    i = pick(exp, "slowest-fabrik")
    expected = target_pose(exp, i, s.lesson.target)
    p._on_pick("slowest-fabrik")(None)
    assert s.drain() == 1
    got = s.published[-1]
    assert got.seq > before and got.kind == "lesson"
    np.testing.assert_allclose(s.lesson.target, expected, atol=1e-12)
    np.testing.assert_allclose(s.published[-1].target, expected, atol=1e-12)
    np.testing.assert_allclose(s.gizmo.position, exp.positions[i], atol=1e-6)
    assert p.index.value == i and f"Target #{i}" in p.picked.content
    # The typed number: a bad one is refused and kept; a good one loads.
    p.index.value = 10_000
    assert p.index_message.visible and p.index.value == i
    p.index.value = 3
    assert not p.index_message.visible
    p.load_index(p._index)
    s.drain()
    np.testing.assert_allclose(s.lesson.target[:3, 3], exp.positions[3], atol=1e-12)


def test_bad_n_is_refused_and_the_old_value_stays(app):
    _, s = app
    p = s.experiment
    p.n.value = 60
    for bad in (5, 60_000, -3):
        p.n.value = bad
        assert p.n_message.visible and "kept 60" in p.n_message.content
        assert p.n.value == 60 and p._n == 60
    p.n.value = 100
    assert not p.n_message.visible and p._n == 100


def test_download_sends_the_csv_or_says_why_not(app, tmp_path):
    """Download CSV sends the bench's CSV to the clicking tab, saved at once (not through a
    notification's link); without a tab, a message."""
    from dqfabrik.bench.experiment import read_csv

    _, s = app
    p = s.experiment
    sent = {}

    def send(name, data, save_immediately=False):
        sent[name] = (data, save_immediately)

    p._on_download(SimpleNamespace(client=SimpleNamespace(send_file_download=send)))
    ((name, (data, at_once)),) = sent.items()
    assert at_once
    assert name.endswith(".csv") and "scara" in name
    (tmp_path / name).write_bytes(data)
    back = read_csv(tmp_path / name)
    np.testing.assert_array_equal(
        back.runs["fabrik"].iterations, p.experiment.runs["fabrik"].iterations
    )
    p._on_download(SimpleNamespace(client=None))
    assert "No browser tab" in p.status.content


def test_shift_click_near_a_point_loads_it(app):
    """A shift-click whose ray passes a target point loads that target."""
    _, s = app
    p = s.experiment
    exp = p.experiment
    k = 7
    origin = exp.positions[k] + np.array([0.0, 0.0, 2.0])
    event = SimpleNamespace(ray_origin=tuple(origin), ray_direction=(0.0, 0.0, -1.0))
    p._on_scene_click(event)
    s.drain()
    np.testing.assert_allclose(s.lesson.target[:3, 3], exp.positions[k], atol=1e-12)


def test_dragging_is_not_blocked_by_a_run(app):
    """While a run is going (held at its first progress report, a quarter of the way, so that
    it cannot end first), every move of a drag is followed and the release solved: the run has
    its own thread, and the session's jobs never wait for it. Cancelled, the run shows the
    targets it did."""
    server, s = app
    p = s.experiment
    report = p.runner.on_progress
    reached, gate = threading.Event(), threading.Event()

    def held(*args) -> None:
        reached.set()
        gate.wait(120)  # a hang guard; the test sets the gate
        report(*args)

    p.runner.on_progress = held
    p.n.value = 1000
    try:
        assert p.start()
        assert reached.wait(120)  # the run has solved its first chunk and waits there
        before = len(s.published)
        a = s.lesson.target.copy()
        grab(server)
        for t in np.linspace(0, 1, 6)[1:]:
            pose = a.copy()
            pose[0, 3] += 0.05 * t
            drag(server, *pose_parts(pose))
            assert s.drain() == 2  # this move's gesture, then its follow solve
        release(server)
        assert s.drain() == 2  # the release, then the lesson's solve
        kinds = [q.kind for q in s.published[before:]]
        assert kinds == ["follow"] * 5 + ["lesson"]
        assert p.running and "Solving 1,000 targets" in p.status.content
    finally:
        p.cancel()
        gate.set()
        assert p.wait(120)
        p.runner.on_progress = report
    assert p.experiment.cancelled and len(p.experiment) < 1000
    assert "Cancelled" in p.status.content


def test_a_new_robot_cancels_the_run_and_clears_the_cloud(app):
    """Switching robot during a run stops it without showing it, removes the cloud and the
    results; the panel is ready for the new robot."""
    _, s = app
    p = s.experiment
    p.n.value = 50_000
    assert p.start() and p.cloud is not None
    _load_robot(s, "planar3")
    assert p.wait(60)  # the old run's thread has ended, without a word to the panel
    assert p.cloud is None and p.experiment is None and p.table.content == ""
    assert p.run.label == "Run experiment" and p.picks["slowest-fabrik"].disabled
    _run(s, 40)  # random targets on the new arm
    assert p.experiment.kind == "random" and p.cloud.points.shape == (40, 3)
    assert "11.66" not in p.table.content


def test_a_kind_that_is_no_option_is_refused(app):
    """A target kind the dropdown does not offer (a forged message) starts nothing."""
    _, s = app
    p = s.experiment
    good = p.kind.value
    p.kind._impl.value = "grid"  # what a forged update would leave in the handle
    try:
        assert not p.start() and not p.running
        assert "Unknown target kind" in p.status.content
    finally:
        p.kind._impl.value = good
