"""Loading robots for the app: mesh paths, ghost meshes, the joint map (no viser)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

import dqfabrik
from app import robot as app_robot
from app.robot import (
    MeshRefused,
    RobotSpec,
    load_robot,
    resolve_mesh_path,
    simplify,
    spec_from_arg,
)
from tests.helpers import three_joints

DATA = Path(__file__).resolve().parent / "data"

ARM = (
    """<?xml version="1.0"?>
<robot name="mesh_arm">
  <link name="base"><visual><geometry><mesh filename="package://mesh_arm/meshes/base.stl"/>
  </geometry></visual></link>
  <link name="upper"><visual><origin xyz="0 0 0.2"/><geometry>
    <mesh filename="package://mesh_arm/meshes/ball.stl" scale="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <link name="fore"><visual><geometry><mesh filename="../meshes/base.stl"/></geometry></visual>
  </link>
  <link name="finger"/>
  <link name="tool"/>
"""
    + three_joints("tool")
    + """  <joint name="grip" type="prismatic"><parent link="fore"/><child link="finger"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0.01" upper="0.04" effort="1" velocity="1"/>
  </joint>
</robot>
"""
)


def make_mesh_arm(tmp_path: Path) -> Path:
    """A ROS-style package: mesh_arm/urdf/arm.urdf with meshes in mesh_arm/meshes."""
    pkg = tmp_path / "mesh_arm"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    trimesh.creation.box(extents=(0.1, 0.1, 0.1)).export(pkg / "meshes" / "base.stl")
    trimesh.creation.icosphere(subdivisions=4).export(pkg / "meshes" / "ball.stl")
    path = pkg / "urdf" / "arm.urdf"
    path.write_text(ARM)
    return path


@pytest.fixture
def mesh_arm(tmp_path: Path) -> Path:
    return make_mesh_arm(tmp_path)


def test_resolve_package_relative_and_file_paths(mesh_arm: Path):
    """package:// (a named package), relative and file:// references inside it resolve."""
    urdf_dir = mesh_arm.parent
    pkg = mesh_arm.parent.parent
    ball = pkg / "meshes" / "ball.stl"
    packages = (("mesh_arm", pkg),)
    assert resolve_mesh_path("package://mesh_arm/meshes/ball.stl", urdf_dir, packages) == ball
    assert resolve_mesh_path("../meshes/ball.stl", urdf_dir, packages) == ball
    assert resolve_mesh_path(f"file://{ball}", urdf_dir, packages) == ball
    # Not named: the package folder above the URDF is not searched.
    with pytest.raises(MeshRefused, match="--package-dir mesh_arm=PATH"):
        resolve_mesh_path("package://mesh_arm/meshes/ball.stl", urdf_dir)
    with pytest.raises(MeshRefused, match="outside"):
        resolve_mesh_path("../meshes/ball.stl", urdf_dir)
    with pytest.raises(MeshRefused, match="does not exist"):
        resolve_mesh_path("package://mesh_arm/meshes/nope.stl", urdf_dir, packages)


def test_load_mesh_urdf_gives_ghost_meshes_and_joint_map(mesh_arm: Path):
    """A URDF with package:// meshes loads: ghosts for moving links, simplified; cfg mapped."""
    spec = spec_from_arg(str(mesh_arm), packages=[("mesh_arm", mesh_arm.parent.parent)])
    rob = load_robot(spec)
    chain = rob.chain
    assert chain.joint_names == ("j1", "j2", "j3")
    names = [chain.link_names[i] for i in rob.ghost_links]
    assert names == ["upper", "fore"]  # the base never moves; finger/tool have no geometry
    for vertices, faces in rob.ghost_meshes:
        assert vertices.dtype == np.float32 and faces.dtype == np.uint32
        assert 0 < len(faces) <= 2 * app_robot.GHOST_MAX_FACES
    ball_vertices = rob.ghost_meshes[0][0]
    assert np.abs(ball_vertices[:, 2] - 0.2).max() == pytest.approx(0.1, abs=0.01)
    assert set(rob.actuated_names) == {"j1", "j2", "j3", "grip"}
    cfg = rob.cfg(np.array([0.1, 0.2, 0.3]))
    assert cfg[rob.actuated_names.index("j2")] == pytest.approx(0.2)
    assert cfg[rob.actuated_names.index("grip")] == pytest.approx(0.01)  # zero moved into limits


def test_missing_meshes_do_not_break_loading():
    """A URDF whose mesh files are absent still loads (no ghosts for those links)."""
    rob = load_robot(spec_from_arg(str(DATA / "ur_style_6dof_tool0.urdf")))
    assert rob.chain.dof == 6
    assert len(rob.ghost_links) == len(rob.ghost_meshes)


@pytest.mark.parametrize("name", dqfabrik.robots.names())
def test_shipped_robots_load(name: str):
    """Every shipped robot loads with a ghost mesh per moving link and a consistent joint map."""
    rob = load_robot(RobotSpec(name, dqfabrik.robots.path(name), shipped=True))
    assert rob.chain is dqfabrik.robots.load(name)
    assert len(rob.ghost_links) >= 1
    q = rob.chain.default_q()
    np.testing.assert_allclose(rob.cfg(q)[rob.cfg_index], q)
    assert rob.size > 0


def test_spec_from_arg():
    """--robot takes a shipped name or a file; anything else is an error naming the robots."""
    assert spec_from_arg(None).label == dqfabrik.robots.DEFAULT
    assert spec_from_arg("ur5").shipped
    custom = spec_from_arg(str(dqfabrik.robots.path("ur5")), tip_link="link_6")
    assert not custom.shipped and custom.tip_link == "link_6" and "tip link_6" in custom.label
    assert load_robot(custom).chain.tip_link == "link_6"
    with pytest.raises(dqfabrik.DQFabrikError, match="puma560"):
        spec_from_arg("no_such_robot")


def test_shipped_specs_default_first():
    specs = app_robot.shipped_specs()
    assert specs[0].label == dqfabrik.robots.DEFAULT
    assert sorted(s.label for s in specs) == dqfabrik.robots.names()


@pytest.mark.parametrize("subdivisions", [1, 3, 5])
def test_simplify_bounds_faces_and_keeps_extent(subdivisions: int):
    """Simplified ghosts have at most about GHOST_MAX_FACES triangles and the same extent."""
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions)
    out = simplify(mesh)
    assert len(out.faces) <= min(len(mesh.faces), app_robot.GHOST_MAX_FACES)
    np.testing.assert_allclose(out.bounds, mesh.bounds, atol=0.05)
