"""Why a target was not met (issue 15, items 2 and 8): every reason is established by the
check it names, on both solver paths.

* PUMA in the paper's method, presets Far, Mid, Far: the reason must not call the orientation
  unattainable, since Beyond the paper converges from the same start; it says in how many
  iterations, and switching Beyond the paper on converges in exactly that many.
* A 21 cm drag on PUMA that the arm followed but the paper's method fails on release: the
  reason says how the error behaved and offers Beyond the paper.
* The error patterns (oscillates, grows, creeps, stalls) on sequences built to be each.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from app import diagnosis
from app.diagnosis import Diagnosis, diagnose, error_pattern
from app.lesson import Lesson, run_job

PATHS = (False, True)
DRAG = np.array([0.795, -0.445, 0.412])
"""A 21 cm drag from PUMA's mid preset in this direction: every move of the drag is met (the
arm follows it), the paper's FABRIK is not on release."""


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


def _run(lesson: Lesson, job, compiled: bool) -> dict:
    solved = run_job(lesson.chain, job, compiled=compiled)
    assert lesson.accept(job, solved)
    return solved


def _drag(lesson: Lesson, to: np.ndarray, compiled: bool, moves: int = 10) -> bool:
    """A gesture to ``to`` in ``moves`` steps; whether every move was met (the arm followed)."""
    start = lesson.target.copy()
    lesson.gesture_start()
    followed = True
    for t in np.linspace(0.0, 1.0, moves + 1)[1:]:
        pose = to.copy()
        pose[:3, 3] = (1 - t) * start[:3, 3] + t * to[:3, 3]
        solved = _run(lesson, lesson.gesture_update(pose), compiled)
        followed &= all(s.result.converged for s in solved.values())
    _run(lesson, lesson.gesture_end(to), compiled)
    return followed


def _check_offer(lesson: Lesson, compiled: bool) -> int:
    """The reason offers Beyond the paper with N iterations; one click (the setting) converges
    from the same start in N iterations. Returns N."""
    d = lesson.display()
    reason = d.reasons["fabrik"]
    assert "unattainable" not in reason and "not attainable" not in reason
    n = d.offer["fabrik"]
    assert f"converges in {n} iterations" in reason
    start = lesson.start_q()
    change = lesson.change("beyond", True)
    assert change.accepted
    np.testing.assert_array_equal(change.job.q0, start)
    _run(lesson, change.job, compiled)
    res = lesson.solved["fabrik"].result
    assert res.converged and res.iterations == n
    after = lesson.display()
    assert after.reasons["fabrik"] == "" and after.offer == {}
    return n


@pytest.mark.parametrize("compiled", PATHS)
def test_far_mid_far_offers_beyond_instead_of_an_unattainable_orientation(puma, compiled):
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), compiled)
    for key in ("far", "mid", "far"):
        _run(lesson, lesson.set_target(lesson.presets[key]), compiled)
    res = lesson.solved["fabrik"].result
    assert not res.converged and res.iterations == 200  # the case of the report
    reason = lesson.display().reasons["fabrik"]
    assert reason.startswith("The budget of 200 iterations ran out in")
    assert f"in {res.attempts} attempts" in reason
    # The first attempt's error, as the reason quotes it, is the trace's.
    why = lesson.solved["fabrik"].diagnosis
    assert why.pattern in ("oscillates", "grows", "creeps", "stalls")
    assert f"error {why.pattern}" in reason
    _check_offer(lesson, compiled)


@pytest.mark.parametrize("compiled", PATHS)
def test_the_paper_and_beyond_side_by_side(puma, compiled):
    """Far, Mid, Far in the paper's method, then "Show both side by side" (the setting
    Compare paper and beyond): two arms from the same start, the paper's FABRIK with the very
    answer it gave alone (iterations, attempts, errors) and Beyond the paper converged in the
    iterations the reason promised; stepping is by iteration, the step text names both, the
    plot has a curve per arm, and nothing is offered any more (the beyond arm is on screen)."""
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), compiled)
    for key in ("far", "mid", "far"):
        _run(lesson, lesson.set_target(lesson.presets[key]), compiled)
    alone = lesson.solved["fabrik"].result
    n = lesson.display().offer["fabrik"]
    start = lesson.start_q()
    change = lesson.change("paper_vs_beyond", True)
    assert change.accepted and lesson.settings.comparing and not lesson.settings.compare
    np.testing.assert_array_equal(change.job.q0, start)
    _run(lesson, change.job, compiled)
    assert list(lesson.solved) == ["fabrik+paper", "fabrik+beyond"]
    paper = lesson.solved["fabrik+paper"].result
    beyond = lesson.solved["fabrik+beyond"].result
    assert (paper.iterations, paper.attempts, paper.converged) == (
        alone.iterations, alone.attempts, False,
    )  # fmt: skip
    np.testing.assert_allclose(paper.q, alone.q, atol=1e-12)
    assert beyond.converged and beyond.iterations == n
    d = lesson.display()
    assert d.offer == {} and set(d.views) == {"fabrik+paper", "fabrik+beyond"}
    assert d.last_step == max(paper.iterations, beyond.iterations)
    assert "FABRIK (paper)" in d.text and "FABRIK (beyond)" in d.text
    labels = [s["label"] for s in d.plot.series]
    assert "FABRIK (paper) position (mm)" in labels and "FABRIK (beyond) position (mm)" in labels
    # The other comparison switches this one off, and back.
    assert lesson.change("compare", True).accepted
    assert lesson.settings.methods() == ("fabrik", "ccd") and not lesson.settings.paper_vs_beyond
    assert lesson.change("paper_vs_beyond", True).accepted and not lesson.settings.compare


@pytest.mark.parametrize("compiled", PATHS)
def test_a_21_cm_drag_gets_its_explanation_and_the_way_out(puma, compiled):
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), compiled)
    to = lesson.target.copy()
    to[:3, 3] += 0.21 * DRAG / np.linalg.norm(DRAG)
    assert _drag(lesson, to, compiled)  # the arm followed every move
    res = lesson.solved["fabrik"].result
    assert not res.converged
    reason = lesson.display().reasons["fabrik"]
    assert reason.startswith("The budget of 200 iterations ran out")
    # The quoted pattern is that of the first attempt's errors.
    pos, _ = diagnosis.attempt_errors(res.trace, 0)
    pattern, phrase = error_pattern(pos)
    assert pattern == lesson.solved["fabrik"].diagnosis.pattern == "creeps"
    assert phrase in reason and "before the solver restarted" in reason
    assert _check_offer(lesson, compiled) < 20


def test_error_patterns():
    """Each pattern on a sequence built to be it, with the numbers it was decided on."""
    up_down = 10 + np.tile([0.0, 1.0], 20)
    assert error_pattern(up_down)[0] == "oscillates"
    assert "between 10 and 11 mm" in error_pattern(up_down)[1]
    creep = 20 * 0.99 ** np.arange(60)
    pattern, phrase = error_pattern(creep)
    assert pattern == "creeps"
    assert "from 14.8 to 11.1 mm over its last 29 iterations (1 % in the last one)" in phrase
    assert error_pattern(np.full(20, 3.0), "°")[0] == "stalls"
    assert error_pattern(np.linspace(1, 3, 20), "°")[0] == "grows"
    assert error_pattern(np.array([5.0, 4.0])) == ("", "")


def test_unattainable_only_after_every_start_failed(puma, monkeypatch):
    """The orientation is called unattainable only when the refine stage failed from the
    lesson's start and every random start; if one start meets it, the reason says which."""
    target = puma.fk(puma.clip(puma.default_q() + 0.3))
    q0 = puma.clip(puma.default_q())
    opt = Lesson(puma).settings.options().replace(refine=True, fold_orientation=True)
    unmet = dqfabrik.solve(puma, target, opt, q0=q0, max_iter=1, trace=True)
    fake = unmet.__class__(**{**unmet.__dict__, "converged": False, "position_error": 0.0})
    met = dqfabrik.solve(puma, target, opt, q0=q0)
    assert met.converged
    calls = []

    def never(chain, target, options, q0, **kw):
        calls.append(q0)
        return fake

    monkeypatch.setattr(diagnosis.dqfabrik, "solve", never)
    why = diagnose(puma, fake, target, q0, opt)
    assert why.starts_tried == len(calls) == 1 + diagnosis.EXTRA_STARTS
    assert "looks unattainable" in why.text and "from 5 starts" in why.text
    answers = iter([fake, fake, met])
    monkeypatch.setattr(diagnosis.dqfabrik, "solve", lambda *a, **k: next(answers))
    why = diagnose(puma, fake, target, q0, opt)
    assert "unattainable" not in why.text
    assert f"from random start 2 of 4 the target is met in {met.iterations}" in why.text
    assert why.starts_tried == 3
    assert diagnose(puma, met, target, q0, opt) == Diagnosis()
