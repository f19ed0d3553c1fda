"""The smaller items of issue 15 (item 10): the compile status line, "Step by" in compare mode,
step 0 after "Use as start pose", the paper's passes named by their joint groups, and planar
arms seen from above."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from app.lesson import ARM_LABEL, Lesson, Solved, run_job
from app.readout import compile_line
from app.robot import load_robot, spec_from_arg
from app.session import lesson_camera
from app.traceview import pass_groups


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


def _run(lesson: Lesson, job) -> None:
    assert lesson.accept(job, run_job(lesson.chain, job, compiled=False))


def _ready(chain) -> Lesson:
    lesson = Lesson(chain)
    _run(lesson, lesson.rerun())
    return lesson


def test_compile_status_line(puma):
    """While the compiled solver is not ready, the line says so with the compile's elapsed
    time and the last solve's measured time on the plain path; nothing once solves compile."""
    lesson = _ready(puma)
    plain = lesson.solved
    ms = plain["fabrik"].ms
    line = compile_line({"state": "compiling", "elapsed": 41.6}, plain)
    assert "compiling" in line and "(42 s in)" in line
    assert (f"{ms:.0f} ms" if ms >= 10 else f"{ms:.2g} ms") in line and "plain Python" in line
    assert "switched off" in compile_line({"state": "disabled"}, plain)
    assert "not available (ImportError: x)" in compile_line(
        {"state": "failed", "error": "ImportError: x"}, plain
    )
    job = lesson.rerun()
    fast = run_job(puma, job, compiled=True)
    assert compile_line({"state": "ready"}, fast) == ""
    assert compile_line({"state": "compiling"}, {}) == ""
    assert isinstance(next(iter(fast.values())), Solved)


def test_step_by_in_compare_mode_says_what_it_does(puma):
    """Compare steps by iteration whatever "Step by" says, and the step text says so."""
    lesson = _ready(puma)
    _run(lesson, lesson.change("compare", True).job)
    _run(lesson, lesson.change("granularity", "joint").job)
    lesson.set_step(1)
    text = lesson.display().text
    assert text.startswith("**Iteration 1/")
    assert "stepping by joint turn applies when one method is shown" in text
    _run(lesson, lesson.change("granularity", "iteration").job)
    assert "applies when one method" not in lesson.display().text


def test_step_0_after_use_as_start_pose(puma):
    lesson = _ready(puma)
    lesson.teach(puma.clip(puma.default_q() + 0.2))
    _run(lesson, lesson.use_as_start())
    lesson.set_step(0)
    text = lesson.display().text
    assert "Use as start pose" in text and ARM_LABEL not in text
    _run(lesson, lesson.set_target(lesson.presets["far"]))
    lesson.set_step(0)
    assert ARM_LABEL in lesson.display().text  # a new target: the arm's pose before it


@pytest.mark.parametrize("granularity", ["stage", "joint"])
def test_the_papers_passes_name_their_joint_groups(puma, granularity):
    """PUMA in the paper's method: each iteration runs one forward and backward pass per group
    of parallel position joints; each pass's sentence names its pass and joints, and the
    joint-level rows of a pass turn only that group's joints."""
    lesson = _ready(puma)
    if granularity != "stage":
        _run(lesson, lesson.change("granularity", granularity).job)
    groups = pass_groups(puma, lesson.settings.options())
    assert groups == ((0,), (1, 2))  # joint 1 about z; joints 2 and 3 about y
    view = lesson.views["fabrik"]
    it1 = np.flatnonzero((view.iteration == 1) & np.isin(view.stage, ["forward", "backward"]))
    texts = {}
    for k in it1:
        p = int(view.pass_index[k])
        names = ", ".join(puma.joint_names[j] for j in groups[p])
        text = view.describe(int(k))
        assert f"Pass {p + 1} of 2" in text and f"this pass turns {names}." in text
        texts.setdefault((str(view.stage[k]), p), text)
        if view.joint is not None and view.joint[k] >= 0:
            assert int(view.joint[k]) in groups[p]
    assert {key[1] for key in texts} == {0, 1}
    assert texts[("forward", 0)] != texts[("forward", 1)]


def test_beyond_the_paper_has_one_pass(puma):
    """With the folded passes every joint is in the one pass: no pass sentence."""
    lesson = _ready(puma)
    _run(lesson, lesson.change("beyond", True).job)
    assert pass_groups(puma, lesson.settings.options()) == (tuple(range(6)),)
    view = lesson.views["fabrik"]
    k = int(np.flatnonzero(view.stage == "forward-pose")[0])
    assert "Pass " not in view.describe(k)


def test_planar_arms_open_top_down(puma):
    for name, top in (("scara", True), ("planar3", True), ("puma560", False)):
        robot = load_robot(spec_from_arg(name))
        lesson = Lesson(robot.chain)
        cam = lesson_camera(robot, lesson, np.array([1.0, 0.0, 0.0]), 16 / 9)
        view = cam.position - cam.look_at
        straight_down = bool(np.allclose(view[:2], 0.0, atol=1e-9) and view[2] > 0)
        assert straight_down is top, name
        if top:
            np.testing.assert_allclose(cam.up, [0.0, 1.0, 0.0])
