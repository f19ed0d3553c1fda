"""The lesson controller driven by event sequences, as a student's actions arrive (no viser).

Each test plays what a person does (a drag gesture's start, updates and end; a setting
changed; compare switched on), runs the jobs that come out the way the app's worker does, and
asserts on what the lesson then shows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqfabrik
from app.lesson import Lesson, run_job
from app.poses import BadPose, pose_parts
from tests.helpers import ReferenceFK


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


def _run(lesson: Lesson, job) -> bool:
    """What the worker does with a job: solve it, hand the answer back."""
    return lesson.accept(job, run_job(lesson.chain, job))


def _ready(chain) -> Lesson:
    lesson = Lesson(chain)
    assert _run(lesson, lesson.rerun())
    return lesson


def _path(a: np.ndarray, b: np.ndarray, n: int) -> list[np.ndarray]:
    """Poses from ``a`` to ``b`` (positions interpolated, ``b``'s orientation)."""
    out = []
    for t in np.linspace(0.0, 1.0, n + 1)[1:]:
        pose = b.copy()
        pose[:3, 3] = (1 - t) * a[:3, 3] + t * b[:3, 3]
        out.append(pose)
    return out


def _drag(lesson: Lesson, to: np.ndarray, moves: int = 5) -> tuple[np.ndarray, object]:
    """A whole gesture toward ``to``; returns the arm's pose at the grab and the release job."""
    grabbed = lesson.arm_q.copy()
    lesson.gesture_start()
    for pose in _path(lesson.target, to, moves):
        job = lesson.gesture_update(pose)
        assert job.kind == "follow"
        assert _run(lesson, job)
        assert lesson.display().following
    return grabbed, lesson.gesture_end(to)


def test_defaults_are_the_papers_method(puma):
    """The lesson starts in the paper's method: no refine, no folded passes in the trace."""
    lesson = _ready(puma)
    assert lesson.settings.beyond is False
    stages = set(lesson.views["fabrik"].stage.tolist())
    assert "refine" not in stages and not any(s.endswith("-pose") for s in stages)
    assert {"forward", "backward", "orientation"} <= stages


def test_release_shows_a_real_convergence_from_the_grab_pose(puma):
    """While dragging the arm follows, warm-started; on release the trace is the solve of the
    released target from the pose the arm had when the gesture began, with its iterations."""
    lesson = _ready(puma)
    far = lesson.presets["far"]
    lesson.gesture_start()
    grabbed = lesson.arm_q.copy()
    follows = []
    for pose in _path(lesson.target, far, 4):
        job = lesson.gesture_update(pose)
        q_prev = lesson.arm_q.copy()
        np.testing.assert_allclose(job.q0, q_prev)  # warm start: the previous move's answer
        assert _run(lesson, job)
        follows.append(job)
    late = follows[-1]
    release = lesson.gesture_end(far)
    assert release.kind == "lesson"
    np.testing.assert_allclose(release.q0, grabbed)
    solved = run_job(puma, release)
    # The drag's last move, solved after the release (the server was busy): the arm shows it
    # until the lesson comes, and the page says so.
    late_solved = run_job(puma, late)
    assert lesson.releasing and lesson.accept(late, late_solved)
    d = lesson.display()
    assert d.following and d.text.startswith("**Let go:**")
    np.testing.assert_allclose(d.q["fabrik"], late_solved["fabrik"].result.q)
    assert lesson.accept(release, solved)
    assert not lesson.releasing
    assert not lesson.accept(late, late_solved)  # once the lesson is in, a late move is dropped
    d = lesson.display()
    assert not d.following and d.step == d.last_step
    view = d.views["fabrik"]
    res = lesson.solved["fabrik"].result
    assert res.iterations > 0 and view.iteration[-1] == res.iterations
    np.testing.assert_allclose(view.q[0], grabbed, atol=1e-9)  # the trace starts at the grab
    direct = dqfabrik.solve(puma, far, q0=grabbed, **lesson.settings.solve_kwargs())
    assert direct.iterations == res.iterations  # the same solve, not a re-solve of an answer
    if res.converged:
        tip = ReferenceFK(puma, dqfabrik.robots.path("puma560")).tip(res.q)
        assert np.linalg.norm(tip[:3, 3] - far[:3, 3]) <= lesson.settings.tol + 1e-9


def test_a_follow_from_before_the_drag_or_after_a_new_lesson_is_dropped(puma):
    """After a release only that drag's moves may show until its lesson comes: not a move of
    an earlier drag, and none once another lesson (a setting changed) superseded the release."""
    lesson = _ready(puma)
    far = lesson.presets["far"]
    lesson.gesture_start()
    old = lesson.gesture_update(far)
    lesson.gesture_end(far)  # the first drag, its lesson not run
    lesson.gesture_start()
    moves = [lesson.gesture_update(p) for p in _path(far, lesson.presets["near"], 2)]
    lesson.gesture_end()
    assert not lesson.accept(old, run_job(puma, old))  # the earlier drag's
    assert lesson.accept(moves[-1], run_job(puma, moves[-1]))  # this drag's last
    change = lesson.change("tol_mm", 2.0)
    assert change.accepted and change.job is not None and not lesson.releasing
    assert not lesson.accept(moves[-1], run_job(puma, moves[-1]))
    assert not lesson.display().text.startswith("**Let go:**")


def test_a_lesson_that_comes_during_the_next_drag_leaves_the_arm_following(puma):
    """Let go, then grab again before the release's lesson came (a busy server runs the new
    drag's first move first): the lesson, when it comes, is kept for the page but the arm
    stays where the hand's move put it; a grab then let go without a move shows the lesson."""
    lesson = _ready(puma)
    far, near = lesson.presets["far"], lesson.presets["near"]
    lesson.gesture_start()
    for pose in _path(lesson.target, far, 3):
        assert _run(lesson, lesson.gesture_update(pose))
    first = lesson.gesture_end(far)  # its lesson waits
    lesson.gesture_start()
    move = lesson.gesture_update(_path(far, near, 3)[0])
    moved = run_job(puma, move)
    assert lesson.accept(move, moved)
    assert _run(lesson, first)  # the first release's lesson, late
    d = lesson.display()
    assert d.following
    np.testing.assert_allclose(d.q["fabrik"], moved["fabrik"].result.q)
    np.testing.assert_allclose(lesson.follow_q, moved["fabrik"].result.q)

    lesson = _ready(puma)  # again, and this time the second grab is let go without a move
    lesson.gesture_start()
    for pose in _path(lesson.target, far, 3):
        assert _run(lesson, lesson.gesture_update(pose))
    first = lesson.gesture_end(far)
    lesson.gesture_start()
    assert _run(lesson, first)
    assert lesson.gesture_end() is None  # nothing moved: the first release's lesson stays
    d = lesson.display()
    assert not d.following and d.step == d.last_step
    np.testing.assert_allclose(lesson.arm_q, lesson.solved["fabrik"].result.q)


def test_second_drag_starts_where_the_first_ended(puma):
    """The next gesture's trace starts from the first gesture's answer."""
    lesson = _ready(puma)
    _, job = _drag(lesson, lesson.presets["far"])
    assert _run(lesson, job)
    first = lesson.solved["fabrik"].result.q.copy()
    grabbed, job = _drag(lesson, lesson.presets["near"])
    np.testing.assert_allclose(grabbed, first)
    np.testing.assert_allclose(job.q0, first)


def test_a_click_without_a_move_solves_nothing(puma):
    """Grabbing and releasing the gizmo without moving keeps the trace on screen."""
    lesson = _ready(puma)
    _, job = _drag(lesson, lesson.presets["far"])
    _run(lesson, job)
    before, start = lesson.views, lesson.start_q()
    lesson.gesture_start()
    assert lesson.gesture_end(lesson.target.copy()) is None
    assert lesson.views is before and not lesson.display().following
    np.testing.assert_allclose(lesson.start_q(), start)  # a setting still re-runs from there


def test_setting_change_reruns_from_the_same_start(puma):
    """After a drag, ticking a setting re-runs the trace from the pose the drag began at."""
    lesson = _ready(puma)
    grabbed, job = _drag(lesson, lesson.presets["far"])
    assert _run(lesson, job)
    paper_iters = lesson.iterations("fabrik")
    for name, value in (("beyond", True), ("limits", False), ("tol_mm", 5.0), ("max_iter", 50)):
        change = lesson.change(name, value)
        assert change.accepted and change.job is not None, name
        np.testing.assert_allclose(change.job.q0, grabbed)
        assert _run(lesson, change.job)
        np.testing.assert_allclose(lesson.views["fabrik"].q[0], grabbed, atol=1e-9)
        assert lesson.iterations("fabrik") > 0, name
    assert paper_iters > 0
    assert lesson.change("max_iter", 50).job is None  # unchanged: nothing to re-run


def test_compare_starts_both_methods_from_one_pose_and_steps_them_together(puma):
    """Compare: FABRIK and CCD from the same start pose, stepped by iteration, both readouts."""
    lesson = _ready(puma)
    grabbed, job = _drag(lesson, lesson.presets["far"])
    assert _run(lesson, job)
    change = lesson.change("compare", True)
    assert _run(lesson, change.job)
    assert set(lesson.solved) == {"fabrik", "ccd"}
    for m in ("fabrik", "ccd"):
        np.testing.assert_allclose(lesson.solved[m].q0, grabbed)
        assert lesson.iterations(m) > 0
    its = {m: lesson.iterations(m) for m in lesson.solved}
    assert lesson.last_step() == max(its.values())
    lesson.set_step(1)
    d = lesson.display()
    assert "Iteration 1/" in d.text and "FABRIK" in d.text and "CCD" in d.text
    for m in ("fabrik", "ccd"):
        assert d.views[m].iteration[d.rows[m]] == 1
    assert d.plot.x_max == max(its.values())
    # Changing the method while comparing keeps both, from the same pose.
    change = lesson.change("method", "ccd")
    assert change.accepted and _run(lesson, change.job)
    for m in ("fabrik", "ccd"):
        np.testing.assert_allclose(lesson.solved[m].q0, grabbed)
        assert lesson.iterations(m) > 0


def test_rejected_values_keep_the_previous_one(puma):
    """Out-of-range or malformed values are refused with a message; nothing re-runs."""
    lesson = _ready(puma)
    before = lesson.settings
    for name, value in (
        ("tol_mm", -5),
        ("tol_mm", 0),
        ("tol_mm", float("nan")),
        ("tol_mm", "abc"),
        ("max_iter", 0),
        ("max_iter", 2.7),
        ("max_iter", 1e9),
        ("orientation_tol_deg", 400),
        ("method", "newton"),
        ("start", "elsewhere"),
        ("limits", "yes"),
        ("nonsense", 1),
    ):
        change = lesson.change(name, value)
        assert not change.accepted and change.message and change.job is None, (name, value)
    assert lesson.settings == before


def test_start_from_the_initial_pose(puma):
    """With the start setting on the initial pose, every lesson solve starts there."""
    lesson = _ready(puma)
    _, job = _drag(lesson, lesson.presets["far"])
    _run(lesson, job)
    change = lesson.change("start", "initial")
    np.testing.assert_allclose(change.job.q0, puma.clip(puma.default_q()))
    _, job = _drag(lesson, lesson.presets["near"])
    np.testing.assert_allclose(job.q0, puma.clip(puma.default_q()))


def test_trace_shows_every_attempt_and_counts_agree(puma):
    """A solve that restarts: the steps, the plot and the readout count the same iterations,
    and every attempt is in the trace."""
    lesson = _ready(puma)
    change = lesson.change("start", "initial")
    assert _run(lesson, change.job)
    job = lesson.set_target(lesson.presets["near"])  # paper FABRIK restarts here
    assert _run(lesson, job)
    res = lesson.solved["fabrik"].result
    assert res.attempts > 1
    view = lesson.views["fabrik"]
    assert int(view.iteration[-1]) == res.iterations
    assert set(view.attempt.tolist()) == set(range(res.attempts))
    d = lesson.display()
    assert d.plot.x_max == res.iterations
    assert "FABRIK restart" in d.plot.labels


def test_reasons_for_targets_not_met(puma):
    """Beyond reach (with the sphere), an unattainable orientation, pinned joints, budget."""
    lesson = _ready(puma)
    assert _run(lesson, lesson.set_target(lesson.presets["unreachable"]))
    d = lesson.display()
    assert d.out_of_reach and d.reasons["fabrik"].startswith("Out of reach")
    # The far preset's position with an orientation turned upside down.
    pose = lesson.presets["far"].copy()
    pose[:3, :3] = pose[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    lesson.change("max_iter", 1)
    assert _run(lesson, lesson.set_target(pose))
    d = lesson.display()
    assert not d.out_of_reach
    assert "budget of 1 iterations ran out" in d.reasons["fabrik"]


def test_orientation_reason_and_planar_arms():
    """A SCARA holds positions only (orientation off, refused on); a position it cannot reach
    is named; an orientation is called unattainable on a spatial arm only when it was shown."""
    scara = dqfabrik.robots.load("scara")
    lesson = _ready(scara)
    assert lesson.planar is not None and lesson.settings.orientation is False
    assert not lesson.change("orientation", True).accepted
    chain = dqfabrik.robots.load("puma560")
    lesson = _ready(chain)
    q = chain.clip(chain.default_q() + 0.3)
    pose = chain.fk(q)
    # An orientation that the arm cannot take at that point within its limits: flip about x.
    pose[:3, :3] = pose[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    lesson.change("max_iter", 60)
    _run(lesson, lesson.set_target(pose))
    res = lesson.solved["fabrik"].result
    reason = lesson.display().reasons["fabrik"]
    why = lesson.solved["fabrik"].diagnosis
    if "unattainable" in reason:  # only once the refine stage failed from every start
        assert why.starts_tried == 5 and res.position_error <= lesson.settings.tol
    assert res.converged or reason


def test_the_same_target_again_replays_the_lesson(puma):
    """Setting the target on screen again (a preset clicked twice) re-runs the lesson from its
    start, not from its own answer (which would take 0 iterations)."""
    lesson = _ready(puma)
    assert _run(lesson, lesson.set_target(lesson.presets["far"]))
    n, start = lesson.iterations("fabrik"), lesson.start_q()
    job = lesson.set_target(lesson.presets["far"])
    np.testing.assert_allclose(job.q0, start)
    assert _run(lesson, job) and lesson.iterations("fabrik") == n > 0


def test_newest_lesson_job_wins(puma):
    """An older lesson job's answer that arrives late is not shown."""
    lesson = _ready(puma)
    old = lesson.set_target(lesson.presets["far"])
    new = lesson.set_target(lesson.presets["near"])
    assert not lesson.accept(old, run_job(puma, old))
    assert lesson.accept(new, run_job(puma, new))
    np.testing.assert_allclose(lesson.target, lesson.presets["near"])


def test_steps_clamp_and_show_each_row(puma):
    """The step moves over the trace's rows; the arm shows the row's pose, the answer at the
    end."""
    lesson = _ready(puma)
    assert _run(lesson, lesson.set_target(lesson.presets["far"]))
    last = lesson.last_step()
    assert lesson.set_step(-4) == 0 and lesson.set_step(last + 9) == last
    lesson.set_step(0)
    d = lesson.display()
    np.testing.assert_allclose(d.q["fabrik"], d.views["fabrik"].q[0])
    assert "Step 0, start" in d.text
    lesson.set_step(last)
    np.testing.assert_allclose(lesson.display().q["fabrik"], lesson.solved["fabrik"].result.q)


@pytest.mark.parametrize(
    "wxyz, position",
    [
        ((1.0, 0.0, 0.0, 0.0), (float("nan"), 0.0, 0.3)),
        ((1.0, 0.0, 0.0, 0.0), (float("inf"), 0.0, 0.3)),
        ((0.0, 0.0, 0.0, 0.0), (0.3, 0.0, 0.3)),
        ((1.0, 0.0, 0.0, 0.0), (0.3, 0.0)),
        ((1.0, 0.0, 0.0), (0.3, 0.0, 0.3)),
        ((1.0, 0.0, 0.0, 0.0), np.zeros(5_000_000)),
        ((1.0, 0.0, 0.0, 0.0), (1e6, 0.0, 0.3)),
        ((1.0, 0.0, 0.0, 0.0), ("a", "b", "c")),
        ((2.0, 0.0, 0.0, 0.0), (0.3, 0.0, 0.3)),
    ],
)
def test_untrusted_gizmo_poses_are_refused(puma, wxyz, position):
    """NaN, inf, a zero or non-unit quaternion, wrong lengths, huge arrays, far positions and
    text never become targets."""
    lesson = Lesson(puma)
    with pytest.raises(BadPose):
        lesson.check_pose(wxyz, position)


def test_near_unit_gizmo_quaternions_are_normalised(puma):
    """A quaternion a little off unit length (float32 from the page) is normalised."""
    lesson = Lesson(puma)
    q = np.array([1.0, 0.2, 0.0, 0.0])
    pose = lesson.check_pose(q / np.linalg.norm(q) * 1.01, (0.3, 0.1, 0.5))
    wxyz, pos = pose_parts(pose)
    assert math.isclose(float(np.linalg.norm(wxyz)), 1.0, abs_tol=1e-12)
    np.testing.assert_allclose(pos, (0.3, 0.1, 0.5))


def test_step_by_joint_iteration_or_stage(puma):
    """Step granularity: a joint per step names the joint and its turn (the same answer as by
    stage); an iteration per step has one step per iteration."""
    lesson = _ready(puma)
    assert _run(lesson, lesson.set_target(lesson.presets["far"]))
    by_stage = lesson.solved["fabrik"].result
    stages = lesson.last_step()
    change = lesson.change("granularity", "joint")
    assert _run(lesson, change.job)
    by_joint = lesson.solved["fabrik"].result
    assert by_joint.iterations == by_stage.iterations
    np.testing.assert_allclose(by_joint.q, by_stage.q, atol=1e-9)
    assert lesson.last_step() > stages
    view = lesson.views["fabrik"]
    k = int(np.flatnonzero(view.joint >= 0)[0])
    lesson.set_step(k)
    text = lesson.display().text
    j = int(view.joint[k])
    assert puma.joint_names[j] in text and f"{math.degrees(view.turn[k]):+.1f}°" in text
    assert "a joint turn per step" in text
    change = lesson.change("granularity", "iteration")
    assert _run(lesson, change.job)
    res = lesson.solved["fabrik"].result
    restarts = int(np.sum(lesson.views["fabrik"].stage == "restart"))
    assert lesson.last_step() == res.iterations + restarts
    lesson.set_step(2)
    assert "an iteration per step" in lesson.display().text


def test_ccd_sweep_order_is_a_setting(puma):
    """CCD's sweep order (from the tip, the paper's, or from the base) re-runs CCD with it."""
    lesson = _ready(puma)
    lesson.change("method", "ccd")
    change = lesson.change("granularity", "joint")
    assert _run(lesson, change.job)
    first = lesson.views["ccd"].joint[lesson.views["ccd"].joint >= 0][0]
    assert first == puma.dof - 1  # tip first
    change = lesson.change("ccd_order", "base-first")
    assert change.accepted and _run(lesson, change.job)
    first = lesson.views["ccd"].joint[lesson.views["ccd"].joint >= 0][0]
    assert first == 0
    assert not lesson.change("ccd_order", "sideways").accepted


def test_teach_then_use_as_start_or_target(puma):
    """Posing the arm by hand shows that pose; "use as start" re-runs the lesson from it, "use
    as target" solves for its tip from the pose before."""
    lesson = _ready(puma)
    assert _run(lesson, lesson.set_target(lesson.presets["far"]))
    before = lesson.arm_q.copy()
    q = puma.clip(puma.default_q() + 0.4)
    lesson.teach(q)
    d = lesson.display()
    np.testing.assert_allclose(d.q["fabrik"], q)
    assert "Teach" in d.text
    job = lesson.use_as_start()
    np.testing.assert_allclose(job.q0, q)
    assert _run(lesson, job)
    np.testing.assert_allclose(lesson.views["fabrik"].q[0], q, atol=1e-9)
    lesson.teach(q + 0.1)
    job = lesson.use_as_target()
    np.testing.assert_allclose(job.target, puma.fk(puma.clip(q + 0.1)))
    assert _run(lesson, job) and lesson.solved["fabrik"].result.iterations > 0
    with pytest.raises(ValueError):
        lesson.teach([0.0, float("nan")])
    assert before.shape == (puma.dof,)
    big = lesson.teach(np.full(puma.dof, 50.0))  # clipped to the limits
    assert np.all(big <= puma.upper + 1e-12)


def test_the_panel_says_where_the_app_defaults_differ_from_the_library():
    """The sentence under the solver settings names each default that differs from
    dqfabrik.PAPER (the method the lesson starts with), with both values, and nothing else."""
    from app.lesson import Settings, default_differences

    app_opts = Settings().options()
    text = default_differences()
    diffs = app_opts.differences(dqfabrik.PAPER)
    assert set(diffs) == {"orientation_tol", "max_iter"}
    assert "orientation tolerance 0.1 ° (library 0.0573 °)" in text
    assert "max iterations 200 (library 300)" in text
    assert app_opts.refine is False and app_opts.fold_orientation is False  # the paper's method
