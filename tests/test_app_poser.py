"""The arm's frames posed by :class:`app.scene.FramePoser` as ``ViserUrdf.update_cfg`` poses
them (yourdfpy's forward kinematics of the whole tree, viser's own code): the same
orientation (up to the quaternion's sign) and position of every joint frame."""

from __future__ import annotations

import numpy as np
import pytest
import viser

from app.robot import load_robot, shipped_specs
from app.scene import FramePoser, RobotLayer

SPECS = shipped_specs()


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def _frames(layer: RobotLayer) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(np.array(f.wxyz), np.array(f.position)) for f in layer.urdf._joint_frames]


def _assert_same(got, want) -> None:
    """Every frame's orientation (up to the quaternion's sign) and position."""
    assert len(got) == len(want)
    for (w1, p1), (w0, p0) in zip(got, want):
        assert min(np.abs(w0 - w1).max(), np.abs(w0 + w1).max()) < 1e-9
        np.testing.assert_allclose(p1, p0, atol=1e-12)


@pytest.mark.parametrize("spec", SPECS, ids=[s.label for s in SPECS])
@pytest.mark.parametrize("color", [None, (0.2, 0.4, 0.9, 0.5)], ids=["own", "copy"])
def test_poser_matches_update_cfg(server, spec, color):
    robot = load_robot(spec)
    layer = RobotLayer(server, robot, name=f"/poser_{spec.label}_{color is None}", color=color)
    assert layer._poser is not None  # every shipped robot takes the short way
    rng = np.random.default_rng(7)
    lo, hi = robot.chain.lower, robot.chain.upper
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    for _ in range(5):
        q, other = rng.uniform(lo, hi), rng.uniform(lo, hi)
        layer.urdf.update_cfg(robot.cfg(q))
        want = _frames(layer)
        layer.update(other)  # the poser's own state elsewhere first
        layer.update(q)
        _assert_same(_frames(layer), want)
    layer.remove()


def test_a_prismatic_joint_slides_along_its_axis(server, tmp_path):
    """A URDF with a prismatic joint (a gripper's finger, off the chain: the configuration
    vector moves it all the same), not among the shipped robots."""
    from app.robot import spec_from_arg
    from tests.test_app_robot import make_mesh_arm

    robot = load_robot(spec_from_arg(str(make_mesh_arm(tmp_path))))
    layer = RobotLayer(server, robot, name="/poser_slide")
    poser = layer._poser
    assert poser is not None and "prismatic" in poser.kinds
    rng = np.random.default_rng(3)
    for _ in range(5):
        cfg, other = rng.uniform(-0.5, 0.5, (2, len(robot.cfg_rest)))
        layer.urdf.update_cfg(cfg)
        want = _frames(layer)
        poser.pose(other)
        poser.pose(cfg)
        _assert_same(_frames(layer), want)
    layer.remove()


def test_mimic_joints_keep_update_cfg(server):
    """A ViserUrdf the poser does not cover gives no poser (update_cfg stays)."""
    from types import SimpleNamespace

    joint = SimpleNamespace(mimic=object(), type="revolute")
    fake = SimpleNamespace(
        _joint_map_values=[joint], _joint_frames=[object()],
        _urdf=SimpleNamespace(actuated_joint_names=["j"]),
    )  # fmt: skip
    assert FramePoser.of(fake) is None
