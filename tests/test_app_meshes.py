"""Meshes the app will not read or cannot read: each is skipped with one warning naming the file
and the link, and the robot still loads (no viser)."""

from __future__ import annotations

import logging
import os
import threading
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import dqfabrik
from app.robot import load_robot, load_urdf_with_meshes, spec_from_arg
from tests.helpers import three_joints

ARM = (
    """<?xml version="1.0"?>
<robot name="mesh_arm">
  <link name="base"/>
  <link name="upper"><visual><geometry><mesh filename="MESH"/></geometry></visual></link>
  <link name="fore"><visual><geometry><box size="0.05 0.05 0.3"/></geometry></visual></link>
  <link name="tool"/>
"""
    + three_joints("tool")
    + """</robot>
"""
)


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """tmp/pkg/urdf (the URDF's folder) with good and bad meshes, tmp/secret outside it."""
    urdf_dir = tmp_path / "pkg" / "urdf"
    urdf_dir.mkdir(parents=True)
    (tmp_path / "pkg" / "meshes").mkdir()
    (tmp_path / "secret").mkdir()
    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    box.export(tmp_path / "secret" / "secret.stl")
    box.export(tmp_path / "pkg" / "meshes" / "ok.stl")
    box.export(urdf_dir / "ok.stl")
    (urdf_dir / "empty.dae").write_bytes(b"")
    (urdf_dir / "broken.dae").write_text('<?xml version="1.0"?><COLLADA><library_geometries')
    (urdf_dir / "part.step").write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nEND-ISO-10303-21;\n")
    (urdf_dir / "text.stl").write_text("root:x:0:0:root:/root:/bin/bash\n" * 20)
    (urdf_dir / "text.obj").write_text("root:x:0:0:root:/root:/bin/bash\n" * 20)
    (urdf_dir / "noise.glb").write_bytes(np.random.default_rng(0).bytes(3000))
    (urdf_dir / "folder.stl").mkdir()
    (urdf_dir / "out.stl").symlink_to(tmp_path / "secret" / "secret.stl")
    os.mkfifo(urdf_dir / "fifo.stl")
    return tmp_path


def arm(tree: Path, mesh: str) -> Path:
    path = tree / "pkg" / "urdf" / "arm.urdf"
    path.write_text(ARM.replace("MESH", mesh))
    return path


def ghost_names(robot) -> list[str]:
    return [robot.chain.link_names[i] for i in robot.ghost_links]


# mesh reference -> words of the one warning (besides the URDF path and link 'upper')
REFUSED = {
    "empty.dae": "empty.dae skipped",
    "broken.dae": "broken.dae skipped",
    "part.step": "part.step skipped",
    "text.stl": "no triangles",
    "text.obj": "no triangles",
    "noise.glb": "noise.glb skipped",
    "folder.stl": "not a regular file",
    "fifo.stl": "not a regular file",
    "missing.stl": "does not exist",
    "../../secret/secret.stl": "outside",
    "file://TREE/secret/secret.stl": "outside",
    "TREE/secret/secret.stl": "outside",
    "/etc/passwd": "outside",
    "out.stl": "outside",
    "package://secret/secret.stl": "package 'secret' is not known",
    "package://pkg/../../secret/secret.stl": "outside",
}


@pytest.mark.parametrize("mesh", list(REFUSED), ids=list(REFUSED))
def test_unreadable_or_outside_mesh_is_skipped_with_a_warning(tree: Path, mesh: str, caplog):
    """The robot loads without that mesh; one warning names the URDF, the link and the mesh."""
    mesh = mesh.replace("TREE", str(tree))
    path = arm(tree, mesh)
    with caplog.at_level(logging.WARNING, logger="app.robot"):
        robot = load_robot(spec_from_arg(str(path)))
        urdf = load_urdf_with_meshes(robot.spec)
    assert robot.chain.joint_names == ("j1", "j2", "j3")
    assert ghost_names(robot) == ["fore"]
    assert not any(geom.endswith("secret.stl") for geom in urdf.scene.geometry)
    lines = [r.getMessage() for r in caplog.records if r.name == "app.robot"]
    assert len(lines) == 1, lines  # once, though the URDF was loaded twice
    assert str(path) in lines[0] and "link 'upper'" in lines[0]
    assert REFUSED[mesh.replace(str(tree), "TREE")] in lines[0], lines[0]


@pytest.mark.parametrize("mesh", ["ok.stl", "package://pkg/meshes/ok.stl", "../meshes/ok.stl"])
def test_meshes_inside_the_allowed_folders_are_read(tree: Path, mesh: str, caplog):
    """Inside the URDF's folder, or inside the named package folder, meshes are drawn."""
    spec = spec_from_arg(str(arm(tree, mesh)), packages=[("pkg", tree / "pkg")])
    with caplog.at_level(logging.WARNING, logger="app.robot"):
        assert ghost_names(load_robot(spec)) == ["upper", "fore"]
    assert not [r for r in caplog.records if r.name == "app.robot"]


def test_named_package_cannot_be_left_with_dotdot(tree: Path, caplog):
    """package://pkg/../secret/... is refused even when pkg is a named package folder."""
    path = arm(tree, "package://pkg/../secret/secret.stl")
    with caplog.at_level(logging.WARNING, logger="app.robot"):
        robot = load_robot(spec_from_arg(str(path), packages=[("pkg", tree / "pkg")]))
    assert ghost_names(robot) == ["fore"]
    assert "outside" in caplog.records[-1].getMessage()


def test_ros_package_path_names_packages(tree: Path, monkeypatch):
    """A folder on ROS_PACKAGE_PATH holding a folder pkg makes package://pkg/... readable."""
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"/nonexistent{os.pathsep}{tree}")
    spec = spec_from_arg(str(arm(tree, "package://pkg/meshes/ok.stl")))
    assert ghost_names(load_robot(spec)) == ["upper", "fore"]


def test_symlink_inside_the_folder_is_read(tree: Path):
    """A symlink whose target stays inside the URDF's folder is fine."""
    (tree / "pkg" / "urdf" / "alias.stl").symlink_to(tree / "pkg" / "urdf" / "ok.stl")
    assert ghost_names(load_robot(spec_from_arg(str(arm(tree, "alias.stl"))))) == ["upper", "fore"]


TWO_ROOTS = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"/><link name="a"><visual><geometry><box size="0.1 0.1 0.1"/></geometry>
  </visual></link><link name="b"/>
  <link name="base2"/><link name="x"><visual><geometry><box size="0.1 0.1 0.1"/></geometry>
  </visual></link><link name="y"/>
  <joint name="a1" type="continuous"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
  <joint name="a2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/></joint>
  <joint name="x1" type="continuous"><parent link="base2"/><child link="x"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
  <joint name="x2" type="continuous"><parent link="x"/><child link="y"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/></joint>
</robot>
"""


@pytest.mark.parametrize(("base", "joints"), [("base", ("a1", "a2")), ("base2", ("x1", "x2"))])
def test_two_roots_show_the_tree_of_the_base_link(tmp_path: Path, base: str, joints):
    """With --base-link, a URDF with two roots loads; the drawn URDF is that base's tree."""
    path = tmp_path / "two.urdf"
    path.write_text(TWO_ROOTS)
    with pytest.raises(dqfabrik.DQFabrikError, match="root"):
        load_robot(spec_from_arg(str(path)))
    robot = load_robot(spec_from_arg(str(path), base_link=base))
    assert robot.chain.joint_names == joints and robot.actuated_names == joints
    urdf = load_urdf_with_meshes(path)  # a path alone uses the spec last loaded for it
    assert urdf.base_link == base and tuple(urdf.actuated_joint_names) == joints


# --------------------------------------------------------------------------------------
# generated robots with random meshes: they load or raise DQFabrikError, never hang
# --------------------------------------------------------------------------------------

MESH_BYTES = {
    "box.stl": trimesh.creation.box().export(file_type="stl"),
    "box.obj": trimesh.creation.box().export(file_type="obj").encode(),
    "empty.dae": b"",
    "text.stl": b"solid x\nnot a facet\n",
    "noise.ply": bytes(range(256)) * 8,
    "half.glb": trimesh.creation.box().export(file_type="glb")[:100],
}
REFS = [*MESH_BYTES, "box.stl", "box.obj", "../x.stl", "package://p/box.stl", "/etc/passwd"]


@st.composite
def robots_with_meshes(draw) -> tuple[str, dict[str, bytes]]:
    """A chain of 1-4 revolute joints, maybe a cycle or a duplicate, each link a random mesh."""
    n = draw(st.integers(1, 4))
    links = [f"l{i}" for i in range(n + 1)]
    body = []
    for name in links:
        ref = draw(st.sampled_from(REFS))
        scale = draw(
            st.sampled_from(["", "", ' scale="0.1 0.1 0.1"', ' scale="0"', ' scale="1 2"'])
        )
        body.append(
            f'<link name="{name}"><visual><geometry><mesh filename="{ref}"{scale}/>'
            "</geometry></visual></link>"
        )
    for i in range(n):
        body.append(
            f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
            '<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    sometimes = st.sampled_from([False, False, False, True])
    if draw(sometimes):  # a cycle back to the root, or a second joint into a link
        child = draw(st.sampled_from(links))
        body.append(
            f'<joint name="extra" type="continuous"><parent link="l{n}"/>'
            f'<child link="{child}"/></joint>'
        )
    if draw(sometimes):
        body.append(f'<link name="{draw(st.sampled_from(links))}"/>')
    names = draw(st.sets(st.sampled_from(list(MESH_BYTES)), min_size=2))
    files = {name: MESH_BYTES[name] for name in names}
    return f'<?xml version="1.0"?><robot name="g">{"".join(body)}</robot>', files


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=robots_with_meshes())
def test_generated_robots_with_meshes_load_or_raise(tmp_path_factory, case):
    """load_robot on a generated URDF with random mesh files succeeds or raises DQFabrikError,
    within a time limit."""
    text, files = case
    folder = tmp_path_factory.mktemp("robot")
    for name, data in files.items():
        (folder / name).write_bytes(data)
    path = folder / "g.urdf"
    path.write_text(text)
    out: dict = {}

    def run() -> None:
        try:
            out["robot"] = load_robot(spec_from_arg(str(path)))
        except BaseException as exc:  # handed to the test thread
            out["error"] = exc

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(30.0)
    assert not worker.is_alive(), f"load_robot hangs on {text}"
    if "error" in out:
        assert isinstance(out["error"], dqfabrik.DQFabrikError), repr(out["error"])
        event("DQFabrikError")
    else:
        robot = out["robot"]
        event(f"loaded, {len(robot.ghost_links)} ghost meshes")
        assert len(robot.ghost_links) == len(robot.ghost_meshes)
