"""Issue 17's lesson in headless chromium, clicked as a person would: point FABRIK stepped beside
DQ FABRIK with its per-joint table read from the page, three methods compared, and the PUMA's
closed-form solutions drawn.

Screenshots go to $DQFABRIK_SHOTS when it is set (see tests/test_browser.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dqfabrik.points import joint_mismatch
from tests.test_browser import (  # noqa: F401 - the fixtures are used by name
    PAGE_TIMEOUT_S,
    Tab,
    _until,
    browser,
    fresh_tab,
    served,
)

pytestmark = pytest.mark.browser


def _tick(tab: Tab, handle, name: str) -> None:
    box = tab.page.locator(f"input[id='{handle._impl.uuid}']")
    box.scroll_into_view_if_needed()
    box.click()
    _until(lambda: box.is_checked(), 10, f"{name} ticked")


def _solved(tab: Tab, cond, what: str) -> None:
    s = tab.session
    _until(lambda: cond() and s.wait_idle(0.05) and s.lesson.views, 60, what)


def _rows(tab: Tab, selector: str) -> list[list[str]]:
    lines = tab.page.locator(f"{selector} tr").all_inner_texts()
    return [line.split("\t") for line in lines[1:]]  # the header first


def test_point_fabrik_stepped_beside_dq_fabrik(browser, served):  # noqa: F811
    """Tick Point FABRIK beside, go to step 1 with the slider's keys: the page says point
    FABRIK's iteration and reads, per joint, the link's turn, its axis against the joint's and
    the limit, each the value of dqfabrik.points.joint_mismatch for the points on screen."""
    with fresh_tab(browser, served) as tab:
        page, s = tab.page, tab.session
        _tick(tab, s.ui_setup.points, "Point FABRIK beside")
        _solved(tab, lambda: s.lesson.settings.points and "fabrik" in s.lesson.solved
                and s.lesson.solved["fabrik"].points is not None, "the point chain")  # fmt: skip
        panel = page.locator("#dqf-points")
        panel.wait_for(timeout=PAGE_TIMEOUT_S * 1000)
        thumb = page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]")
        thumb.press("Home")
        thumb.press("ArrowRight")
        _until(lambda: s.lesson.step == 1 and "after iteration 1/" in panel.inner_text(), 20,
               "step 1 on the page")  # fmt: skip
        solved = s.lesson.solved["fabrik"]
        points = solved.points.trace[1]
        m = joint_mismatch(s.lesson.chain, solved.q0, points)
        rows = _rows(tab, "#dqf-points")
        assert [r[0] for r in rows] == list(s.lesson.chain.joint_names)
        for j, row in enumerate(rows):
            assert row[1] == f"{math.degrees(m.turn[j]):.1f}"
            asked = math.isfinite(m.axis_angle[j]) and m.turn[j] >= math.radians(0.05)
            assert row[2] == (f"{math.degrees(m.axis_angle[j]):.1f}" if asked else "–")
            assert row[3] == f"{math.degrees(m.over_limit[j]):.1f}"
        assert rows[0][2] == "90.0"  # the PUMA's joint 1 asked to tip its link off its axis
        drawn = page.evaluate(
            "() => window.__viserSceneTree.getState()['/main/points']?.visibility ?? null"
        )
        assert drawn is not False
        np.testing.assert_allclose(s._scene.main.points.joints.points, points, atol=1e-6)
        panel.scroll_into_view_if_needed()
        tab.shot("point_fabrik_beside_dq_fabrik_step_1")
        thumb.press("ArrowRight")
        thumb.press("ArrowRight")
        _until(lambda: s.lesson.step == 3, 20, "step 3")
        tab.shot("point_fabrik_beside_dq_fabrik_step_3")


def test_three_methods_compared(browser, served):  # noqa: F811
    """Tick Compare methods, choose DLS as the third arm: the readout has FABRIK, CCD and DLS
    columns, each with its iterations, and the step text names all three."""
    with fresh_tab(browser, served) as tab:
        page, s = tab.page, tab.session
        _tick(tab, s.ui_setup.compare, "Compare methods")
        _solved(tab, lambda: len(s.lesson.solved) == 2, "two arms")
        page.locator(f"[id='{s.ui_setup.compare_third._impl.uuid}']").click()
        page.get_by_role("option", name="DLS").click()
        _solved(tab, lambda: tuple(s.lesson.solved) == ("fabrik", "ccd", "dls"), "three arms")
        its = [str(s.lesson.solved[m].result.iterations) for m in ("fabrik", "ccd", "dls")]
        _until(lambda: tab.readout().get("iterations") == its, 20, "three columns")
        assert tab.readout()[""] == ["FABRIK", "CCD", "DLS"]
        thumb = page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]")
        thumb.press("Home")
        thumb.press("ArrowRight")
        _until(lambda: "(all 3 from the same start pose)" in tab.step_text(), 20, "step 1")
        assert all(s._scene.other.visible for _ in (0,)) and s._scene.third.visible
        tab.shot("three_methods_compared")


def test_closed_form_solutions_on_the_puma(browser, served):  # noqa: F811
    """Tick Closed-form solutions on the PUMA: the page says how many solutions the pose has,
    which one FABRIK ended at, and the faint arms are drawn."""
    with fresh_tab(browser, served) as tab:
        page, s = tab.page, tab.session
        assert s.robot.spec.label == "puma560"
        _tick(tab, s.ui_setup.closed, "Closed-form solutions")
        _solved(tab, lambda: s.lesson.closed is not None, "the closed form")
        text = page.locator("#dqf-closed")
        text.wait_for(timeout=PAGE_TIMEOUT_S * 1000)
        k = len(s.lesson.closed.q)
        assert k >= 1 and s._scene.closed.root.visible
        shown = text.inner_text()
        assert f"{s.lesson.closed.total} solutions of this pose" in shown
        assert "FABRIK" in shown and "from its start" in shown
        text.scroll_into_view_if_needed()
        tab.shot("puma_closed_form_solutions")


def test_pictures_for_slides_from_the_page(browser, served, tmp_path):  # noqa: F811
    """The Lessons folder's picture buttons download the 3D view as this tab draws it
    (1280x720 PNG) and the error plot (PNG), and say what they sent."""
    import imageio.v3 as iio

    with fresh_tab(browser, served) as tab:
        page, s = tab.page, tab.session
        page.get_by_text("Lessons (the paper's situations)").click()
        for label, size in (("Picture of the 3D view (PNG)", (720, 1280)),
                            ("Picture of the error plot (PNG)", None)):  # fmt: skip
            button = page.get_by_role("button", name=label)
            button.scroll_into_view_if_needed()
            with page.expect_download(timeout=PAGE_TIMEOUT_S * 1000) as info:
                button.click()
            path = tmp_path / info.value.suggested_filename
            info.value.save_as(path)
            pixels = np.asarray(iio.imread(path.read_bytes(), extension=".png"))
            if size is not None:
                assert pixels.shape[:2] == size
                assert f"step-{s.lesson.step}" in path.name
            assert pixels[..., :3].std() > 10, label  # a picture, not a blank
            sent = "Sent " + path.name
            _until(lambda sent=sent: sent in s.ui_lessons.note.content, 20, "the note")
        tab.shot("pictures_sent")
