"""A lesson on a URDF of the lecturer's own, exported (issue 16, "share by file, safely"):
without ``--meshes`` the page holds no mesh data (each mesh link is drawn as its mesh's
bounding box) and still plays; with it, the meshes are in the page and the summary line says
how much they add; no path of the lecturer's machine is in either, from the command line or
the page's buttons.

The arm is made in a temporary folder: a package:// mesh (a binary STL whose 80-byte header
names its folder) and a relative one (an ASCII STL whose ``solid`` line is its own path), as
mesh exporters write them. Screenshots go to $DQFABRIK_SHOTS when it is set."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import trimesh
import viser

from app import export
from app.robot import load_robot, load_urdf_with_meshes, shipped_specs, spec_from_arg
from app.session import Session
from tests.helpers import ROOT, three_joints
from tests.test_browser import (  # noqa: F401 - the fixture is used by name
    SHOTS_ENV,
    browser,
)
from tests.test_export import play_offline, recorded_messages, recording_bytes

ARM = (
    """<?xml version="1.0"?>
<robot name="lecturer_arm">
  <material name="blue"><color rgba="0.3 0.45 0.8 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <link name="base"><visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.07"
    length="0.1"/></geometry><material name="grey"/></visual></link>
  <link name="upper"><visual><geometry><mesh filename="package://lab_arm/meshes/upper.stl"/>
    </geometry><material name="blue"/></visual></link>
  <link name="fore"><visual><geometry><mesh filename="meshes/fore.stl"/></geometry>
    <material name="blue"/></visual></link>
  <link name="hand"><visual><origin xyz="0.04 0 0"/><geometry><box size="0.08 0.05 0.05"/>
    </geometry><material name="grey"/></visual></link>
"""
    + three_joints("hand")
    + """</robot>
"""
)
MESH_LINKS = ("upper", "fore")


def _capsule(length: float, axis: int) -> trimesh.Trimesh:
    """A capsule of ``length`` from the link's origin along ``axis`` (about 2,000 vertices)."""
    mesh = trimesh.creation.capsule(height=length, radius=0.045, count=[48, 48])
    lo, hi = mesh.bounds
    mesh.apply_translation([0.0, 0.0, -lo[2] - 0.045])  # from the origin (a ball around it)
    if axis == 0:
        mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    return mesh


@pytest.fixture(scope="module")
def arm(tmp_path_factory) -> SimpleNamespace:
    """The lecturer's folder (.../home/lab_arm/urdf/arm.urdf, meshes below it), the spec, a
    lesson on it built in Python, and its recordings without and with the meshes."""
    folder = tmp_path_factory.mktemp("lecturer") / "home" / "lab_arm" / "urdf"
    (folder / "meshes").mkdir(parents=True)
    upper, fore = folder / "meshes" / "upper.stl", folder / "meshes" / "fore.stl"
    binary = bytearray(_capsule(0.4, 2).export(file_type="stl"))
    binary[:80] = str(folder).encode()[:80].ljust(80, b" ")  # the exporter's header
    upper.write_bytes(bytes(binary))
    text = _capsule(0.3, 0).export(file_type="stl_ascii")
    fore.write_text(text.replace("solid", f"solid {fore}", 1))  # its own path as its name
    urdf = folder / "arm.urdf"
    urdf.write_text(ARM)
    spec = spec_from_arg(str(urdf))
    chain = load_robot(spec).chain
    target = chain.fk(chain.default_q() + np.array([0.7, 0.6, -0.5]))
    lesson = export.make_lesson(spec, target, title="The lab's arm", compare=True)
    play = {"step_seconds": 0.4, "steps": "iterations"}
    return SimpleNamespace(
        folder=folder,
        urdf=urdf,
        meshes=(upper, fore),
        spec=spec,
        lesson=lesson,
        without=export.record(lesson, robot=spec, **play),
        with_=export.record(lesson, robot=spec, meshes=True, **play),
    )


@pytest.fixture(scope="module")
def page(arm):
    """A page's session showing the lecturer's arm (beside the shipped robots), with the
    lesson open; ``sent`` collects what it sends the tab to download."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = Session(server, shipped_specs(), arm.spec, threaded=False)
    sent: dict[str, bytes] = {}

    def send(name, data, save_immediately=False):
        sent[name] = data

    assert session.wait_ready()
    session.open_lesson(arm.lesson)
    session.drain()
    yield SimpleNamespace(session=session, sent=sent, event=_event(send))
    session.close()
    server.stop()


def _event(send) -> SimpleNamespace:
    return SimpleNamespace(client=SimpleNamespace(send_file_download=send))


def _local_texts(arm: SimpleNamespace) -> list[str]:
    """What names the lecturer's machine: folders, the URDF's and the meshes' paths and names,
    the header the STL exporter wrote, the home and temporary folders, the checkout."""
    texts = [str(arm.folder), str(arm.urdf), str(arm.folder.parent), str(ROOT)]
    texts += [str(Path.home()) + "/", str(Path(os.environ.get("TMPDIR", "/tmp"))) + "/"]
    texts += [str(arm.folder)[:80].strip()]  # the binary STL's header
    for mesh in arm.meshes:
        texts += [str(mesh), mesh.name, "meshes/" + mesh.name, "package://"]
    return texts


def _vertex_bytes(arm: SimpleNamespace) -> dict[str, bytes]:
    """Per mesh link, the first 16 vertices of its mesh as the page would carry them
    (float32, in the link's frame)."""
    urdf = load_urdf_with_meshes(arm.spec)
    out = {}
    for link in MESH_LINKS:
        mesh = urdf.scene.geometry[f"{link}_mesh_0"]
        out[link] = np.asarray(mesh.vertices[:16], dtype=np.float32).tobytes()
    return out


def _mesh_nodes(page: str) -> dict[str, int]:
    """The mesh links' visual nodes in a page's recording, and the bytes of geometry their
    messages carry (a GLB; the copies in the comparisons too)."""
    out: dict[str, int] = {}
    for message in recorded_messages(page):
        name = message.get("name", "") if isinstance(message, dict) else ""
        glb = message.get("props", {}).get("glb_data") if name else None
        if isinstance(glb, bytes) and any(name.endswith(f"/{n}_mesh_0") for n in MESH_LINKS):
            out[name] = len(glb)
    return out


def test_without_meshes_the_page_holds_their_bounding_boxes_only(arm):
    """By default each mesh link is a box: no vertex of a mesh is in the page, each mesh
    link's node carries a box's few bytes, and the summary says so and how to include them."""
    rec = arm.without
    assert rec.mesh_links == MESH_LINKS and not rec.meshes and rec.mesh_bytes == 0
    raw = recording_bytes(rec.html)
    for link, vertices in _vertex_bytes(arm).items():
        assert vertices not in raw, link
    nodes = _mesh_nodes(rec.html)  # the arm, and its copies for the comparisons
    assert {name.rsplit("/", 1)[1] for name in nodes} == {f"{n}_mesh_0" for n in MESH_LINKS}
    assert all(0 < size < 3_000 for size in nodes.values()), nodes  # 8 vertices, 12 faces
    said = "meshes left out, 2 links drawn as their meshes' bounding boxes (--meshes embeds them)"
    assert said in rec.summary()
    assert rec.steps >= 2 and rec.size < arm.with_.size


def test_with_meshes_the_page_holds_them_and_says_what_they_add(arm):
    """``meshes=True``: the meshes' vertices are in the page, and the summary's bytes are the
    page's size less that of the same lesson without them."""
    rec = arm.with_
    assert rec.meshes and rec.mesh_links == MESH_LINKS
    raw = recording_bytes(rec.html)
    for link, vertices in _vertex_bytes(arm).items():
        assert vertices in raw, link
    nodes = _mesh_nodes(rec.html)
    assert nodes and all(size > 20_000 for size in nodes.values()), nodes
    assert rec.size_without_meshes == arm.without.size
    assert rec.mesh_bytes == rec.size - arm.without.size > 10_000
    line = rec.summary()
    assert f"the meshes of 2 links embedded, {rec.mesh_bytes / 1e6:.2f} MB of the file " in line
    assert f"({rec.mesh_bytes:,} bytes more than without them)" in line


@pytest.mark.parametrize("meshes", [False, True], ids=["boxes", "meshes"])
def test_no_path_of_the_lecturers_machine_is_in_the_page(arm, meshes):
    """Neither the page nor the recording inside it (decompressed: messages, GLBs, their
    JSON) names the URDF, the meshes, their folders, the STL's header or the home folder."""
    rec = arm.with_ if meshes else arm.without
    raw = recording_bytes(rec.html)
    for text in _local_texts(arm):
        assert text not in rec.html, text
        assert text.encode() not in raw, text


def test_the_command_line_exports_a_lesson_saved_on_the_page(arm, page, tmp_path, capsys):
    """A lesson saved from a page showing the URDF exports with ``--robot URDF``, with and
    without ``--meshes``: the files differ by the bytes the summary line says; without
    ``--robot``, or with another URDF, the command says what to give."""
    page.session._on_save_lesson(page.event)
    ((name, data),) = [(n, d) for n, d in page.sent.items() if n.endswith(".json")]
    assert name == "dqfabrik-lesson-arm.json" and json.loads(data)["robot"] == "arm"
    saved = tmp_path / name
    saved.write_bytes(data)
    out = {}
    for flag in ([], ["--meshes"]):
        path = tmp_path / f"lesson{len(flag)}.html"
        args = [str(saved), "-o", str(path), "--robot", str(arm.urdf), "--steps", "iterations"]
        plot = [] if flag else ["--plot", str(tmp_path / "plot.svg")]  # the plot of it, too
        assert export.main(args + flag + plot) == 0
        out[bool(flag)] = (path, capsys.readouterr().out)
    (boxes, said), (meshes, said_meshes) = out[False], out[True]
    assert "meshes left out, 2 links" in said and "--meshes embeds them" in said
    assert "the error plot" in said and "<svg" in (tmp_path / "plot.svg").read_text()
    added = int(
        re.search(r"\(([\d,]+) bytes more than without them\)", said_meshes)[1].replace(",", "")
    )
    assert added == meshes.stat().st_size - boxes.stat().st_size
    assert f"{meshes.stat().st_size / 1e6:.2f} MB" in said_meshes
    with pytest.raises(SystemExit):
        export.main([str(saved), "-o", str(tmp_path / "x.html")])
    assert "--robot PATH" in capsys.readouterr().err
    other = arm.folder / "other.urdf"
    other.write_text(ARM)
    with pytest.raises(SystemExit):
        export.main([str(saved), "-o", str(tmp_path / "x.html"), "--robot", str(other)])
    assert "'arm'" in capsys.readouterr().err and not (tmp_path / "x.html").exists()


def test_the_page_exports_with_or_without_meshes_and_says_which(arm, page):
    """*Export this lesson (HTML)* leaves the meshes out and *Export with meshes (HTML)* (shown
    for a robot with mesh files) embeds them; the panel's note says which, with the sizes."""
    s, sent = page.session, page.sent
    assert s.ui_lessons.export_meshes.visible
    for meshes in (False, True):
        sent.clear()
        s._on_export_lesson(page.event, meshes=meshes)
        ((name, data),) = sent.items()
        assert name == "dqfabrik-lesson-arm.html"
        note = s.ui_lessons.note.content
        if meshes:
            assert "the meshes of 2 links embedded" in note and " bytes more than without" in note
            assert _vertex_bytes(arm)["upper"] in recording_bytes(data.decode())
        else:
            assert "meshes left out, 2 links" in note
            assert "('Export with meshes (HTML)' embeds them)" in note
            assert _vertex_bytes(arm)["upper"] not in recording_bytes(data.decode())
        assert f"{len(data) / 1e6:.2f} MB" in note
        for text in _local_texts(arm):
            assert text.encode() not in recording_bytes(data.decode()), text
    sent.clear()
    s._on_plot_picture(page.event)  # the error plot of a lesson on the URDF, too
    ((name, png),) = sent.items()
    assert name == "dqfabrik-arm-error-plot.png" and png[:8] == b"\x89PNG\r\n\x1a\n"
    s.ui_setup.robot.value = "ur5"
    s.drain()
    assert not s.ui_lessons.export_meshes.visible  # a shipped robot has no mesh files
    s.ui_setup.robot.value = arm.spec.label
    s.drain()


def test_a_lesson_saved_on_the_page_opens_there_again(arm, page):
    """The page's *Open a lesson file* takes a lesson saved on the URDF it shows."""
    s = page.session
    page.sent.clear()
    s._on_save_lesson(page.event)
    (data,) = page.sent.values()
    s.ui_setup.robot.value = "ur5"
    s.drain()
    s._on_upload_lesson(
        SimpleNamespace(target=SimpleNamespace(value=SimpleNamespace(content=data)))
    )
    s.drain()
    assert s.robot.spec == arm.spec
    assert np.allclose(s.lesson.target, json.loads(data)["target"])


@pytest.mark.browser
def test_mesh_lessons_play_from_disk_with_the_network_blocked(arm, browser, tmp_path):  # noqa: F811
    """Both pages, opened from file:// with every request outside the file refused, draw and
    play (two screenshots seconds apart differ) and ask for nothing outside the file."""
    for label, rec in (("boxes", arm.without), ("meshes", arm.with_)):
        path = tmp_path / f"{label}.html"
        path.write_text(rec.html, encoding="utf-8")
        first, second, outside = play_offline(browser, path)
        assert first != second, f"{label}: the playback did not move"
        assert not outside, (label, outside)
        folder = os.environ.get(SHOTS_ENV)
        if folder:
            Path(folder).mkdir(parents=True, exist_ok=True)
            (Path(folder) / f"exported_mesh_arm_{label}.png").write_bytes(second)
