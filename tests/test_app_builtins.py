"""Every built-in lesson's note against what the app computes (issue 15, item 7), on the plain
and the compiled solver paths: each claim a note makes is checked here, every lesson has steps
to step through, the notes differ, and the camera frames both arms and the target."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from app.lesson import Lesson, circle_path, circle_solve, circle_verdict, run_job
from app.lessons import builtin_lessons
from app.robot import load_robot, spec_from_arg
from app.scene import PANEL_SHARE, arm_points, project
from app.session import COMPARE_GAP, lesson_camera
from app.traceview import METHODS

PATHS = (False, True)


@pytest.fixture(scope="module")
def builtins() -> dict[str, dict]:
    return builtin_lessons()


def _opened(saved: dict, compiled: bool) -> Lesson:
    chain = dqfabrik.robots.load(saved["robot"])
    lesson = Lesson(chain)
    for make in (lesson.rerun, lambda: lesson.restore(saved)):
        job = make()
        assert lesson.accept(job, run_job(chain, job, compiled=compiled))
    assert all(s.result.compiled is compiled for s in lesson.solved.values())
    return lesson


def _its(lesson: Lesson, m: str) -> int:
    return lesson.iterations(m)


def _attempt_ends(result, attempt: int) -> tuple[np.ndarray, np.ndarray]:
    tr = result.trace
    rows = np.flatnonzero((tr.attempt == attempt) & ~np.isnan(tr.q).any(axis=1))
    its = tr.iteration[rows]
    ends = rows[np.append(its[1:] != its[:-1], True)]
    return tr.position_error[ends], tr.orientation_error[ends]


def test_every_note_is_its_own_and_every_lesson_has_steps(builtins):
    notes = [s["note"] for s in builtins.values()]
    assert len(set(notes)) == len(notes)
    for compiled in PATHS:
        for title, saved in builtins.items():
            lesson = _opened(saved, compiled)
            assert lesson.last_step() > 0, title
            assert lesson.step == 0 and "Iteration 0/0" not in lesson.display().text


@pytest.mark.parametrize("compiled", PATHS)
def test_scara_notes(builtins, compiled):
    fig45 = _opened(builtins["Fig. 4-5: one SCARA target, FABRIK vs CCD"], compiled)
    assert fig45.settings.tol == 0.01 and fig45.settings.start == "initial"
    assert _its(fig45, "fabrik") < _its(fig45, "ccd")

    far = _opened(builtins["Fig. 5: a far SCARA target, where CCD is slow"], compiled)
    assert round(np.linalg.norm(far.target[:2, 3]), 2) == 0.68 and round(far.chain.reach, 2) == 0.7
    assert _its(far, "ccd") > 2 * _its(far, "fabrik")
    pos, _ = _attempt_ends(far.solved["ccd"].result, 0)
    assert np.all(-np.diff(pos[-3:]) < 2e-3)  # each of the last sweeps gains under 2 mm

    near = _opened(builtins["Near the base, where FABRIK is slow (Table 1)"], compiled)
    assert _its(near, "fabrik") >= 3 * _its(near, "ccd")
    view = near.views["fabrik"]
    assert view.base_gap[view.stage == "forward"].min() > 0  # the base carried off

    behind = _opened(builtins["SCARA target behind the base: limits pin both joints"], compiled)
    chain, res = behind.chain, behind.solved["fabrik"].result
    np.testing.assert_allclose(np.degrees(chain.upper), 170.0, atol=0.5)
    view = behind.views["fabrik"]
    q = view.q[(view.attempt == 0) & view.attached]
    pinned = np.isclose(q, chain.lower, atol=1e-6) | np.isclose(q, chain.upper, atol=1e-6)
    assert pinned[-1].all()  # the first attempt ends with both joints at a limit
    pos, _ = _attempt_ends(res, 0)
    assert pos[-1] == pos[-2]  # its error stopped changing
    assert res.attempts > 1 and res.converged


@pytest.mark.parametrize("compiled", PATHS)
def test_circle_notes(builtins, compiled):
    """Each circle lesson has steps (the first leg from zeros); run round its circle as the
    demo does, both methods meet every point 10 degrees apart, and the verdict at the end
    names the method that needed fewer iterations per point, with the computed means."""
    for spacing in (10, 30):
        saved = builtins[f"Fig. 6: circle, points {spacing} deg apart"]
        assert saved["demo"] == f"circle-{spacing}"
        lesson = _opened(saved, compiled)
        assert lesson.last_step() > 0 and lesson.settings.start == "initial"
        targets = circle_path(lesson.chain, lesson.target[:3, :3], spacing, lesson.arm_q)
        q = {m: lesson.arm_q.copy() for m in METHODS}
        totals = {m: 0 for m in METHODS}
        met = {m: True for m in METHODS}
        for pose in targets:
            for m in METHODS:
                res = circle_solve(lesson.chain, pose[:3, 3], m, q[m], lesson.settings, compiled)
                q[m], totals[m] = res.q, totals[m] + res.iterations
                met[m] &= res.converged
        if spacing == 10:
            assert all(met.values())
        verdict = circle_verdict(totals, len(targets))
        fewer = min(METHODS, key=lambda m: totals[m])
        means = {m: f"{totals[m] / len(targets):.2f}" for m in METHODS}
        label = {"fabrik": "FABRIK", "ccd": "CCD"}[fewer]
        assert verdict.startswith(f"{label} needed fewer") and all(
            v in verdict for v in means.values()
        )
        assert (
            "paper found FABRIK better" not in saved["note"]
            or "what this app computes" in (saved["note"])
        )


@pytest.mark.parametrize("compiled", PATHS)
def test_figure_7_notes(builtins, compiled):
    z5 = _opened(builtins["Fig. 7: KUKA with joint 5 about z"], compiled)
    y5 = _opened(builtins["Fig. 7: KUKA with joint 5 about y"], compiled)
    assert z5.solved["fabrik"].result.converged and y5.solved["fabrik"].result.converged
    assert _its(z5, "fabrik") < _its(y5, "fabrik")
    for lesson in (z5, y5):  # Algorithm 2 after the position passes, in every iteration
        view = lesson.views["fabrik"]
        for it in range(1, int(view.iteration.max()) + 1):
            stages = list(view.stage[view.iteration == it])
            assert stages[-1] == "orientation" and "backward" in stages

    puma = _opened(builtins["Fig. 7: PUMA: the wrist singularity"], compiled)
    res = puma.solved["fabrik"].result
    pos, ori = _attempt_ends(res, 0)
    tol, ori_tol = puma.settings.tol, puma.settings.orientation_tol
    assert np.isclose(ori_tol, np.radians(0.1))
    assert pos[-1] <= tol and ori[-1] > ori_tol  # the tip on the target, orientation short
    assert abs(ori[-1] - ori[-2]) < 1e-6 * ori[-1]  # and no longer changing: a stall
    assert res.attempts == 2 and res.converged
    assert abs(np.degrees(res.q[4])) < 1.0  # the wrist almost straight
    change = puma.change("beyond", True)
    assert puma.accept(change.job, run_job(puma.chain, change.job, compiled=compiled))
    beyond = puma.solved["fabrik"].result
    assert beyond.converged and beyond.attempts == 1


@pytest.mark.parametrize("title", ["SCARA target behind the base: limits pin both joints",
                                   "Fig. 4-5: one SCARA target, FABRIK vs CCD",
                                   "Fig. 6: circle, points 30 deg apart",
                                   "Fig. 7: PUMA: the wrist singularity"])  # fmt: skip
def test_the_camera_frames_both_arms_and_the_target(builtins, title):
    """The arms (a planar arm at every configuration of the lesson's traces, a spatial one at
    its start and answer), the target and (compare) CCD's copy of it all project into the part
    of a 1280x720 canvas the panel leaves free."""
    saved = builtins[title]
    lesson = _opened(saved, False)
    robot = load_robot(spec_from_arg(saved["robot"]))
    view = np.array([0.56, -0.66, 0.0])
    right = np.cross(-view, [0.0, 0.0, 1.0])
    offset = COMPARE_GAP * robot.size * right / np.linalg.norm(right)
    cam = lesson_camera(robot, lesson, offset, 1280 / 720)
    if lesson.planar is not None:  # top-down
        np.testing.assert_allclose(cam.position[:2], cam.look_at[:2], atol=1e-9)
    points = [arm_points(robot, [lesson.target])]
    for i, (_m, v) in enumerate(lesson.views.items()):
        # A planar arm: every configuration of the trace; a spatial one: start and answer.
        rows = np.flatnonzero(v.attached) if lesson.planar is not None else [0, v.answer]
        points.append(v.points[rows].reshape(-1, 3) + (offset if i else 0.0))
    if lesson.settings.compare:
        points.append(lesson.target[:3, 3][None] + offset)
    xy, depth = project(np.concatenate(points), cam, 1280 / 720)
    assert np.all(depth > 0)
    assert xy[:, 0].min() >= -1.0 and xy[:, 0].max() <= 1.0 - 2 * PANEL_SHARE
    assert np.abs(xy[:, 1]).max() <= 1.0
