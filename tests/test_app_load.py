"""``python -m app.load`` (issue 18): tabs that speak viser's protocol through the websocket
drag a real server's gizmos, and the figures come back for every tab. A smoke test: two tabs,
a few moves; no timing is asserted (the figures are the benchmark's, in the README)."""

from __future__ import annotations

import math

from app.load import run_class


def test_two_tabs_drag_and_each_sees_its_move_and_its_release():
    r = run_class("ur5", tabs=2, moves=4)
    assert r["tabs"] == 2 and len(r["last_move_shown_s"]) == 2
    for shown, drawn in zip(r["last_move_shown_s"], r["release_drawn_s"]):
        assert math.isfinite(shown) and shown >= 0  # the arm redrawn after the last update
        assert math.isfinite(drawn) and drawn >= 0  # the lesson's step text after the release
