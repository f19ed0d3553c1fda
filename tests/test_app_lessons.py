"""Saved lessons: the round trip through a file, refusals of bad files, and the paper's
built-in situations doing what their notes say."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dqfabrik
from app.lesson import Lesson, run_job
from app.lessons import MAX_BYTES, builtin_lessons, check, dumps, loads, snapshot


def _run(lesson: Lesson, job) -> bool:
    return lesson.accept(job, run_job(lesson.chain, job))


@pytest.fixture(scope="module")
def builtins() -> dict[str, dict]:
    return builtin_lessons()


def _opened(saved: dict) -> Lesson:
    chain = dqfabrik.robots.load(saved["robot"])
    lesson = Lesson(chain)
    assert _run(lesson, lesson.rerun())
    assert _run(lesson, lesson.restore(saved))
    return lesson


def test_round_trip_through_a_file():
    """Save a lesson mid-way, load the file into a fresh lesson: same target, start pose,
    settings, trace and step."""
    chain = dqfabrik.robots.load("puma560")
    lesson = Lesson(chain)
    _run(lesson, lesson.rerun())
    _run(lesson, lesson.set_target(lesson.presets["far"]))
    for name, value in (("compare", True), ("tol_mm", 2.0), ("granularity", "iteration")):
        _run(lesson, lesson.change(name, value).job)
    lesson.set_step(3)
    text = dumps(snapshot(lesson, "puma560", title="far"))
    again = _opened(loads(text))
    np.testing.assert_allclose(again.target, lesson.target, atol=1e-12)
    np.testing.assert_allclose(again.start_q(), lesson.start_q(), atol=1e-12)
    assert again.settings == lesson.settings
    assert again.step == 3
    for m in ("fabrik", "ccd"):
        assert again.iterations(m) == lesson.iterations(m)


def test_paper_and_beyond_round_trip_through_a_file():
    """A lesson saved with the paper's method beside Beyond the paper reopens so: the same two
    arms with the same iterations."""
    chain = dqfabrik.robots.load("puma560")
    lesson = Lesson(chain)
    _run(lesson, lesson.set_target(lesson.presets["far"]))
    _run(lesson, lesson.change("paper_vs_beyond", True).job)
    again = _opened(loads(dumps(snapshot(lesson, "puma560"))))
    assert again.settings == lesson.settings
    assert again.settings.methods() == ("fabrik+paper", "fabrik+beyond")
    for m in again.settings.methods():
        assert again.iterations(m) == lesson.iterations(m)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"dqfabrik_lesson": 3}, "not a dqfabrik lesson"),
        ({"dqfabrik_lesson": True}, "not a dqfabrik lesson"),
        ({"robot": "../../etc/passwd"}, "robot"),
        ({"target": [[1, 0], [0, 1]]}, "target"),
        ({"target": np.full((4, 4), np.nan).tolist()}, "target"),
        ({"target": (2 * np.eye(4)).tolist()}, "rigid"),
        ({"options": {"tol": -1}}, "tol"),
        ({"options": {"tol": "1"}}, "tol"),
        ({"options": {"max_iter": 2.5}}, "max_iter"),
        ({"options": {"max_iter": 10**6}}, "max_iter"),
        ({"options": {"method": "newton"}}, "method"),
        ({"options": {"limits": "yes"}}, "limits"),
        ({"options": {"refine": True, "fold_orientation": False}}, "both"),
        ({"options": {"ccd_aim": "classic"}}, "ccd_aim"),
        ({"options": {"seed": 3}}, "seed"),
        ({"options": {"__class__": 1}}, "unknown option"),
        ({"options": []}, "options must be an object"),
        ({"app": {"start": "elsewhere"}}, "start"),
        ({"app": {"tol": 0.1}}, "unknown app field"),
        ({"app": {"compare": True, "paper_vs_beyond": True}}, "cannot both"),
        ({"app": {"paper_vs_beyond": "yes"}}, "paper_vs_beyond"),
        ({"settings": {"tol": 0.1}}, "version 2"),
        ({"step": -1}, "step"),
        ({"demo": "rm -rf"}, "demo"),
        ({"note": "x" * 5000}, "note"),
    ],
)
def test_bad_lesson_files_are_refused(change, message):
    """Every field is checked: wrong types, shapes, ranges and names are refused by name."""
    good = snapshot(Lesson(dqfabrik.robots.load("puma560")), "puma560")
    good["target"] = np.asarray(good["target"]).tolist()
    bad = {**good, **change}
    for part in ("options", "app"):  # a change to one option keeps the others
        if isinstance(change.get(part), dict):
            bad[part] = {**good[part], **change[part]}
    with pytest.raises(ValueError, match=message):
        loads(json.dumps(bad))
    with pytest.raises(ValueError, match="at most"):
        loads(" " * (MAX_BYTES + 1))
    with pytest.raises(ValueError, match="JSON"):
        loads("{not json")
    check(json.loads(json.dumps(good)))  # the good one passes


@pytest.mark.parametrize(
    "change, message",
    [
        ({"settings": {"tol": -1}}, "tol"),
        ({"settings": {"max_iter": 2.5}}, "max_iter"),
        ({"settings": {"method": "newton"}}, "method"),
        ({"settings": {"limits": "yes"}}, "limits"),
        ({"settings": {"__class__": 1}}, "unknown setting"),
    ],
)
def test_bad_version_1_files_are_refused(change, message):
    """Version 1's settings are checked as before."""
    v1 = {"dqfabrik_lesson": 1, "robot": "puma560", "target": np.eye(4).tolist()}
    check(v1)
    with pytest.raises(ValueError, match=message):
        check({**v1, **change})


def test_builtin_situations_open(builtins):
    """Each built-in situation opens on its robot and solves; the paper's Figure 7 targets are
    reached by the paper's method (checked by yourdfpy's FK)."""
    from tests.helpers import ReferenceFK

    assert len(builtins) >= 9
    for title, saved in builtins.items():
        lesson = _opened(saved)
        res = lesson.solved[lesson.settings.methods()[0]].result
        assert res.iterations > 0, title
        if title.startswith("Fig. 7"):
            ref = ReferenceFK(lesson.chain, dqfabrik.robots.path(saved["robot"]))
            tip = ref.tip(res.q)
            assert np.linalg.norm(tip[:3, 3] - saved["target"][:3, 3]) < 1e-3, title


def test_near_the_base_fabrik_is_slower(builtins):
    """The near-base SCARA situation: FABRIK needs more iterations than CCD (the paper's
    observation)."""
    lesson = _opened(builtins["Near the base, where FABRIK is slow (Table 1)"])
    assert lesson.iterations("fabrik") > lesson.iterations("ccd")


def test_far_target_ccd_is_slower(builtins):
    """The far SCARA situation: CCD needs more iterations than FABRIK."""
    lesson = _opened(builtins["Fig. 5: a far SCARA target, where CCD is slow"])
    assert lesson.iterations("ccd") > lesson.iterations("fabrik")


def test_behind_the_base_both_joints_pin(builtins):
    """Behind the SCARA's base both joints end pinned at a limit in the first attempt, which
    stalls, and the solver restarts."""
    lesson = _opened(builtins["SCARA target behind the base: limits pin both joints"])
    view = lesson.views["fabrik"]
    chain = lesson.chain
    first = (view.attempt == 0) & view.attached
    q = view.q[first]
    pinned = np.isclose(q, chain.lower, atol=1e-6) | np.isclose(q, chain.upper, atol=1e-6)
    assert pinned.all(axis=1).any()
    assert lesson.solved["fabrik"].result.attempts > 1
