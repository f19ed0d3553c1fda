"""Point FABRIK beside DQ FABRIK in the lesson (issue 17): stepped together, and every number
the panel says of it is the case on screen.

The point chain's facts are checked against their own definitions (link lengths, the tip's
distance to the target, the run's iterations) and the per-joint table against
:func:`dqfabrik.points.joint_mismatch` (tested on its own in tests/test_methods.py).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import dqfabrik
from app import gui as panel
from app.lesson import Lesson, run_job
from app.lessons import check, dumps, loads, snapshot
from app.traceview import beside
from dqfabrik.points import joint_mismatch
from tests.helpers import live_session


def _lesson(name: str = "puma560", preset: str = "far") -> Lesson:
    chain = dqfabrik.robots.load(name)
    lesson = Lesson(chain)
    assert lesson.change("method", "fabrik").accepted
    change = lesson.change("points", True)
    assert change.accepted, change.message
    job = lesson.set_target(lesson.presets[preset])
    assert lesson.accept(job, run_job(chain, job))
    return lesson


def test_point_fabrik_needs_dq_fabrik_and_no_comparison():
    """It is drawn beside DQ FABRIK only: refused for another method, switched off by a
    comparison or another method, and it switches a comparison off."""
    lesson = Lesson(dqfabrik.robots.load("ur5"))
    assert lesson.change("method", "ccd").accepted
    change = lesson.change("points", True)
    assert not change.accepted and "FABRIK" in change.message and not lesson.settings.points
    assert lesson.change("method", "fabrik").accepted
    assert lesson.change("compare", True).accepted
    assert lesson.change("points", True).accepted
    assert lesson.settings.points and not lesson.settings.compare
    assert lesson.change("paper_vs_beyond", True).accepted
    assert not lesson.settings.points
    assert lesson.change("points", True).accepted and not lesson.settings.paper_vs_beyond
    assert lesson.change("method", "dls").accepted and not lesson.settings.points


@pytest.mark.parametrize("name", ["puma560", "ur5", "iiwa7", "scara"])
def test_point_chain_steps_with_dq_fabrik(name):
    """At every step the point chain is its run after the iteration DQ FABRIK's row is in (its
    own last iteration at the last step), with the link lengths kept and the start's base."""
    lesson = _lesson(name)
    solved = lesson.solved["fabrik"]
    pr = solved.points
    assert pr is not None and pr.trace.shape[0] == pr.iterations + 1
    start = dqfabrik.dq.translation(lesson.chain.frames(solved.q0))
    np.testing.assert_allclose(pr.trace[0], start, atol=1e-12)
    view = lesson.views["fabrik"]
    last = lesson.last_step()
    for k in range(last + 1):
        lesson.set_step(k)
        d = lesson.display()
        want = (
            pr.iterations
            if k == last
            else min(int(view.iteration[d.rows["fabrik"]]), pr.iterations)
        )
        assert d.points.iteration == want
        np.testing.assert_array_equal(d.points.points, pr.trace[want])
        lengths = np.linalg.norm(np.diff(d.points.points, axis=0), axis=1)
        np.testing.assert_allclose(lengths, pr.lengths, atol=1e-9)


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", text)]


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_what_the_panel_says_of_point_fabrik_is_the_case_on_screen(name):
    """The tip's distance, the iterations of both methods, the worst joint and its angle, the
    tip gap and every table cell are computed for the step shown."""
    lesson = _lesson(name)
    solved = lesson.solved["fabrik"]
    for k in (1, lesson.last_step()):
        lesson.set_step(k)
        d = lesson.display()
        pts = d.points.points
        err_mm = np.linalg.norm(pts[-1] - lesson.target[:3, 3]) * 1e3
        shown = beside(err_mm, lesson.settings.tol * 1e3, 1)  # 1 decimal, more near the tol
        assert f"its tip is {shown} mm from the target" in d.points_text
        assert f"after iteration {d.points.iteration}/{solved.points.iterations}" in d.points_text
        m = joint_mismatch(lesson.chain, solved.q0, pts)
        for j, row in enumerate(d.points_rows):
            assert row[0] == lesson.chain.joint_names[j]
            assert row[1] == f"{math.degrees(m.turn[j]):.1f}"
            asked = math.isfinite(m.axis_angle[j]) and m.turn[j] >= math.radians(0.05)
            assert row[2] == (f"{math.degrees(m.axis_angle[j]):.1f}" if asked else "–")
            assert row[3] == f"{math.degrees(m.over_limit[j]):.1f}"
        if "the most is" in d.points_text:
            cells = [float(r[2]) for r in d.points_rows if r[2] != "–"]
            worst = d.points_rows[[r[2] for r in d.points_rows].index(f"{max(cells):.1f}")][0]
            assert f"the most is {worst}, {max(cells):.1f}°" in d.points_text
            assert f"tip {m.tip_gap * 1e3:.1f} mm from point FABRIK's tip" in d.points_text
    # At the last step: the run's outcome and DQ FABRIK's, from the same start.
    if solved.points.converged and solved.result.converged:
        its = solved.result.iterations
        assert f"It met the target in {solved.points.iterations} iteration" in d.points_text
        assert f"DQ FABRIK, turning each joint about its axis, in {its} iteration" in d.points_text


def test_a_planar_arm_can_follow_its_point_chain():
    """On the SCARA (parallel vertical axes) every link turns about its joint's axis, and the
    panel says so instead of naming a worst joint."""
    lesson = _lesson("scara", "mid")
    lesson.set_step(lesson.last_step())
    d = lesson.display()
    assert "the real joints can make them" in d.points_text
    assert all(r[2] in ("0.0", "–") for r in d.points_rows)


def test_a_saved_lesson_keeps_point_fabrik():
    lesson = _lesson("ur5")
    saved = loads(dumps(snapshot(lesson, "ur5")))
    assert saved["settings"]["points"] is True
    bad = snapshot(lesson, "ur5")
    bad["options"]["method"] = "ccd"
    with pytest.raises(ValueError, match="points"):
        check(bad)


def test_points_html_shows_the_table():
    lesson = _lesson("puma560")
    d = lesson.display()
    page = panel.points_html(d.points_text, d.points_rows)
    assert f'id="{panel.POINTS_ID}"' in page
    for row in d.points_rows:
        assert f">{row[0]}</td>" in page
    assert panel.points_html("", []) == ""


def test_session_draws_the_point_chain_over_the_arm():
    """Ticked in a session: the chain is drawn at the step's points under the main arm, the
    panel shows its paragraph, and unticking hides both."""
    with live_session() as s:
        s.ui_setup.points.value = True
        s.drain()
        assert s.lesson.settings.points
        layer = s._scene.main.points
        s.ui_steps.step.value = 1
        d = s.lesson.display()
        assert layer.root.visible and s.ui_steps.points.visible
        np.testing.assert_allclose(layer.joints.points, d.points.points, atol=1e-6)
        assert "Point FABRIK" in s.ui_steps.points.content
        s.ui_setup.points.value = False
        s.drain()
        assert not layer.root.visible and not s.ui_steps.points.visible
