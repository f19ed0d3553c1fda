"""The app in headless Debian chromium (Playwright): render, controls, drags, steps, tabs, robots.

One server and one browser per module; pages are shared where the tests allow. Without
/usr/bin/chromium or playwright these tests skip, except with ``CI=true``, where they fail.
"""

from __future__ import annotations

import contextlib
import io
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import viser

from app.__main__ import create_app
from app.gui import STEP_ID
from app.poses import pose_parts
from app.robot import spec_from_arg
from app.session import Session

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
# The README's picture: the screenshot test saves it only when asked, so that the tests leave
# the checkout clean:  DQFABRIK_SCREENSHOT=app/screenshot.png python -m pytest -k screenshot
SCREENSHOT_ENV = "DQFABRIK_SCREENSHOT"
# Where the user-flow tests save what the page showed (a drag's release, compare, a restart),
# for a person to look at: DQFABRIK_SHOTS=/tmp/shots python -m pytest tests/test_browser.py
SHOTS_ENV = "DQFABRIK_SHOTS"
PAGE_TIMEOUT_S = 90.0
"""How long a page action (a click, a text to appear) may take before the test fails: long,
because on a 2-core machine beside other work headless chromium can stall for tens of
seconds (a 30 s limit failed two tests of one of five runs at load 6). No test measures
speed; a timeout is only the bound on a hang."""
LAUNCH_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def _require_browser() -> None:
    """Skip without chromium/playwright; under CI=true, fail instead."""
    missing = None
    if not CHROMIUM.exists():
        missing = f"{CHROMIUM} not found (apt-get install chromium)"
    else:
        try:
            import playwright.sync_api  # noqa: F401
        except ImportError:
            missing = "playwright is not installed (pip install playwright)"
    if missing:
        if os.environ.get("CI") == "true":
            pytest.fail(f"browser tests must run in CI: {missing}")
        pytest.skip(missing)


@dataclass
class Tab:
    page: object
    session: Session
    client_id: int

    def drag(self, wxyz: np.ndarray, position: np.ndarray, moves: int = 5) -> None:
        """A user's drag gesture of /target, through the client's own message path: a drag
        start, ``moves`` updates from the gizmo's pose to ``position``, 60 ms apart (the
        browser sends at most one per 50 ms), and a drag end. The page's gizmo moves with
        them, as under a hand (viser sends a gizmo's pose to every tab but the dragging one),
        so that a screenshot shows it where the drag left it."""
        owner = self.page.evaluate(
            "() => window.__viserSceneTree.getState()['/target'].message.owner"
        )
        start = np.array(self.page.evaluate(
            "() => window.__viserMutable.nodePoseData['/target'].position"
        ))  # fmt: skip
        path = [
            list(map(float, (1 - t) * start + t * np.asarray(position)))
            for t in np.linspace(0, 1, moves + 1)[1:]
        ]
        self.page.evaluate(
            """async ([wxyz, path, owner]) => {
                const send = window.__viserMutable.sendMessage;
                const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
                send({type: 'TransformControlsDragStartMessage', name: '/target', owner});
                const pose = window.__viserMutable.nodePoseData['/target'];
                for (const position of path) {
                    send({type: 'TransformControlsUpdateMessage', name: '/target', wxyz,
                          position, owner});
                    pose.wxyz = wxyz;
                    pose.position = position;
                    pose.poseUpdateState = 'needsUpdate';
                    await sleep(60);
                }
                send({type: 'TransformControlsDragEndMessage', name: '/target', owner});
            }""",
            [list(map(float, wxyz)), path, owner],
        )

    def drag_and_settle(self, wxyz: np.ndarray, position: np.ndarray, timeout: float = 60):
        """A gesture, then the settle a person waits for: the lesson's solve of the released
        pose drawn, nothing pending."""
        self.drag(wxyz, position)
        s = self.session
        _until(
            lambda: (
                np.allclose(s.lesson.target[:3, 3], position, atol=1e-6)
                and not s.lesson.dragging
                and s.wait_idle(0.05)
                and s.published
                and s.published[-1].kind == "lesson"
            ),
            timeout,
            "the release's solve",
        )

    def mouse_drag(self, server, distance: float = 0.15, moves: int = 12) -> None:
        """A person's drag with the mouse: press on the gizmo's arrow that shows longest on
        screen, move ``distance`` (m) along it in ``moves`` steps 60 ms apart, release; then
        wait for the release's solve to be drawn. Screen points come from the tab's camera."""
        s = self.session
        client = server.get_clients()[self.client_id]
        w, h = self.page.viewport_size["width"], self.page.viewport_size["height"]
        centre = np.array(s.gizmo.position)
        arm = 0.75 * 0.22 * s.robot.size

        def ends(axis: int) -> tuple[tuple[float, float], tuple[float, float]]:
            direction = s.lesson.target[:3, axis]
            grip = centre + arm * direction
            return (
                _project(client.camera, grip, w, h),
                _project(client.camera, grip + distance * direction, w, h),
            )

        a, b = max((ends(i) for i in range(3)), key=lambda e: np.hypot(*np.subtract(*e)))
        panel_left = w - 440  # the control panel covers the canvas's right side
        for x, y in (a, b):
            assert 0 < x < panel_left and 0 < y < h, f"the gizmo is off screen at {(x, y)}"
        before = s.published[-1].seq if s.published else 0
        self.page.mouse.move(*a)
        self.page.mouse.down()
        for t in np.linspace(0, 1, moves + 1)[1:]:
            self.page.mouse.move(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            time.sleep(0.06)
        self.page.mouse.up()
        _until(
            lambda: (
                not s.lesson.dragging
                and s.wait_idle(0.05)
                and s.published
                and s.published[-1].seq > before
                and s.published[-1].kind == "lesson"
            ),
            60,
            "the release's solve",
        )
        moved = np.linalg.norm(np.array(s.gizmo.position) - centre)
        assert moved > 0.3 * distance, f"the mouse drag moved the gizmo {moved:.3f} m"

    def step_text(self) -> str:
        """The step sentence as the page shows it."""
        return self.page.locator(f"#{STEP_ID}").inner_text()

    def readout(self) -> dict[str, list[str]]:
        """The result table as the page shows it: row name -> one cell per method."""
        table = self.page.locator("table").filter(has_text="converged")
        rows = [line.split("\t") for line in table.inner_text().splitlines()]
        return {r[0].strip(): [c.strip() for c in r[1:]] for r in rows if len(r) > 1}

    def shot(self, name: str) -> None:
        """Save what the page shows under $DQFABRIK_SHOTS (if set), for a person to look at."""
        folder = os.environ.get(SHOTS_ENV)
        if folder:
            Path(folder).mkdir(parents=True, exist_ok=True)
            time.sleep(0.5)
            self.page.screenshot(path=str(Path(folder) / f"{name}.png"), timeout=90000)

    def node_names(self) -> list[str]:
        return self.page.evaluate("() => Object.keys(window.__viserSceneTree.getState())")

    def wait_text(self, text: str, timeout: float = PAGE_TIMEOUT_S) -> None:
        self.page.get_by_text(text).first.wait_for(timeout=timeout * 1000)


def _project(camera, point: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Pixel coordinates of ``point`` (m, world) in a tab of ``width`` x ``height`` whose
    camera is ``camera`` (a pinhole with viser's vertical field of view)."""
    pos, look, up = (
        np.asarray(v, float) for v in (camera.position, camera.look_at, camera.up_direction)
    )
    fwd = (look - pos) / np.linalg.norm(look - pos)
    right = np.cross(fwd, up)
    right /= np.linalg.norm(right)
    upv = np.cross(right, fwd)
    d = np.asarray(point, float) - pos
    t = np.tan(camera.fov / 2)
    x = (d @ right) / (d @ fwd * t * width / height)
    y = (d @ upv) / (d @ fwd * t)
    return float((x + 1) / 2 * width), float((1 - y) / 2 * height)


def _last_seq(s: Session) -> int:
    return s.published[-1].seq if s.published else 0


def _rerun_drawn(s: Session, before: int, cond, what: str, timeout: float = 60) -> None:
    """Wait until ``cond()`` holds and a lesson solve newer than job ``before`` is drawn."""
    _until(
        lambda: (
            cond()
            and s.wait_idle(0.05)
            and _last_seq(s) > before
            and s.published[-1].kind == "lesson"
        ),
        timeout,
        what,
    )


def _click_preset(tab: Tab, key: str, label: str) -> None:
    """Click a preset button, as a person would, and wait for its solve to be drawn."""
    s = tab.session
    before = s.published[-1].seq if s.published else 0
    tab.page.get_by_role("button", name=label, exact=True).click()
    _until(
        lambda: (
            np.allclose(s.lesson.target, s.lesson.presets[key])
            and s.wait_idle(0.05)
            and s.published[-1].seq > before
            and s.published[-1].kind == "lesson"
        ),
        60,
        f"the {label} preset's solve",
    )


def _camera_settled(server, tab: Tab, timeout: float = 20.0) -> None:
    """Wait until the tab's camera has stopped moving (it glides to a new framing)."""
    camera = server.get_clients()[tab.client_id].camera
    last, still = None, 0
    end = time.monotonic() + timeout
    while time.monotonic() < end and still < 5:
        now = np.array(camera.position)
        still = still + 1 if last is not None and np.allclose(now, last, atol=1e-6) else 0
        last = now
        time.sleep(0.1)


def _until(cond, timeout: float = 30.0, what: str | Callable[[], str] = "condition") -> None:
    """Wait for ``cond``; ``timeout`` (s) is what it takes on a quiet machine, and the wait
    allows three times that (a bound on a hang, never a measure of speed: see
    :data:`PAGE_TIMEOUT_S`). ``what`` names it in the failure (a callable: said then)."""
    end = time.monotonic() + 3.0 * timeout
    while time.monotonic() < end:
        if cond():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what() if callable(what) else what}")


@pytest.fixture(scope="module")
def served():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    sessions = create_app(server, spec_from_arg(None))
    yield server, sessions
    server.stop()


@pytest.fixture(scope="module")
def browser():
    _require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=LAUNCH_ARGS)
        yield b
        b.close()


@contextlib.contextmanager
def fresh_tab(browser, served, size=(1280, 720)):
    """A tab of its own for one test (a new session on the robot the app starts with),
    closed after it."""
    tab = _open(browser, served, size=size)
    try:
        yield tab
    finally:
        tab.page.close()


def _open(browser, served, dpr: float = 0.5, size=(1400, 900)) -> Tab:
    server, sessions = served
    before = set(sessions)
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    page.set_default_timeout(PAGE_TIMEOUT_S * 1000)
    page.goto(f"http://127.0.0.1:{server.get_port()}/?fixedDpr={dpr}")
    page.get_by_text("Connected", exact=True).wait_for(timeout=PAGE_TIMEOUT_S * 1000)
    _until(lambda: set(sessions) - before, 30, "the session")
    cid = next(iter(set(sessions) - before))
    session = sessions[cid]
    assert session.wait_ready(60)
    _until(
        lambda: "/target" in page.evaluate("() => Object.keys(window.__viserSceneTree.getState())")
    )
    # The "software WebGL rendering" notice would cover part of the canvas.
    page.add_style_tag(content=".mantine-Notifications-root { display: none !important; }")
    return Tab(page, session, cid)


@pytest.fixture(scope="module")
def tab(browser, served) -> Tab:
    t = _open(browser, served)
    yield t
    t.page.close()


def _uplot_lengths(tab: Tab) -> list[int] | None:
    uuid = tab.session.ui_result.plot._impl.uuid
    return tab.page.evaluate(
        """(uuid) => { const u = (window.__viserTestpoints.uplots || {})[uuid];
                       return u ? u.chart.data.map(a => a.length) : null; }""",
        uuid,
    )


def test_page_connects_and_robot_renders(tab: Tab):
    """The page connects, the scene holds robot, ghosts, gizmo and grid, the canvas is drawn."""
    from PIL import Image

    names = tab.node_names()
    for node in ("/robot/visual/link_1", "/target", "/grid", "/base_frame", "/ghosts", "/step"):
        assert any(n.startswith(node) for n in names), node
    png = tab.page.locator("canvas").first.screenshot(timeout=PAGE_TIMEOUT_S * 1000)
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(float)
    assert img.std() > 5.0, "the canvas is blank"
    assert len(np.unique(img.reshape(-1, 3) // 16, axis=0)) > 20


def test_gui_shows_methods_and_iteration_controls(tab: Tab):
    """The panel offers FABRIK and CCD, the step slider, prev/play/next and the error plot."""
    page, s = tab.page, tab.session
    page.locator(f"[id='{s.ui_setup.method._impl.uuid}']").click()
    assert page.get_by_role("option", name="CCD").is_visible()
    assert page.get_by_role("option", name="FABRIK").is_visible()
    page.keyboard.press("Escape")
    assert page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]").count() == 1
    for name in ("Prev", "Play", "Next", "Snap to end effector", "Near base", "Far"):
        assert page.get_by_role("button", name=name).count() >= 1, name
    assert page.get_by_text("Compare methods").count() == 1
    assert page.get_by_text("Beyond the paper", exact=True).count() == 1
    assert page.get_by_text("Drag the gizmo").count() == 1  # what to do, on first load
    assert page.get_by_text("backward reaching").count() >= 1  # the colour key
    assert _uplot_lengths(tab) is not None


def test_drag_leaves_a_convergence_to_step_through(served, tab: Tab):
    """A mouse drag of the gizmo, released and settled: the page shows the release's trace
    (not step 0 of a re-solve), the readout's iterations, and a plot to the last iteration;
    the arm followed while dragging."""
    s = tab.session
    before = len(s.published)
    tab.mouse_drag(served[0], distance=0.15)
    kinds = [p.kind for p in s.published[before:]]
    assert "follow" in kinds and kinds[-1] == "lesson"
    res = s.lesson.solved["fabrik"].result
    assert res.iterations > 0
    n = res.iterations
    _until(lambda: f"iteration {n}" in tab.step_text(), 30, "the step text of the last step")
    assert "Step 0, start" not in tab.step_text()
    _until(lambda: tab.readout().get("iterations") == [str(n)], 30, "the readout")
    _until(lambda: (_uplot_lengths(tab) or [0])[0] == n + 1, 30, "the plot to iteration n")
    tab.shot("after_drag")
    # The user steps back to the start: the trace is still there.
    tab.page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]").press("Home")
    _until(lambda: "Step 0, start" in tab.step_text(), 30, "step 0")
    tab.page.get_by_role("button", name="Next").click()
    _until(lambda: "Forward reaching" in tab.step_text(), 30, "step 1")
    tab.shot("after_drag_step1")


def test_unreachable_target_says_why(tab: Tab):
    """A drag beyond the reach ends with a reason in the panel."""
    s = tab.session
    wxyz, pos = pose_parts(s.lesson.presets["unreachable"])
    tab.drag_and_settle(wxyz, pos)
    tab.wait_text("Out of reach")
    assert tab.readout().get("converged") == ["no"]
    _until(lambda: s._scene.reach.visible, 10, "the reach sphere")
    wxyz, pos = pose_parts(s.lesson.presets["far"])
    tab.drag_and_settle(wxyz, pos)


def test_bad_tolerance_is_refused_in_the_panel(tab: Tab):
    """Typing a negative tolerance shows a message under the field; the old value stays."""
    s = tab.session
    box = tab.page.locator(f"[id='{s.ui_solver.tol_mm._impl.uuid}']")
    box.fill("-5")
    box.press("Enter")
    tab.wait_text("must lie between")
    assert s.lesson.settings.tol == pytest.approx(1e-3)
    _until(lambda: box.input_value() in ("1", "1.0", "1.00"), 10, "the kept value shown")


def test_compare_in_the_page(served, tab: Tab):
    """Compare switched on in the page, then a mouse drag: both columns in the readout with
    their iterations, the step text stepping both methods, both curves in the plot."""
    s = tab.session
    _click_preset(tab, "mid", "Mid")
    before = _last_seq(s)
    tab.page.locator(f"input[id='{s.ui_setup.compare._impl.uuid}']").click()
    _rerun_drawn(s, before, lambda: s.lesson.settings.compare, "compare on", 30)
    _camera_settled(served[0], tab)  # compare frames both arms
    tab.mouse_drag(served[0], distance=0.2)
    its = {m: s.lesson.solved[m].result.iterations for m in ("fabrik", "ccd")}
    assert min(its.values()) > 0
    _until(
        lambda: tab.readout().get("iterations") == [str(its["fabrik"]), str(its["ccd"])],
        30,
        "both readouts",
    )
    _until(lambda: "FABRIK" in tab.step_text() and "CCD" in tab.step_text(), 30, "both steps")
    n = max(its.values()) + 1
    _until(lambda: (_uplot_lengths(tab) or [0])[0] == n, 30, "both curves")
    short = min(its, key=its.get)
    if its[short] < n - 1:  # the method that finished first: its curve ends on the page
        label = "FABRIK" if short == "fabrik" else "CCD"
        k = [x["label"] for x in s.ui_result.plot.series].index(f"{label} position (mm)")
        ends = tab.page.evaluate(
            """([uuid, k, n]) => { const c = window.__viserTestpoints.uplots[uuid].chart;
                const col = Array.from(c.data[k]);
                return [Number.isFinite(col[n]), col.slice(n + 1).every(Number.isNaN),
                        Number.isNaN(c.valToPos(NaN, 'y')),
                        c.valToPos(col[n], 'y') <= c.valToPos(0.001, 'y')]; }""",
            [s.ui_result.plot._impl.uuid, k, its[short]],
        )
        assert ends == [True, True, True, True], ends  # no sample after it, none drawn
    tab.shot("compare")
    before = _last_seq(s)
    tab.page.locator(f"input[id='{s.ui_setup.compare._impl.uuid}']").click()
    _rerun_drawn(s, before, lambda: not s.lesson.settings.compare, "compare off", 30)


def test_restarts_are_in_the_trace_and_the_plot(tab: Tab):
    """A target that makes FABRIK restart (the near preset from the initial pose): the steps
    reach every attempt, the plot marks the restart, the step text names it."""
    s = tab.session
    assert s.change("start", "initial")
    _click_preset(tab, "near", "Near base")  # a preset, as a person would
    res = s.lesson.solved["fabrik"].result
    assert res.attempts > 1
    view = s.lesson.views["fabrik"]
    k = int(np.flatnonzero(view.stage == "restart")[0])
    # Typed into the step's box, as a person would (each keystroke moves the slider).
    slider = tab.page.locator(f"[id='{s.ui_steps.step._impl.uuid}']")
    box = slider.locator("xpath=..").locator("input.mantine-NumberInput-input")  # beside it
    last = str(s.lesson.last_step())  # the page's slider has this solve's steps (else it clamps)
    thumb = slider.locator("[role=slider]")
    _until(lambda: thumb.get_attribute("aria-valuemax") == last, 30, "the slider's new end")
    box.fill("")
    box.press_sequentially(str(k), delay=120)
    _until(
        lambda: s.lesson.step == k,
        30,
        lambda: (
            f"step {k} typed (server at {s.lesson.step}, the box says {box.input_value()}, "
            f"the slider at {thumb.get_attribute('aria-valuenow')} of "
            f"{thumb.get_attribute('aria-valuemax')})"
        ),
    )
    _until(lambda: "Restart (attempt 2)" in tab.step_text(), 30, "the restart's sentence")
    assert "FABRIK restart" in [x["label"] for x in s.ui_result.plot.series]
    _until(lambda: (_uplot_lengths(tab) or [0])[0] == res.iterations + 1, 30, "the plot")
    tab.shot("restart")
    assert s.change("start", "arm")
    _until(lambda: s.wait_idle(0.05), 30, "idle")


def test_step_joint_by_joint(tab: Tab):
    """Step by joint turn (chosen in the page): Next walks one joint's turn at a time, the
    sentence names the joint and its turn, the points it aimed are drawn."""
    page, s = tab.page, tab.session
    page.locator(f"[id='{s.ui_steps.granularity._impl.uuid}']").click()
    before = _last_seq(s)
    page.get_by_role("option", name="joint turn").click()
    _rerun_drawn(s, before, lambda: s.lesson.settings.granularity == "joint", "re-run", 60)
    view = s.lesson.views["fabrik"]
    assert view.joint is not None
    page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]").press("Home")
    _until(lambda: s.lesson.step == 0, 10, "step 0")
    seen = set()
    for i in range(1, 9):
        page.get_by_role("button", name="Next").click()
        _until(lambda i=i: s.lesson.step == i, 10, f"step {i}")
        k = s.lesson.rows()["fabrik"]
        _until(lambda i=i: f"Step {i}/" in tab.step_text(), 10, "the step text")
        if view.joint[k] >= 0:
            j = int(view.joint[k])
            assert s.robot.chain.joint_names[j] in tab.step_text()
            assert "turned" in tab.step_text() and s._scene.main.step.aim_points.visible
            seen.add(j)
    assert seen, "no joint turn among the first steps"
    tab.shot("joint_step")
    page.locator(f"[id='{s.ui_steps.granularity._impl.uuid}']").click()
    before = _last_seq(s)
    page.get_by_role("option", name="stage").click()
    _rerun_drawn(s, before, lambda: s.lesson.settings.granularity == "stage", "back", 60)


def test_open_a_builtin_lesson(tab: Tab):
    """A lecturer opens a built-in situation from the panel: the robot switches, the note and
    both methods' readouts show."""
    page, s = tab.page, tab.session
    page.get_by_text("Lessons (the paper's situations)").click()
    page.locator(f"[id='{s.ui_lessons.choice._impl.uuid}']").click()
    title = "Near the base, where FABRIK is slow (Table 1)"
    page.get_by_role("option", name=title).click()
    page.get_by_role("button", name="Open this situation").click()
    _until(
        lambda: s.robot.spec.label == "scara" and s.wait_idle(0.05) and len(s.lesson.solved) == 2,
        60,
        "the situation",
    )
    tab.wait_text("The paper saw FABRIK need more iterations near the base")
    its = [str(s.lesson.iterations(m)) for m in ("fabrik", "ccd")]
    _until(lambda: tab.readout().get("iterations") == its, 30, "both readouts")
    tab.shot("builtin_lesson")
    page.locator(f"[id='{s.ui_setup.robot._impl.uuid}']").click()
    page.get_by_role("option", name="puma560").click()
    _until(lambda: s.robot.spec.label == "puma560" and s.wait_idle(0.1), 60, "back to puma")
    s.change("start", "arm")
    s.change("compare", False)
    _until(lambda: s.wait_idle(0.1), 30, "idle")


def test_slider_changes_which_ghost_is_shown(tab: Tab):
    """The step slider and the prev/next buttons change the step, its text and the ghosts."""
    page, s = tab.page, tab.session
    view = s.lesson.views["fabrik"]
    assert len(view) > 3
    ghosts = s._scene.main.ghosts
    n_end = len(ghosts.links[0].batched_positions)
    thumb = page.locator(f"[id='{s.ui_steps.step._impl.uuid}'] [role=slider]")
    thumb.press("Home")
    _until(lambda: s.lesson.step == 0, 10, "step 0")
    tab.wait_text("Step 0, start")
    assert len(ghosts.links[0].batched_positions) == 1  # only the start's copy
    page.get_by_role("button", name="Next").click()
    _until(lambda: s.lesson.step == 1, 10, "step 1")
    tab.wait_text("Forward reaching")
    # The detached base: drawn in the same redraw as the text, which may reach the page
    # first (viser's atomic batches are a soft constraint), so it is waited for too.
    _until(lambda: s._scene.main.step.gap.visible, 10, "the detached base drawn")
    assert len(ghosts.links[0].batched_positions) <= n_end
    page.get_by_role("button", name="Prev").click()
    _until(lambda: s.lesson.step == 0, 10, "back to step 0")
    thumb.press("End")
    _until(lambda: s.lesson.step == len(view) - 1, 10, "the last step")
    assert ghosts.links[0].visible


def test_two_tabs_do_not_interfere(browser, served, tab: Tab):
    """A drag in one tab solves there only; the other tab's target and results stay put."""
    other = _open(browser, served)
    try:
        assert other.session is not tab.session
        seen = len(other.session.published)
        pose_other = np.array(other.session.gizmo.position)
        s = tab.session
        wxyz, pos = pose_parts(s.lesson.presets["near"])
        tab.drag_and_settle(wxyz, pos)
        assert other.session.wait_idle(30)  # whatever the other tab was given is done
        assert len(other.session.published) == seen
        np.testing.assert_allclose(other.session.gizmo.position, pose_other)
        shown = other.page.evaluate("() => window.__viserMutable.nodePoseData['/target'].position")
        np.testing.assert_allclose(shown, pose_other, atol=1e-6)
    finally:
        other.page.close()


def test_screenshot_of_the_app(browser, served, tmp_path):
    """A screenshot of puma560, FABRIK and CCD side by side from one start pose, stepped to an
    early iteration with its ghosts (the README's picture when $DQFABRIK_SCREENSHOT names
    where to save it)."""
    t = _open(browser, served, dpr=1.0, size=(1600, 1250))
    try:
        s = t.session
        before = _last_seq(s)
        t.page.locator(f"input[id='{s.ui_setup.compare._impl.uuid}']").click()
        _rerun_drawn(s, before, lambda: s.lesson.settings.compare, "compare on", 60)
        _camera_settled(served[0], t)
        assert min(s.lesson.iterations(m) for m in ("fabrik", "ccd")) > 2
        s.ui_steps.step.value = 2
        _until(lambda: "Iteration 2/" in t.step_text(), 30, "iteration 2")
        _until(lambda: (_uplot_lengths(t) or [0])[0] == len(s.ui_result.plot.data[0]), 30)
        t.page.get_by_text("Drag the gizmo").scroll_into_view_if_needed()
        t.page.screenshot(timeout=90000)  # the first frames still fade the lighting in
        time.sleep(1.0)
        shot = Path(os.environ.get(SCREENSHOT_ENV) or tmp_path / "screenshot.png")
        t.page.screenshot(path=str(shot), timeout=90000)
        assert shot.stat().st_size > 50_000
    finally:
        t.page.close()


def test_experiment_of_1000_scara_targets(browser, served):
    """On the SCARA, a person opens the experiment folder, types N (a bad one is refused),
    runs 1,000 Table 1 targets and reads Table 1 beside the paper's figures on the page; the
    targets' cloud is in the scene and the histogram plotted; the slowest FABRIK target loads
    into the lesson."""
    from app.experiment import colours, pick
    from app.experiment_panel import CLOUD_NAME

    t = _open(browser, served, dpr=1.0, size=(1500, 1100))
    try:
        page, s = t.page, t.session
        page.locator(f"[id='{s.ui_setup.robot._impl.uuid}']").click()
        page.get_by_role("option", name="scara", exact=True).click()
        _until(lambda: s.robot.spec.label == "scara" and s.wait_ready(1), 60, "the SCARA")
        p = s.experiment
        page.get_by_text("Experiment (Table 1)", exact=True).click()
        box = page.locator(f"[id='{p.n._impl.uuid}']")
        box.fill("5")
        box.press("Enter")
        t.wait_text("must lie between 10 and 50,000")
        assert p._n == 1000
        _until(lambda: box.input_value() == "1000", 10, "the kept value shown")
        page.get_by_role("button", name="Run experiment").click()
        t.wait_text("Done: 1,000 targets", timeout=120)
        assert not p.n_message.visible  # the refusal note goes once a run starts
        exp = p.experiment
        assert exp.kind == "rings" and len(exp) == 1000
        table = page.locator("#dqf-experiment-table table")
        rows = [r.split("\t") for r in table.inner_text().splitlines()]
        cells = {r[0].strip(): [c.strip() for c in r[1:]] for r in rows if len(r) > 1}
        for m, label in (("fabrik", "FABRIK"), ("ccd", "CCD")):
            summary = exp.summary()[m]
            assert cells[label][0] == f"{summary['mean_iterations']:.2f}"
            assert cells[label][2] == f"{100 * summary['success_rate']:.1f}%"
        assert cells["FABRIK"][4] == "6.95" and cells["CCD"][4] == "11.66"
        _until(lambda: CLOUD_NAME in t.node_names(), 30, "the targets' cloud in the page")
        uuid = p.histogram._impl.uuid
        lengths = page.evaluate(
            """(uuid) => { const u = (window.__viserTestpoints.uplots || {})[uuid];
                           return u ? u.chart.data.map(a => a.length) : null; }""",
            uuid,
        )
        assert lengths and lengths[0] == len(p.histogram.data[0]) > 2
        before = s.published[-1].seq
        page.get_by_role("button", name="Slowest FABRIK target").click()
        i = pick(exp, "slowest-fabrik")
        _until(
            lambda: (
                np.allclose(s.lesson.target[:3, 3], exp.positions[i])
                and s.wait_idle(0.05)
                and s.published[-1].seq > before
            ),
            60,
            "the slowest target's solve",
        )
        t.wait_text(f"Target #{i} at")
        page.locator("#dqf-experiment-table").scroll_into_view_if_needed()
        t.shot("experiment")
        # Colour by which method needed fewer iterations, chosen in the page.
        page.locator(f"[id='{p.colour_by._impl.uuid}']").click()
        page.get_by_role("option", name="which needed fewer").click()
        t.wait_text("CCD needed fewer")
        np.testing.assert_array_equal(p.cloud.colors, colours(exp, "fewer", "fabrik"))
        t.shot("experiment_fewer")
    finally:
        t.page.close()


def test_switch_robot(tab: Tab):
    """Choosing iiwa7 in the dropdown replaces the robot in the page and solves for it."""
    page, s = tab.page, tab.session
    page.locator(f"[id='{s.ui_setup.robot._impl.uuid}']").click()
    page.get_by_role("option", name="iiwa7").click()
    _until(lambda: s.robot is not None and s.robot.spec.label == "iiwa7", 60, "the switch")
    _until(lambda: s.wait_idle(0.1) and s.lesson.views["fabrik"].q.shape[1] == 7, 60)
    tab.wait_text("7 joints")
    _until(lambda: any(n.endswith("/link_7") for n in tab.node_names()), 30, "iiwa7's nodes")


def test_missing_chromium_skips_locally_and_fails_in_ci(monkeypatch):
    """Without chromium the suite skips on a user's machine but fails when CI=true."""
    import tests.test_browser as mod

    monkeypatch.setattr(mod, "CHROMIUM", Path("/nonexistent/chromium"))
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception):
        mod._require_browser()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="must run in CI"):
        mod._require_browser()
