"""A lesson exported to one HTML page (issue 16): every built-in lesson is written, holds no path
of this machine, stays small, and plays from file:// in headless chromium with the network
blocked; the notebook view embeds the same recording; the command line writes and lists.

Screenshots go to $DQFABRIK_SHOTS when it is set (see tests/test_browser.py)."""

from __future__ import annotations

import html
import os
import time
from pathlib import Path

import pytest

from app import export
from app.lessons import builtin_lessons
from tests.helpers import ROOT
from tests.test_browser import (  # noqa: F401 - the fixture is used by name
    PAGE_TIMEOUT_S,
    SHOTS_ENV,
    browser,
)

MAX_BYTES = 10_000_000


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> dict[str, Path]:
    """Every built-in lesson written as a page, one step per iteration, 0.4 s a step."""
    folder = tmp_path_factory.mktemp("exported")
    out = {}
    for i, (title, saved) in enumerate(builtin_lessons().items()):
        rec = export.record(saved, step_seconds=0.4, steps="iterations")
        assert rec.steps >= 2, title  # something to play
        path = folder / f"lesson_{i}.html"
        path.write_text(rec.html, encoding="utf-8")
        out[title] = path
    return out


def test_every_builtin_lesson_exports_small_and_without_local_paths(exported):
    """Each page is under 10 MB, embeds a recording and viser's client, and names no folder
    of this machine (the checkout, the home folder, the temporary folder), in the page or in
    the recording it holds."""
    local = {str(ROOT), str(Path.home()), str(Path(os.environ.get("TMPDIR", "/tmp")))}
    for title, path in exported.items():
        page = path.read_text(encoding="utf-8")
        assert path.stat().st_size < MAX_BYTES, title
        assert "window.__VISER_EMBED_DATA__=" in page, title
        inner = recording_bytes(page)
        for folder in local:
            assert folder + "/" not in page, (title, folder)
            assert (folder + "/").encode() not in inner, (title, folder)


def recording_bytes(page: str) -> bytes:
    """The recording a page holds, decompressed: its messages (msgpack), then its binary
    buffers (the page carries it compressed, in base64, where no text can be searched)."""
    import base64
    import io

    import zstandard

    data = base64.b64decode(page.split("window.__VISER_EMBED_DATA__=")[1].split('"')[1])
    return zstandard.ZstdDecompressor().stream_reader(io.BytesIO(data[8:])).read()


def recorded_messages(page: str) -> list[dict]:
    """The scene messages of a page's recording, in order."""
    import msgspec

    raw = recording_bytes(page)
    payload = msgspec.msgpack.decode(raw[8 : 8 + int.from_bytes(raw[:8], "little")])
    return [item[1] if isinstance(item, list) else item for item in payload["messages"]]


@pytest.mark.browser
def test_exported_lessons_play_from_disk_with_the_network_blocked(exported, browser):  # noqa: F811
    """Opened from file:// with every request outside the file refused: a canvas renders,
    the playback moves (two screenshots seconds apart differ), and no request left the file."""
    for i, (title, path) in enumerate(exported.items()):
        first, second, outside = play_offline(browser, path)
        assert first != second, f"{title}: the playback did not move"
        assert not outside, (title, outside)
        folder = os.environ.get(SHOTS_ENV)
        if folder and i in (0, len(exported) - 1):
            Path(folder).mkdir(parents=True, exist_ok=True)
            (Path(folder) / f"exported_{i}.png").write_bytes(second)


def play_offline(browser, path: Path) -> tuple[bytes, bytes, list[str]]:  # noqa: F811
    """Open the page ``path`` from file:// with every request outside the file refused; two
    screenshots 2 s apart once the canvas is there, and the refused requests."""
    context = browser.new_context(viewport={"width": 1024, "height": 640})
    context.set_default_timeout(PAGE_TIMEOUT_S * 1000)
    outside: list[str] = []

    def route(r):
        url = r.request.url
        if url.startswith(("file://", "data:", "blob:")):
            r.continue_()
        else:
            outside.append(url)
            r.abort()

    context.route("**/*", route)
    try:
        page = context.new_page()
        page.goto(path.as_uri())
        page.wait_for_selector("canvas")
        time.sleep(1.5)
        first = page.screenshot()
        time.sleep(2.0)
        return first, page.screenshot(), outside
    finally:
        context.close()


def test_the_notebook_view_embeds_the_same_recording():
    """``show`` gives a notebook cell an iframe whose page is the recording ``record`` makes
    of the same lesson with the same settings."""
    saved = builtin_lessons()["Fig. 6: circle, points 30 deg apart"]
    view = export.show(saved, step_seconds=0.3)
    cell = view._repr_html_()
    assert cell.startswith("<iframe srcdoc=")
    inner = html.unescape(cell.split('srcdoc="', 1)[1].split('" width=', 1)[0])
    assert inner == view.recording.html
    again = export.record(saved, step_seconds=0.3)
    embed = "window.__VISER_EMBED_DATA__="
    assert inner.split(embed)[1].split('"')[1] == again.html.split(embed)[1].split('"')[1]


def test_the_command_line_lists_writes_and_refuses(tmp_path, capsys):
    """``python -m app export --list`` names the built-in lessons; a title writes a page and
    says its size; an unknown lesson exits with a message."""
    assert export.main(["--list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert listed == list(builtin_lessons())
    out = tmp_path / "fig.html"
    assert export.main([listed[0], "-o", str(out), "--steps", "iterations"]) == 0
    said = capsys.readouterr().out
    assert out.stat().st_size > 0 and f"{out.stat().st_size / 1e6:.2f} MB" in said
    assert "no meshes: every link drawn is a primitive" in said  # a shipped robot
    with pytest.raises(SystemExit) as exc:
        export.main(["no such lesson"])
    assert exc.value.code == 2
    assert "neither a built-in lesson" in capsys.readouterr().err


def test_a_lesson_built_in_python_exports_and_plots(tmp_path):
    """``make_lesson`` (robot, target, start pose, settings; no server) gives a checked
    lesson that records, and whose error plot is written as PNG and SVG for slides."""
    import numpy as np

    import dqfabrik

    chain = dqfabrik.robots.load("puma560")
    target = chain.fk(chain.default_q() + np.array([0.4, -0.3, 0.5, 0.2, 0.4, -0.2]))
    saved = export.make_lesson(
        "puma560", target, title="PUMA, one target", compare=True, granularity="iteration"
    )
    assert saved["settings"]["compare"] and saved["title"] == "PUMA, one target"
    rec = export.record(saved, step_seconds=0.3)
    assert rec.steps >= 2 and rec.size < MAX_BYTES
    png = export.save_plot(saved, tmp_path / "plot.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = (export.save_plot(saved, tmp_path / "plot.svg")).read_text()
    assert "<svg" in svg and "FABRIK position (mm)" in svg and "CCD position (mm)" in svg
    with pytest.raises(ValueError, match="png or .svg"):
        export.save_plot(saved, tmp_path / "plot.jpg")
    with pytest.raises(ValueError, match="robot"):
        export.make_lesson("no-such-robot", target)


# ------------------------------------------------------------------- pictures for slides


def _png(data: bytes):
    import imageio.v3 as iio
    import numpy as np

    pixels = np.asarray(iio.imread(data, extension=".png"))
    return pixels[..., :3].astype(int)


@pytest.mark.browser
def test_a_picture_of_the_3d_view_at_a_step(tmp_path, browser, capsys):  # noqa: F811
    """``--picture`` at two steps: 1280x720 PNGs of a drawn scene (not one flat colour) that
    differ where the lesson moved, and the summary line names the step drawn."""
    title = "Fig. 4-5: one SCARA target, FABRIK vs CCD"
    saved = builtin_lessons()[title]
    first, k0 = export.save_picture(saved, tmp_path / "a.png", step=0)
    later, k1 = export.save_picture(saved, tmp_path / "b.png", step=2)
    assert (k0, k1) == (0, 2)
    a, b = _png(first.read_bytes()), _png(later.read_bytes())
    assert a.shape == (720, 1280, 3) and b.shape == a.shape
    assert a.std() > 10 and b.std() > 10  # a scene, not a blank canvas
    assert (a != b).any(axis=2).mean() > 0.001  # the arms moved between the steps
    assert export.main([title, "-o", str(tmp_path / "p.html"), "--picture",
                        str(tmp_path / "c.png"), "--at-step", "99"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "the 3D view at step " in out and (tmp_path / "c.png").exists()
    assert "step 99" not in out  # clamped to the lesson's last step
    folder = os.environ.get(SHOTS_ENV)
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        (Path(folder) / "picture_step_2.png").write_bytes(later.read_bytes())


def test_a_picture_is_refused_in_another_format(tmp_path):
    saved = next(iter(builtin_lessons().values()))
    with pytest.raises(ValueError, match=".png"):
        export.save_picture(saved, tmp_path / "view.jpg")


def _recorded_visibility(rec: export.Recording) -> dict[str, list[bool]]:
    """Every visibility a recording gives each scene node, in order (from the page's data)."""
    out: dict[str, list[bool]] = {}
    for message in recorded_messages(rec.html):
        if isinstance(message, dict) and message.get("type") == "SetSceneNodeVisibilityMessage":
            out.setdefault(message["name"], []).append(message["visible"])
    return out


def test_point_fabrik_and_the_closed_form_travel_with_the_lesson():
    """A lesson saved with point FABRIK and the closed-form solutions on plays them in its
    page; one without them keeps them hidden."""
    import numpy as np

    import dqfabrik

    chain = dqfabrik.robots.load("puma560")
    target = chain.fk(chain.default_q() + np.array([0.4, -0.3, 0.5, 0.2, 0.4, -0.2]))
    for on in (False, True):
        lesson = export.make_lesson("puma560", target, points=on, closed=on)
        seen = _recorded_visibility(export.record(lesson, step_seconds=0.1, steps="iterations"))
        assert seen["/points"][-1] is on and seen["/closed"][-1] is on
