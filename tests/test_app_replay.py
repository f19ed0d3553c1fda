"""Replays (issue 15, items 5 and 6): a saved lesson reopens as it was saved, and a target
loaded from the experiment panel solves to the run's numbers, on both solver paths.

A lesson is saved and opened through the functions the page's buttons call
(:func:`app.lessons.snapshot` and :func:`~app.lessons.dumps` on Save, :func:`~app.lessons.loads`
and :meth:`app.lesson.Lesson.restore` on Open); the jobs run with ``compiled=False`` (plain
Python) and ``compiled=True`` (numba), crossed: saved on one path, reopened on the other.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import dqfabrik
from app.lesson import Lesson, run_job
from app.lessons import check, dumps, loads, snapshot

PATHS = (False, True)


def _run(lesson: Lesson, job, compiled: bool) -> None:
    solved = run_job(lesson.chain, job, compiled=compiled)
    assert all(s.result.compiled is compiled for s in solved.values())
    assert lesson.accept(job, solved)


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


def _numbers(lesson: Lesson) -> dict:
    return {
        m: (s.result.iterations, s.result.attempts, s.result.converged)
        for m, s in lesson.solved.items()
    }


def _reopened(chain, text: str, compiled: bool) -> Lesson:
    lesson = Lesson(chain)
    _run(lesson, lesson.rerun(), compiled)
    _run(lesson, lesson.restore(loads(text)), compiled)
    return lesson


@pytest.mark.parametrize("saved_on", PATHS)
@pytest.mark.parametrize(
    "changes, step",
    [
        ((), 0),  # the paper's method on PUMA's far preset: the budget runs out (200 it)
        ((), 37),
        ((("compare", True), ("granularity", "iteration")), 0),
        ((("beyond", True), ("granularity", "joint"), ("tol_mm", 0.5)), 5),
        ((("method", "ccd"), ("start", "initial")), 12),
    ],
)
def test_a_saved_lesson_reopens_as_it_was_saved(puma, saved_on, changes, step):
    """Save at a step, reopen on the other path too: the same start pose, settings,
    iterations, attempts and convergence per method, the same step and the same text."""
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), saved_on)
    for key in ("far", "mid", "far"):
        _run(lesson, lesson.set_target(lesson.presets[key]), saved_on)
    for name, value in changes:
        change = lesson.change(name, value)
        assert change.accepted, change.message
        _run(lesson, change.job, saved_on)
    assert lesson.set_step(step) == step
    shown = lesson.display()
    text = dumps(snapshot(lesson, "puma560", title="t"))
    assert json.loads(text)["dqfabrik_lesson"] == 2
    for compiled in PATHS:
        again = _reopened(puma, text, compiled)
        assert again.settings == lesson.settings
        np.testing.assert_array_equal(again.start_q(), lesson.start_q())
        np.testing.assert_array_equal(again.target, lesson.target)
        assert _numbers(again) == _numbers(lesson)
        assert again.step == step
        seen = again.display()
        assert seen.last_step == shown.last_step
        assert seen.rows == shown.rows
        # Step 0 names the start pose: the saved lesson's (only the label differs).
        assert seen.text.replace("the saved lesson's start pose", "START") == shown.text.replace(
            lesson.start_label(), "START"
        )
        for m in lesson.solved:
            np.testing.assert_allclose(
                again.solved[m].result.q, lesson.solved[m].result.q, atol=1e-9
            )


def test_the_paper_far_target_fails_on_both_paths_alike(puma):
    """The case of the report (137 iterations saved, 140 reopened): the same numbers on both
    paths, saved at step 0 and reopened at step 0 (it reopened at the last step)."""
    numbers = []
    for compiled in PATHS:
        lesson = Lesson(puma)
        _run(lesson, lesson.rerun(), compiled)
        _run(lesson, lesson.set_target(lesson.presets["far"]), compiled)
        lesson.set_step(0)
        again = _reopened(puma, dumps(snapshot(lesson, "puma560")), not compiled)
        assert again.step == 0 and again.display().text.startswith("**Step 0, start.**")
        numbers.append(_numbers(again))
    assert numbers[0] == numbers[1]


def test_version_1_files_still_open(puma):
    """A version-1 file (the app's settings, ``beyond`` for both stages) opens with refine and
    fold_orientation as ``beyond`` says."""
    for beyond in (False, True):
        v1 = {
            "dqfabrik_lesson": 1,
            "robot": "puma560",
            "target": Lesson(puma).presets["far"].tolist(),
            "start_q": puma.clip(puma.default_q()).tolist(),
            "settings": {"beyond": beyond, "tol": 0.002, "granularity": "iteration"},
            "step": 3,
        }
        saved = check(json.loads(json.dumps(v1)))
        lesson = Lesson(puma)
        _run(lesson, lesson.rerun(), False)
        _run(lesson, lesson.restore(saved), False)
        opt = lesson.settings.options()
        assert (opt.refine, opt.fold_orientation) == (beyond, beyond)
        assert opt.tol == 0.002 and lesson.step == 3
        # Saved again, it is a version 2 file in dqfabrik's vocabulary.
        v2 = snapshot(lesson, "puma560")
        assert v2["options"] == opt.to_dict()
        assert v2["app"] == {
            "compare": False,
            "compare_with": "ccd",
            "compare_third": "",
            "paper_vs_beyond": False,
            "points": False,
            "closed": False,
            "start": "arm",
            "granularity": "iteration",
        }


# ----------------------------------------------------------------- experiment targets


@pytest.fixture(scope="module")
def puma_run(puma):
    """A run of 40 puma560 targets in the lesson's settings (the paper's method), compiled."""
    from app.experiment import ExperimentRunner

    dqfabrik.warmup()  # the compiled path (the plain one gives the same answers, slower)
    lesson = Lesson(puma)
    runner = ExperimentRunner()
    runner.start(puma, 40, "random", lesson.settings, lesson.initial_q)
    assert runner.wait(600)
    assert runner.result is not None, runner.error
    return runner.result


@pytest.mark.parametrize("compiled", PATHS)
def test_a_target_loaded_from_the_run_has_the_runs_numbers(puma, puma_run, compiled):
    """The slowest FABRIK, slowest CCD and most different targets, loaded as the panel loads
    them (after moving the arm elsewhere, with start set to the arm's pose): both methods
    need the iterations the run reported, and the panel says nothing differs."""
    from app.experiment import RUN_START_LABEL, pick, replay_note, run_start, target_pose

    exp = puma_run
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), compiled)
    _run(lesson, lesson.set_target(lesson.presets["far"]), compiled)  # the arm is elsewhere
    _run(lesson, lesson.change("compare", True).job, compiled)
    for key in ("slowest-fabrik", "slowest-ccd", "difference"):
        i = pick(exp, key)
        note = replay_note(exp, lesson.settings, i)
        assert "the lesson's solve is the run's" in note
        job = lesson.set_target_from(target_pose(exp, i, lesson.target), run_start(exp), "x")
        _run(lesson, job, compiled)
        for m, run in exp.runs.items():
            res = lesson.solved[m].result
            assert (res.iterations, res.attempts, res.converged) == (
                int(run.iterations[i]),
                int(run.attempts[i]),
                bool(run.converged[i]),
            ), (key, m)
            np.testing.assert_allclose(res.q, run.q[i], atol=1e-9)
    assert RUN_START_LABEL  # step 0's label for such a start (the panel passes it)


def test_the_panel_says_what_differs_from_the_run(puma, puma_run):
    """A setting changed after the run: the note names it, with both values."""
    from app.experiment import replay_note, run_differences

    lesson = Lesson(puma)
    for name, value, words in (
        ("tol_mm", 2.0, "tolerance 2 mm (the run: tolerance 1 mm)"),
        ("max_iter", 50, "max iterations 50 (the run: max iterations 200)"),
        ("beyond", True, "refine on (the run: refine off)"),
    ):
        changed = Lesson(puma)
        assert changed.change(name, value).accepted
        diffs = run_differences(puma_run, changed.settings)
        assert words in diffs, diffs
        assert words in replay_note(puma_run, changed.settings, 0)
        assert "can differ" in replay_note(puma_run, changed.settings, 0)
    assert run_differences(puma_run, lesson.settings) == []


def test_tolerances_reopen_bit_for_bit(puma):
    """Numbers typed in the panel's units (mm, degrees) reopen as exactly the same floats."""
    lesson = Lesson(puma)
    for name, value in (("orientation_tol_deg", 0.37), ("tol_mm", 0.3), ("max_iter", 77)):
        assert lesson.change(name, value).accepted
    again = loads(dumps(snapshot(lesson, "puma560")))["settings"]
    for attr in ("tol", "orientation_tol", "max_iter"):
        assert again[attr] == getattr(lesson.settings, attr)
        assert type(again[attr]) is type(getattr(lesson.settings, attr))
