"""Typing into the panel at a person's pace in headless chromium (one key every 0.4 s), then
reading back what is in force: the field's value in the page, the lesson's settings on the
server, the message under the field, and how many lesson solves ran (app.fields).

The server is the app's own (threaded, the real pause of app.fields.PAUSE); the tests wait on
what the page and the server show, never on time. The page's 3D view is hidden while typing:
with software WebGL on a shared 2-core machine, a key event can wait seconds behind a frame of
the 3D view (measured: keys sent 0.4 s apart reached the server 0.4-0.6 s apart with the view
hidden, over 1 s apart while it drew), which is not the pace being tested. The screenshots
show it again.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.fields import PAUSE
from tests.test_browser import Tab, _open, _until, browser, served  # noqa: F401 (fixtures)

pytestmark = pytest.mark.browser

KEY_MS = 400
"""Milliseconds between two keystrokes: a person's pace (the pause is longer)."""
assert KEY_MS / 1000 < PAUSE / 2


NO_VIEW = "canvas { display: none !important; }"


@pytest.fixture(scope="module")
def tab(browser, served) -> Tab:  # noqa: F811
    t = _open(browser, served)
    t.page.add_style_tag(content=NO_VIEW)
    yield t
    t.page.close()


def _type(tab: Tab, box, text: str) -> None:
    """Click the field, select what it shows, and type ``text`` one key every 0.4 s."""
    box.click()
    tab.page.keyboard.press("Control+A")
    box.press_sequentially(text, delay=KEY_MS)


def _lesson_jobs(tab: Tab) -> int:
    return tab.session.worker.submitted["lesson"]


def _committed(tab: Tab, name: str, before: int, what: str) -> None:
    """Wait until field ``name`` has committed once more than ``before`` and every job ran."""
    s = tab.session
    _until(lambda: s.fields.applied[name] > before and s.wait_idle(0.05), 60, what)


def _shot(tab: Tab, name: str) -> None:
    """The page with its 3D view, under $DQFABRIK_SHOTS (when set)."""
    tab.page.evaluate(
        "(css) => document.querySelectorAll('style').forEach("
        "(e) => { if (e.textContent === css) e.remove(); })",
        NO_VIEW,
    )
    tab.page.mouse.move(10, 10)  # no field's tooltip over the panel
    tab.shot(name)
    tab.page.add_style_tag(content=NO_VIEW)


def test_tolerance_typed_as_half_a_millimetre(tab: Tab):
    """``0.5`` into Tolerance (mm), then the person waits: 0.5 mm is in force, the field shows
    0.5, one commit and one lesson solve (the 0 on the way was neither applied nor refused)."""
    s = tab.session
    box = tab.page.locator(f"[id='{s.ui_solver.tol_mm._impl.uuid}']")
    jobs, commits, edits = _lesson_jobs(tab), s.fields.applied["tol_mm"], s.fields.edits["tol_mm"]
    _type(tab, box, "0.5")
    _committed(tab, "tol_mm", commits, "the pause's commit")
    assert s.lesson.settings.tol == pytest.approx(5e-4)
    assert s.fields.edits["tol_mm"] - edits == 2  # "0" and "0.5" came; "0." sent nothing new
    assert s.fields.applied["tol_mm"] == commits + 1 and _lesson_jobs(tab) == jobs + 1
    assert box.input_value() == "0.5" and not s.ui_solver.messages["tol_mm"].visible
    _until(lambda: s.published[-1].kind == "lesson" and s.wait_idle(0.05), 60, "the re-run")


def test_max_iterations_typed_beyond_the_range_is_refused(tab: Tab):
    """``100000`` into Max iterations, then Tab (leaving the field): the message says what was
    typed, why, and what is kept; the field shows 200 again, 200 is in force, no lesson solve
    ran (none of 1, 10, 100, 1000 on the way was applied)."""
    s = tab.session
    box = tab.page.locator(f"[id='{s.ui_solver.max_iter._impl.uuid}']")
    jobs, commits = _lesson_jobs(tab), s.fields.applied["max_iter"]
    _type(tab, box, "100000")
    tab.page.keyboard.press("Tab")
    message = "100000: must lie between 1 and 2000 iterations; kept 200 iterations."
    tab.wait_text(message)
    _committed(tab, "max_iter", commits, "the commit on leaving")
    _until(lambda: box.input_value() == "200", 10, "the value in force shown")
    assert s.lesson.settings.max_iter == 200 and s.ui_solver.max_iter.value == 200
    assert s.fields.applied["max_iter"] == commits + 1 and _lesson_jobs(tab) == jobs
    tab.page.get_by_text(message).scroll_into_view_if_needed()
    _shot(tab, "max_iter_refused")


def test_position_x_typed_then_enter(tab: Tab):
    """``0.3`` into the target's x, then Enter: the target and the page's gizmo are at x = 0.3,
    after one lesson solve (the target never went to x = 0 on the way)."""
    s = tab.session
    s.set_target(s.lesson.presets["mid"])
    _until(lambda: s.wait_idle(0.05), 60, "the mid target's solve")
    y, z = s.ui_target.position.value[1:]  # as the fields show them (rounded to 0.1 mm)
    box = tab.page.locator(f"[id='{s.ui_target.position._impl.uuid}']")  # the x box
    jobs, commits = _lesson_jobs(tab), s.fields.applied["target"]
    _type(tab, box, "0.3")
    box.press("Enter")
    _committed(tab, "target", commits, "the commit on Enter")
    np.testing.assert_allclose(s.lesson.target[:3, 3], (0.3, y, z), atol=1e-9)
    assert s.fields.applied["target"] == commits + 1 and _lesson_jobs(tab) == jobs + 1
    shown = lambda: tab.page.evaluate(  # noqa: E731
        "() => window.__viserMutable.nodePoseData['/target'].position"
    )
    _until(lambda: np.allclose(shown(), (0.3, y, z), atol=1e-6), 10, "the gizmo at x = 0.3")
    assert box.input_value() == "0.3"
    _shot(tab, "position_typed")


def test_targets_n_typed_as_50000(tab: Tab):
    """``50000`` into Targets (N): the field shows 50000 (never rewritten while typing) and
    50,000 is in force after the pause; then ``5`` and Enter is refused, saying it kept 50,000,
    and the field shows 50000 again."""
    s = tab.session
    p = s.experiment
    tab.page.get_by_text("Experiment (Table 1)", exact=True).click()
    box = tab.page.locator(f"[id='{p.n._impl.uuid}']")
    commits = s.fields.applied["n"]
    _type(tab, box, "50000")
    _committed(tab, "n", commits, "the pause's commit")
    assert p._n == 50000 and box.input_value() == "50000" and not p.n_message.visible
    assert s.fields.applied["n"] == commits + 1
    _type(tab, box, "5")
    box.press("Enter")
    tab.wait_text("5: must lie between 10 and 50,000 targets; kept 50,000.")
    _until(lambda: box.input_value() == "50000", 10, "the value in force shown")
    assert p._n == 50000 and s.fields.applied["n"] == commits + 2
    _shot(tab, "targets_n_refused")
    p.n.value = 1000  # as a script sets it: at once
    _until(lambda: box.input_value() == "1000", 10, "1000 shown")


# ------------------------------------------------------------------------- projector mode


def _caption_box(page) -> dict | None:
    """Projector mode's caption and step bar as the page lays them out (CSS pixels): each
    one's box, whether the page shows it whole (the element is on top at its corners), the
    caption's text, and the control panel's inside left edge (None when it is collapsed)."""
    from app.gui import CAPTION_ID, STEP_BAR

    return page.evaluate(
        """([id, bar]) => {
            const cap = document.getElementById(id);
            if (!cap) return null;
            const buttons = [...document.querySelectorAll('button')].filter(
                (b) => bar.includes(b.textContent.trim()));
            const whole = (e) => {
                const r = e.getBoundingClientRect();
                const corners = [[r.left + 6, r.top + 6], [r.right - 6, r.top + 6],
                                 [r.left + 6, r.bottom - 6], [r.right - 6, r.bottom - 6]];
                return r.width > 0 && corners.every(([x, y]) => {
                    const hit = document.elementFromPoint(x, y);
                    return hit !== null && (hit === e || e.contains(hit));
                });
            };
            const box = (e) => { const r = e.getBoundingClientRect();
                return {left: r.left, right: r.right, top: r.top, bottom: r.bottom,
                        whole: whole(e)}; };
            const step = document.getElementById('dqf-step');
            const s = step ? step.getBoundingClientRect() : null;
            return {text: cap.textContent, boxes: [cap, ...buttons].map(box),
                    buttons: buttons.length, vw: window.innerWidth, vh: window.innerHeight,
                    panel: s && s.height > 0 ? s.left : null};
        }""",
        [CAPTION_ID, list(STEP_BAR)],
    )


def _fits(box: dict | None) -> None:
    """The caption and the step bar are whole, inside the window, and clear of the panel."""
    assert box is not None, "no caption"
    assert box["buttons"] == 3, box
    for b in box["boxes"]:
        assert b["whole"], box
        assert 0 <= b["left"] and b["right"] <= box["vw"], box
        assert 0 <= b["top"] and b["bottom"] <= box["vh"], box
        if box["panel"] is not None:
            assert b["right"] <= box["panel"], box


@pytest.mark.parametrize("size", [(1280, 720), (1366, 768)])
def test_projector_mode_fits_and_steps_with_the_panel_collapsed(browser, served, size):  # noqa: F811
    """Projector mode at a projector's size, single and compare: its caption and step bar are
    whole, inside the window and clear of the control panel, and the caption says what the
    step is; with the control panel collapsed, the keys (N, Page Down, B) and the step bar step
    through the lesson."""
    from app.gui import STEP_BAR
    from app.session import _caption

    t = _open(browser, served, size=size)
    try:
        page, s = t.page, t.session
        page.locator(f"input[id='{s.ui_lesson.projector._impl.uuid}']").click()
        _until(lambda: _caption_box(page) is not None, 30, "the caption")
        _until(lambda: _caption_box(page)["text"] == _caption(s.lesson.display()), 30, "text")
        _fits(_caption_box(page))
        t.shot(f"projector_{size[0]}x{size[1]}")
        before = s.published[-1].seq
        page.locator(f"input[id='{s.ui_setup.compare._impl.uuid}']").click()
        _until(
            lambda: (
                s.lesson.settings.compare and s.wait_idle(0.05) and s.published[-1].seq > before
            ),
            60,
            "compare's solve",
        )
        _until(lambda: "CCD: iteration" in _caption_box(page)["text"], 30, "both methods")
        _until(lambda: _caption_box(page)["text"] == _caption(s.lesson.display()), 30, "text")
        _fits(_caption_box(page))
        t.shot(f"projector_{size[0]}x{size[1]}_compare")
        # Collapse the panel (a click on its header), then step without it.
        page.get_by_text("Connected", exact=True).click()
        _until(lambda: _caption_box(page)["panel"] is None, 30, "the panel collapsed")
        s.ui_steps.step.value = 0
        _until(lambda: s.lesson.step == 0 and "iteration 0" in _caption_box(page)["text"], 30, "0")
        page.evaluate("() => document.activeElement && document.activeElement.blur()")
        page.keyboard.press("n")
        _until(lambda: s.lesson.step == 1, 30, "N: the next step")
        _until(lambda: _caption_box(page)["text"] == _caption(s.lesson.display()), 30, "text")
        page.keyboard.press("PageDown")
        _until(lambda: s.lesson.step == 2, 30, "Page Down: the next step")
        page.keyboard.press("b")
        _until(lambda: s.lesson.step == 1, 30, "B: the step before")
        page.get_by_role("button", name=STEP_BAR[2]).click()
        _until(lambda: s.lesson.step == 2, 30, "the step bar's Next")
        _until(lambda: _caption_box(page)["text"] == _caption(s.lesson.display()), 30, "text")
        _fits(_caption_box(page))
        root_px = "() => getComputedStyle(document.documentElement).fontSize"
        assert page.evaluate(root_px) == "21px"  # projector's large text, panel collapsed
        page.mouse.move(5, 5)  # no tooltip over the step window
        t.shot(f"projector_{size[0]}x{size[1]}_collapsed")
        page.get_by_text("Connected", exact=True).click()  # the control panel back
        _until(lambda: _caption_box(page)["panel"] is not None, 30, "the panel expanded")
        page.locator(f"input[id='{s.ui_lesson.projector._impl.uuid}']").click()
        _until(lambda: _caption_box(page) is None, 30, "the step window gone with projector mode")
    finally:
        t.page.close()
