"""The closed-form solutions in the lesson (issue 17): drawn as faint arms, and the panel says
which one each iterative method ended at, how far it started from it, or why there is none.

The solutions are checked by yourdfpy's forward kinematics (no code shared with dqfabrik), and
every number of the paragraph is recomputed here from the answers on screen.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import dqfabrik
from app import gui as panel
from app.lesson import Lesson, run_job
from tests.helpers import ReferenceFK, live_session


def _solved(name: str, preset: str, **changes) -> Lesson:
    chain = dqfabrik.robots.load(name)
    lesson = Lesson(chain)
    for key, value in {"closed": True, **changes}.items():
        assert lesson.change(key, value).accepted
    job = lesson.set_target(lesson.presets[preset])
    assert lesson.accept(job, run_job(chain, job))
    return lesson


def _wrapped_max(a: np.ndarray, b: np.ndarray) -> float:
    d = (np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi
    return float(np.degrees(np.abs(d).max()))


@pytest.mark.parametrize("preset", ["near", "mid"])
def test_puma_solutions_reach_the_target_and_the_panel_names_the_one_reached(preset):
    lesson = _solved("puma560", preset, beyond=True, compare=True)
    d = lesson.display()
    closed = d.closed
    assert closed is not None and len(closed.q) >= 1
    fk = ReferenceFK(lesson.chain, dqfabrik.robots.path("puma560"))
    for q in closed.q:
        np.testing.assert_allclose(fk.tip(q), lesson.target, atol=1e-9)
        assert np.all(q >= lesson.chain.lower - 1e-12) and np.all(q <= lesson.chain.upper + 1e-12)
    total = int(re.search(r"(\d+) solutions? of this pose", d.closed_text).group(1))
    assert total >= len(closed.q) and total == closed.total
    for key, s in lesson.solved.items():
        label = {"fabrik": "FABRIK", "ccd": "CCD"}[key]
        gaps = [_wrapped_max(s.result.q, q) for q in closed.q]
        i = int(np.argmin(gaps))
        if s.result.converged and gaps[i] <= 0.5:
            assert f"{label} converged to solution {i + 1}," in d.closed_text
        start = _wrapped_max(closed.q[i], s.q0)
        assert f"solution {i + 1}" in d.closed_text
        assert f"{start:.1f}° (the largest joint's turn) from its start" in d.closed_text
        near = int(np.argmin([_wrapped_max(s.q0, q) for q in closed.q]))
        if near != i:
            assert f"the nearest to the start is solution {near + 1}" in d.closed_text


def test_an_arm_without_a_closed_form_says_why():
    d = _solved("ur5", "mid").display()
    assert d.closed is not None and len(d.closed.q) == 0
    assert d.closed_text == (
        "**Closed form:** This arm has no closed form here: its last three axes do not meet in "
        "one point: no spherical wrist."
    )
    d = _solved("iiwa7", "mid").display()
    assert "7 (a redundant arm has infinitely many solutions)" in d.closed_text


def test_a_position_target_has_no_closed_form_pose():
    d = _solved("puma560", "mid", orientation=False).display()
    assert "switch orientation on" in d.closed_text and len(d.closed.q) == 0


def test_limits_off_shows_every_solution():
    lesson = _solved("puma560", "mid", limits=False)
    d = lesson.display()
    assert len(d.closed.q) == d.closed.total and "the limits off" in d.closed_text


def test_session_draws_the_faint_arms_and_their_numbers():
    with live_session("puma560") as s:
        s.ui_setup.closed.value = True
        s.drain()
        d = s.lesson.display()
        layer = s._scene.closed
        k = len(d.closed.q)
        assert k >= 1 and layer.root.visible
        assert all(h.batched_positions.shape == (k, 3) for h in layer.links)
        shown = sorted(int(n) for lb in layer.labels if lb.visible for n in lb.text.split(", "))
        assert shown == list(range(1, k + 1))
        assert s.ui_steps.closed.visible and panel.CLOSED_ID in s.ui_steps.closed.content
        s.ui_setup.closed.value = False
        s.drain()
        assert not layer.root.visible and not s.ui_steps.closed.visible


def test_the_wrist_flip_pairs_share_an_elbow_label():
    """Solutions that differ only in the wrist put their elbows in one place: one label."""
    lesson = _solved("puma560", "mid", limits=False)
    closed = lesson.display().closed
    rounded = {tuple(np.round(e, 4)) for e in closed.elbows}
    assert len(rounded) <= math.ceil(len(closed.q) / 2) + 1
