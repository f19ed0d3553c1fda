"""Compare any two or three methods (issue 17): from one start pose, stepped together by
iteration, each arm beside the last; a choice that cannot be made is refused with a reason."""

from __future__ import annotations

import numpy as np

import dqfabrik
from app.lesson import Lesson, run_job
from tests.helpers import live_session


def _run(lesson: Lesson, job) -> None:
    assert lesson.accept(job, run_job(lesson.chain, job))


def test_three_methods_from_one_start_stepped_together():
    chain = dqfabrik.robots.load("ur5")
    lesson = Lesson(chain)
    for name, value in (("compare", True), ("compare_with", "ccd"), ("compare_third", "dls")):
        change = lesson.change(name, value)
        assert change.accepted, change.message
    _run(lesson, lesson.set_target(lesson.presets["far"]))
    assert tuple(lesson.solved) == ("fabrik", "ccd", "dls")
    q0 = [s.q0 for s in lesson.solved.values()]
    for q in q0[1:]:
        np.testing.assert_array_equal(q, q0[0])
    its = {m: lesson.iterations(m) for m in lesson.solved}
    assert lesson.last_step() == max(its.values())
    lesson.set_step(1)
    d = lesson.display()
    assert "(all 3 from the same start pose)" in d.text
    for label in ("FABRIK", "CCD", "DLS"):
        assert f"**{label}**" in d.text
    for m, v in d.views.items():
        assert v.iteration[d.rows[m]] == min(1, its[m])
    assert d.plot.x_max == max(its.values())


def test_the_compared_set_keeps_its_methods_when_the_method_changes():
    lesson = Lesson(dqfabrik.robots.load("puma560"))
    for name, value in (("compare", True), ("compare_third", "dls")):
        assert lesson.change(name, value).accepted
    assert lesson.settings.methods() == ("fabrik", "ccd", "dls")
    assert lesson.change("method", "ccd").accepted  # CCD's arm takes FABRIK
    assert lesson.settings.methods() == ("ccd", "fabrik", "dls")
    assert lesson.change("method", "dls").accepted
    assert lesson.settings.methods() == ("dls", "fabrik", "ccd")
    assert lesson.change("compare_third", "").accepted
    assert lesson.settings.methods() == ("dls", "fabrik")


def test_a_method_is_compared_once():
    lesson = Lesson(dqfabrik.robots.load("puma560"))
    assert lesson.change("compare", True).accepted
    change = lesson.change("compare_with", "fabrik")
    assert not change.accepted and change.message == "FABRIK is the method"
    change = lesson.change("compare_third", "ccd")
    assert not change.accepted and change.message == "CCD is compared already"
    assert lesson.change("compare_third", "pseudo-inverse").accepted
    change = lesson.change("compare_with", "pseudo-inverse")
    assert not change.accepted and change.message == "Pseudo-inverse is the third arm already"
    assert not lesson.change("compare_third", "newton").accepted
    assert lesson.settings.methods() == ("fabrik", "ccd", "pseudo-inverse")


def test_session_stands_three_arms_side_by_side():
    """Each compared arm beside the last, with its label and target copy, a readout column and
    a curve; a refused choice says why under the choices and shows the choice in force."""
    with live_session() as s:
        s.ui_setup.compare.value = True
        s.drain()
        assert s.ui_setup.compare_with.visible and s.ui_setup.compare_third.visible
        s.ui_setup.compare_third.value = "DLS"
        s.drain()
        scene = s._scene
        assert tuple(s.lesson.solved) == ("fabrik", "ccd", "dls")
        arms = (scene.main, scene.other, scene.third)
        assert all(a.visible for a in arms[1:]) and all(a.target.visible for a in arms[1:])
        assert [a.label.text for a in arms] == ["FABRIK", "CCD", "DLS"]
        offset = np.asarray(scene.other.root.position)
        np.testing.assert_allclose(scene.third.root.position, 2 * offset)
        readout = s.ui_result.readout.content
        assert readout.index("FABRIK") < readout.index("CCD") < readout.index("DLS")
        labels = [x["label"] for x in s.ui_result.plot.series]
        assert "DLS position (mm)" in labels
        s.ui_setup.compare_with.value = "FABRIK"  # the method itself: refused
        s.drain()
        assert s.ui_setup.message.visible and "FABRIK is the method" in s.ui_setup.message.content
        assert s.ui_setup.compare_with.value == "CCD"
        s.ui_setup.compare_third.value = "none"
        s.drain()
        assert not s.ui_setup.message.visible
        assert not scene.third.visible and scene.other.visible
        s.ui_setup.compare.value = False
        s.drain()
        assert not scene.other.visible and not s.ui_setup.compare_with.visible
