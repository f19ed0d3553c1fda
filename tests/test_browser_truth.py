"""Issue 15's truths in headless chromium, clicked as a person would: the PUMA far-target
failure with its explanation and the one-click way out, a saved lesson downloaded and opened
again through the page's buttons, and the 30-degree circle lesson stepped and run.

Screenshots go to $DQFABRIK_SHOTS when it is set (see tests/test_browser.py)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.test_browser import (  # noqa: F401 - the fixtures are used by name
    PAGE_TIMEOUT_S,
    Tab,
    _camera_settled,
    _click_preset,
    _open,
    _project,
    _until,
    browser,
    fresh_tab,
    served,
)

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def tab(browser, served) -> Tab:  # noqa: F811
    t = _open(browser, served, size=(1280, 720))
    yield t
    t.page.close()


def _status(tab: Tab) -> str:
    """The "why not" line as the page shows it (the paragraph that names the method)."""
    lines = tab.page.locator("p").filter(has_text="FABRIK:").all_inner_texts()
    return " ".join(t for t in lines if "ran out" in t or "reach" in t or "gave up" in t)


def test_far_target_failure_explains_and_offers_beyond(tab: Tab):
    """PUMA, the paper's method: Far, Mid, Far. The panel says the budget ran out, how the
    error behaved, and that Beyond the paper converges from the same start in N iterations
    (never that the orientation is unattainable); its button switches it on, and the readout
    then shows N iterations, converged."""
    page, s = tab.page, tab.session
    for key, label in (("far", "Far"), ("mid", "Mid"), ("far", "Far")):
        _click_preset(tab, key, label)
    assert not s.lesson.solved["fabrik"].result.converged
    n = s.lesson.display().offer["fabrik"]
    _until(lambda: f"converges in {n} iterations" in _status(tab), 30, "the reason")
    text = _status(tab)
    assert "The budget of 200 iterations ran out" in text and "attainable" not in text
    button = page.get_by_role("button", name=f"Switch on Beyond the paper (FABRIK {n} it)")
    button.wait_for(timeout=PAGE_TIMEOUT_S * 1000)
    button.scroll_into_view_if_needed()
    tab.shot("puma_far_failure_explained")
    button.click()
    _until(
        lambda: (
            s.lesson.settings.beyond
            and s.wait_idle(0.05)
            and tab.readout().get("iterations") == [str(n)]
            and tab.readout().get("converged") == ["yes"]
        ),
        60,
        "Beyond the paper's solve",
    )
    box = page.locator(f"input[id='{s.ui_setup.beyond._impl.uuid}']")
    _until(lambda: box.is_checked(), 10, "the Beyond the paper box ticked")
    _until(lambda: _status(tab) == "", 10, "no reason left")
    assert not button.is_visible()
    page.locator("table").filter(has_text="converged").scroll_into_view_if_needed()
    tab.shot("puma_far_beyond_switched_on")
    box.click()  # back to the paper's method
    _until(lambda: not s.lesson.settings.beyond and s.wait_idle(0.05), 30, "beyond off")


def test_paper_and_beyond_shown_side_by_side(browser, served):  # noqa: F811
    """A fresh tab on PUMA, the paper's method: Far, Mid, Far, then the page's "Show both side
    by side": two arms, the readout's columns FABRIK (paper) (not converged, the budget) and
    FABRIK (beyond) (converged in the iterations the reason gave), two labels in the scene,
    and the panel's Compare paper and beyond ticked; unticked, one arm again."""
    with fresh_tab(browser, served) as fresh:
        _side_by_side(fresh)


def _side_by_side(tab: Tab) -> None:
    page, s = tab.page, tab.session
    assert s.robot.spec.label == "puma560" and not s.lesson.settings.beyond
    for key, label in (("far", "Far"), ("mid", "Mid"), ("far", "Far")):
        _click_preset(tab, key, label)
    n = s.lesson.display().offer["fabrik"]
    alone = s.lesson.solved["fabrik"].result.iterations
    button = page.get_by_role("button", name="Show both side by side")
    button.wait_for(timeout=PAGE_TIMEOUT_S * 1000)
    button.scroll_into_view_if_needed()
    button.click()
    _until(
        lambda: (
            s.lesson.settings.paper_vs_beyond
            and s.wait_idle(0.05)
            and tab.readout().get("iterations") == [str(alone), str(n)]
        ),
        60,
        "both arms solved",
    )
    table = tab.readout()
    assert table[""] == ["FABRIK (paper)", "FABRIK (beyond)"]
    assert table["converged"] == ["no", "yes"]
    scene = s._scene
    assert scene.other.visible and scene.other.label.text == "FABRIK (beyond)"
    assert scene.main.label.text == "FABRIK (paper)"
    box = page.locator(f"input[id='{s.ui_setup.paper_vs_beyond._impl.uuid}']")
    _until(lambda: box.is_checked(), 10, "Compare paper and beyond ticked")
    assert not button.is_visible()
    page.locator("table").filter(has_text="converged").scroll_into_view_if_needed()
    tab.shot("puma_far_paper_and_beyond_side_by_side")
    box.click()
    _until(
        lambda: not s.lesson.settings.comparing and s.wait_idle(0.05) and not scene.other.visible,
        30,
        "one arm again",
    )


def test_saved_lesson_downloads_and_reopens_at_its_step(tab: Tab, tmp_path):
    """Save lesson (a download) at step 0 with the budget run out, open the file with the
    upload button: the same iterations, the same target, step 0."""
    page, s = tab.page, tab.session
    _click_preset(tab, "far", "Far")
    its = s.lesson.iterations("fabrik")
    thumb = page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]")
    thumb.press("Home")
    _until(lambda: s.lesson.step == 0 and "Step 0, start" in tab.step_text(), 10, "step 0")
    if not page.get_by_role("button", name="Save this lesson").is_visible():
        page.get_by_text("Lessons (the paper's situations)").click()
    with page.expect_download(
        timeout=PAGE_TIMEOUT_S * 1000
    ) as info:  # saved at once, no link to click
        page.get_by_role("button", name="Save this lesson").click()
    path = tmp_path / "lesson.json"
    info.value.save_as(path)
    # Elsewhere, then open the saved file.
    _click_preset(tab, "mid", "Mid")
    assert s.lesson.step != 0
    target = s.lesson.target.copy()
    with page.expect_file_chooser(timeout=PAGE_TIMEOUT_S * 1000) as chooser:
        page.get_by_role("button", name="Open a lesson file").click()
    chooser.value.set_files(path)
    _until(
        lambda: (
            not np.allclose(s.lesson.target, target)
            and s.wait_idle(0.05)
            and s.lesson.iterations("fabrik") == its
            and s.lesson.step == 0
        ),
        60,
        "the saved lesson reopened",
    )
    _until(lambda: "saved lesson's start pose" in tab.step_text(), 10, "step 0's text")
    _until(lambda: tab.readout().get("iterations") == [str(its)], 10, "the readout")
    tab.wait_text("Saved lesson.")  # the file's title and note, under the lesson buttons
    tab.wait_text("The target, start pose, settings and step it was saved with.")
    tab.shot("saved_lesson_reopened")


def test_circle_30_lesson_has_steps_and_its_verdict(tab: Tab):
    """The 30-degree circle lesson opens with steps to step through (the first leg), and the
    circle demo ends with the computed verdict of which method needed fewer iterations."""
    page, s = tab.page, tab.session
    choice = page.locator(f"[id='{s.ui_lessons.choice._impl.uuid}']")
    if not choice.is_visible():  # the folder opens on a click on its title
        page.get_by_text("Lessons (the paper's situations)").click()
    choice.click()
    page.get_by_role("option", name="Fig. 6: circle, points 30 deg apart").click()
    page.get_by_role("button", name="Open this situation").click()
    _until(
        lambda: s.robot.spec.label == "scara" and s.lesson.settings.compare and s.lesson.views,
        60,
        "the lesson",
    )
    last = s.lesson.last_step()
    assert last > 0
    thumb = page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]")
    thumb.press("Home")
    _until(lambda: f"Iteration 0/{last}" in tab.step_text(), 30, "step 0 of the first leg")
    page.get_by_role("button", name="Next").click()
    _until(lambda: f"Iteration 1/{last}" in tab.step_text(), 30, "step 1")
    status = s.ui_circle.status
    _until(lambda: "iterations per point on this circle" in status.content, 120, "the verdict")
    tab.shot("circle_30_lesson")
    page.locator(f"[id='{s.ui_setup.robot._impl.uuid}']").click()
    page.get_by_role("option", name="puma560").click()
    _until(lambda: s.robot.spec.label == "puma560" and s.wait_idle(0.1), 60, "back to puma")


def _open_builtin(tab: Tab, title: str, robot: str) -> None:
    page, s = tab.page, tab.session
    choice = page.locator(f"[id='{s.ui_lessons.choice._impl.uuid}']")
    if not choice.is_visible():
        page.get_by_text("Lessons (the paper's situations)").click()
    choice.click()
    page.get_by_role("option", name=title).click()
    page.get_by_role("button", name="Open this situation").click()
    _until(
        lambda: s.robot.spec.label == robot and s.lesson.views and s.wait_idle(0.05),
        60,
        title,
    )


@pytest.mark.parametrize(
    "title",
    [
        "SCARA target behind the base: limits pin both joints",
        "Fig. 4-5: one SCARA target, FABRIK vs CCD",
    ],
)
def test_scara_lessons_frame_both_arms_and_the_target(served, tab: Tab, title):  # noqa: F811
    """In the page's own camera (top-down), the target, each arm's base and joints and, in
    compare mode, CCD's arm and its target copy lie on the canvas left of the panel."""
    s = tab.session
    _open_builtin(tab, title, "scara")
    _camera_settled(served[0], tab)
    client = served[0].get_clients()[tab.client_id]
    w, h = tab.page.viewport_size["width"], tab.page.viewport_size["height"]
    np.testing.assert_allclose(client.camera.up_direction, [0.0, 1.0, 0.0], atol=1e-6)
    lesson = s.lesson
    points = [lesson.target[:3, 3]]
    for i, view in enumerate(lesson.views.values()):
        shift = s._scene.offset if i else 0.0
        k = lesson.rows()[view.method]
        points += list(view.points[k] + shift)
        if i:
            points.append(lesson.target[:3, 3] + shift)
    panel_left = w - 400
    for p in points:
        x, y = _project(client.camera, p, w, h)
        assert 0 <= x <= panel_left and 0 <= y <= h, (p, x, y)
    tab.shot("scara_" + ("behind_base" if "behind" in title else "fig45_compare"))


def test_a_drag_that_fails_is_explained(browser, served):  # noqa: F811
    """A fresh tab on PUMA (paper's method), drags of the gizmo from the mid preset as a
    person tries them: 21 cm (the lesson-level test's case; the restarts depend on the
    target's last bits, so in the page it may converge), then to the far preset's pose. On the
    first that fails, the panel explains how the error behaved and offers Beyond the paper,
    whose iterations the button then gives."""
    from app.poses import pose_parts
    from tests.test_app_reasons import DRAG

    fresh = _open(browser, served, size=(1280, 720))
    try:
        s = fresh.session
        mid = np.array(s.gizmo.position)
        far_wxyz, far_pos = pose_parts(s.lesson.presets["far"])
        drags = [(np.array(s.gizmo.wxyz), mid + 0.21 * DRAG / np.linalg.norm(DRAG))]
        drags.append((far_wxyz, far_pos))
        for wxyz, to in drags:
            _click_preset(fresh, "mid", "Mid")
            fresh.drag_and_settle(wxyz, to)
            res = s.lesson.solved["fabrik"].result
            if not res.converged and s.lesson.display().offer:
                break
        else:
            pytest.fail("no drag failed in the paper's method")
        n = s.lesson.display().offer["fabrik"]
        why = s.lesson.solved["fabrik"].diagnosis
        _until(lambda: f"converges in {n} iterations" in _status(fresh), 30, "the reason")
        text = _status(fresh)
        assert "The budget of 200 iterations ran out" in text
        assert f"error {why.pattern}" in text
        button = fresh.page.get_by_role(
            "button", name=f"Switch on Beyond the paper (FABRIK {n} it)"
        )
        button.scroll_into_view_if_needed()
        fresh.shot("puma_drag_failure_explained")
        button.click()
        _until(
            lambda: s.wait_idle(0.05) and fresh.readout().get("iterations") == [str(n)],
            60,
            "Beyond the paper's solve",
        )
        assert fresh.readout().get("converged") == ["yes"]
    finally:
        fresh.page.close()


def test_a_ccd_joint_step_says_what_its_dots_are(browser, served):  # noqa: F811
    """A fresh tab on PUMA, CCD, step by joint turn (chosen in the page), the Mid target: Next
    walks the sweep's joint turns; at joint_6, whose axis passes through the tip, the sentence
    says the dots are a point of the tip frame and where the target frame puts it, and the
    dots drawn are that row's points (issue 15 item 4: the magenta dot was called the
    target)."""
    with fresh_tab(browser, served) as fresh:
        _ccd_joint_6(fresh)


def _ccd_joint_6(tab: Tab) -> None:
    from tests.test_browser import _last_seq, _rerun_drawn

    page, s = tab.page, tab.session
    assert s.robot.spec.label == "puma560"
    _click_preset(tab, "mid", "Mid")
    page.locator(f"[id='{s.ui_setup.method._impl.uuid}']").click()
    page.get_by_role("option", name="CCD").click()
    _until(lambda: s.lesson.settings.method == "ccd" and s.wait_idle(0.05), 60, "CCD")
    page.locator(f"[id='{s.ui_steps.granularity._impl.uuid}']").click()
    before = _last_seq(s)
    page.get_by_role("option", name="joint turn").click()
    _rerun_drawn(s, before, lambda: s.lesson.settings.granularity == "joint", "re-run", 60)
    view = s.lesson.views["ccd"]
    page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]").press("Home")
    _until(lambda: s.lesson.step == 0, 10, "step 0")
    joint_6 = s.robot.chain.joint_names.index("joint_6")
    for i in range(1, 2 * s.robot.chain.dof + 1):
        page.get_by_role("button", name="Next").click()
        _until(lambda i=i: s.lesson.step == i and f"Step {i}/" in tab.step_text(), 10, "step")
        k = s.lesson.rows()["ccd"]
        if view.joint[k] == joint_6:
            break
    else:
        pytest.fail("no joint_6 turn in the first two sweeps")
    text = tab.step_text()
    assert "joint_6" in text and "the tip lies on this joint's axis" in text
    assert "the target (magenta" not in text
    aim = s._scene.main.step.aim_points
    assert aim.visible
    np.testing.assert_allclose(aim.points, view.aim[k], atol=1e-5)
    tab.shot("ccd_joint_6_step")


def test_a_jacobian_method_chosen_in_the_page(browser, served):  # noqa: F811
    """A fresh tab on PUMA: DLS chosen in the Method list solves the lesson, the readout's
    column is DLS, and Next shows a step whose sentence says what damped least squares did,
    with the damping it used."""
    with fresh_tab(browser, served) as fresh:
        page, s = fresh.page, fresh.session
        page.locator(f"[id='{s.ui_setup.method._impl.uuid}']").click()
        page.get_by_role("option", name="DLS").click()
        _until(
            lambda: (
                s.lesson.settings.method == "dls" and s.wait_idle(0.05) and "dls" in s.lesson.views
            ),
            60,
            "DLS solved",
        )
        res = s.lesson.solved["dls"].result
        _until(
            lambda: (
                fresh.readout().get("") == ["DLS"]
                and fresh.readout().get("iterations") == [str(res.iterations)]
            ),
            30,
            "the readout's DLS column",
        )
        page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]").press("Home")
        _until(lambda: s.lesson.step == 0, 10, "step 0")
        page.get_by_role("button", name="Next").click()
        _until(lambda: "Jacobian step" in fresh.step_text(), 10, "the first step")
        text = fresh.step_text()
        assert "Damped least squares: every joint moves at once" in text and "λ = 50 mm" in text
        fresh.shot("dls_first_step")


def test_the_page_exports_the_lesson_as_a_page_that_plays_from_disk(browser, served, tmp_path):  # noqa: F811
    """A fresh tab: "Export this lesson (HTML)" downloads a page at once; opened from file://
    with the network blocked it draws a canvas and plays (two screenshots differ), and no
    request leaves the file."""
    with fresh_tab(browser, served) as fresh:
        page = fresh.page
        if not page.get_by_role("button", name="Export this lesson (HTML)").is_visible():
            page.get_by_text("Lessons (the paper's situations)").click()
        with page.expect_download(timeout=90000) as info:
            page.get_by_role("button", name="Export this lesson (HTML)").click()
        path = tmp_path / "lesson.html"
        info.value.save_as(path)
    from tests.test_export import play_offline

    first, second, outside = play_offline(browser, path)
    assert first != second and not outside
