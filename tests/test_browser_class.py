"""A class on one server (issue 18, first part): a cap on tabs turns the next tab away with a
page that says so, never a silent hang; a freed place serves the next reload; the lecturer's
status line counts the tabs."""

from __future__ import annotations

import pytest
import viser

from app.__main__ import create_app, status_line
from app.robot import spec_from_arg
from tests.test_browser import (  # noqa: F401 - the fixture is used by name
    PAGE_TIMEOUT_S,
    _until,
    browser,
)

pytestmark = pytest.mark.browser


def test_a_tab_beyond_the_cap_is_told_the_class_is_full(browser):  # noqa: F811
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        sessions = create_app(server, spec_from_arg(None), max_tabs=1)
        url = f"http://127.0.0.1:{server.get_port()}/?fixedDpr=0.5"
        first = browser.new_page(viewport={"width": 1024, "height": 640})
        first.set_default_timeout(PAGE_TIMEOUT_S * 1000)
        first.goto(url)
        first.get_by_text("Connected", exact=True).wait_for()
        _until(lambda: len(sessions) == 1, 30, "the first tab's session")
        second = browser.new_page(viewport={"width": 1024, "height": 640})
        second.set_default_timeout(PAGE_TIMEOUT_S * 1000)
        second.goto(url)
        second.get_by_text("This class server is full.").wait_for()
        assert "serves 1 browser tabs at once" in second.inner_text("body")
        assert len(sessions) == 1
        first.close()  # a place frees up: the next reload gets a lesson
        _until(lambda: len(sessions) == 0, 30, "the first tab's session closed")
        second.reload()
        second.get_by_text("Connected", exact=True).wait_for()
        _until(lambda: len(sessions) == 1, 30, "the reloaded tab's session")
        second.get_by_text("Robot and method").wait_for()
        second.close()
    finally:
        server.stop()


def test_the_status_line_counts_tabs():
    line = status_line(3, 40)
    assert line.startswith("dqfabrik app: 3 of 40 tabs open, load ")
