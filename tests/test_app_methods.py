"""The Jacobian methods the paper names as lesson methods (issue 17): chosen like FABRIK and CCD,
solved and stepped, each step's sentence saying what that method did, on both solver paths."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from app.lesson import Lesson, run_job
from app.readout import readout_html
from app.traceview import JACOBIAN_METHODS, METHOD_LABELS

WORDS = {
    "dls": "Damped least squares: every joint moves at once by J^T (J J^T + λ² I)^-1 r",
    "pseudo-inverse": "Pseudo-inverse (Newton-Raphson): every joint moves at once by J^+ r",
    "jacobian-transpose": "Jacobian transpose: every joint moves at once along J^T r",
}


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


def _run(lesson: Lesson, job, compiled: bool) -> None:
    assert lesson.accept(job, run_job(lesson.chain, job, compiled=compiled))


@pytest.mark.parametrize("compiled", (False, True))
@pytest.mark.parametrize("method", JACOBIAN_METHODS)
def test_a_jacobian_method_is_a_lesson_method(puma, method, compiled):
    """The method runs from the panel's choice; every step row is one iteration, and its
    sentence names the method's step; DLS says the damping its step used, the first the
    library's first damping (50 mm); the readout names the method."""
    lesson = Lesson(puma)
    _run(lesson, lesson.rerun(), compiled)
    change = lesson.change("method", method)
    assert change.accepted
    _run(lesson, change.job, compiled)
    res = lesson.solved[method].result
    assert res.iterations > 0
    view = lesson.views[method]
    steps = np.flatnonzero(view.stage == "step")
    assert len(steps) == res.iterations
    for k in steps[:5]:
        text = view.describe(int(k))
        assert WORDS[method] in text and "Jacobian step" in text
    if method == "dls":
        from dqfabrik.kernel.tables import REFINE_DAMPING

        assert f"λ = {REFINE_DAMPING * 1e3:.3g} mm" in view.describe(int(steps[0]))
    assert METHOD_LABELS[method] in readout_html(lesson.solved, puma, True)
    # The same target as a plain library call: the lesson shows the library's answer.
    lib = dqfabrik.solve(
        puma, lesson.target, lesson.settings.options(), q0=lesson.start_q(), compiled=compiled
    )
    assert lib.iterations == res.iterations and lib.converged == res.converged


def test_paper_and_beyond_is_for_fabrik_and_ccd(puma):
    """Beyond the paper changes FABRIK and CCD only: the side-by-side comparison is refused
    for a Jacobian method with a reason, and choosing one turns it off."""
    lesson = Lesson(puma)
    assert lesson.change("paper_vs_beyond", True).accepted
    assert lesson.change("method", "dls").accepted
    assert not lesson.settings.paper_vs_beyond and lesson.settings.methods() == ("dls",)
    refused = lesson.change("paper_vs_beyond", True)
    assert not refused.accepted and "FABRIK and CCD only" in refused.message
    assert lesson.change("method", "ccd").accepted
    assert lesson.change("paper_vs_beyond", True).accepted
    assert lesson.settings.methods() == ("ccd+paper", "ccd+beyond")
