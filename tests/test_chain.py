"""Chain: forward kinematics of the shipped robots against yourdfpy, frames, building in code."""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy

import dqfabrik
from dqfabrik import Chain, DQFabrikError, dq
from tests.helpers import joint_samples

ROBOTS = dqfabrik.robots.names()


def test_registry_lists_the_shipped_robots():
    """names() lists every robot the issue asks for; path() and load() find them."""
    expected = {"scara", "planar3", "puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7"}
    assert expected <= set(ROBOTS)
    assert dqfabrik.robots.DEFAULT in ROBOTS
    for name in ROBOTS:
        assert dqfabrik.robots.path(name).is_file()
    dofs = {name: dqfabrik.robots.load(name).dof for name in expected}
    assert dofs == {
        "scara": 2,
        "planar3": 3,
        "puma560": 6,
        "kuka_kr_z5": 6,
        "kuka_kr_y5": 6,
        "ur5": 6,
        "iiwa7": 7,
    }


def test_unknown_robot_names_the_choices():
    """An unknown robot name raises DQFabrikError listing the shipped ones."""
    with pytest.raises(DQFabrikError, match="unknown robot 'nope'.*puma560"):
        dqfabrik.robots.path("nope")


@pytest.mark.parametrize("name", ROBOTS)
def test_fk_matches_yourdfpy(name):
    """Chain.fk equals yourdfpy's get_transform(tip, base) to 1e-9 at 100 configurations."""
    chain = dqfabrik.robots.load(name)
    urdf = yourdfpy.URDF.load(str(dqfabrik.robots.path(name)), load_meshes=False)
    rng = np.random.default_rng(10)
    qs = joint_samples(chain, rng, 100)
    ours = chain.fk(qs)
    for q, T in zip(qs, ours):
        cfg = dict(zip(chain.joint_names, q))
        urdf.update_cfg(np.array([cfg.get(n, 0.0) for n in urdf.actuated_joint_names]))
        ref = urdf.get_transform(frame_to=chain.tip_link, frame_from=chain.base_link)
        np.testing.assert_allclose(T, ref, atol=1e-9, rtol=0)


@pytest.mark.parametrize("name", ["puma560", "iiwa7"])
def test_frames_are_unit_and_consistent(name):
    """frames() gives unit DQs; its last row is fk(); batches match single calls."""
    chain = dqfabrik.robots.load(name)
    qs = joint_samples(chain, np.random.default_rng(11), 5)
    frames = chain.frames(qs)
    assert frames.shape == (5, chain.dof + 1, 8)
    np.testing.assert_allclose(np.linalg.norm(frames[..., :4], axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(frames[..., :4] * frames[..., 4:], axis=-1), 0, atol=1e-12)
    np.testing.assert_allclose(dq.to_matrix(frames[:, -1]), chain.fk(qs), atol=1e-12)
    np.testing.assert_allclose(chain.frames(qs[2]), frames[2], atol=1e-14)


def test_link_poses_match_yourdfpy():
    """link_poses places every attached link where yourdfpy puts it (what the app draws)."""
    chain = dqfabrik.robots.load("ur5")
    urdf = yourdfpy.URDF.load(str(dqfabrik.robots.path("ur5")), load_meshes=False)
    q = joint_samples(chain, np.random.default_rng(12), 1)[0]
    urdf.update_cfg(q)
    poses = dq.to_matrix(chain.link_poses(chain.frames(q)))
    assert set(chain.link_names) == {link.name for link in urdf.robot.links}
    for name, T in zip(chain.link_names, poses):
        np.testing.assert_allclose(T, urdf.get_transform(name, chain.base_link), atol=1e-9)


def test_chain_in_code_is_the_scara_of_figure_1():
    """A chain built from arrays: two z joints, links 0.4 m and 0.3 m, planar FK by hand."""
    chain = Chain(
        axes=[[0, 0, 1], [0, 0, 1]],
        offsets=dq.from_translation(np.array([[0, 0, 0], [0.4, 0, 0], [0.3, 0, 0]])),
        lower=[-3, -3],
        upper=[3, 3],
    )
    q = np.array([0.3, -0.7])
    x = 0.4 * np.cos(q[0]) + 0.3 * np.cos(q.sum())
    y = 0.4 * np.sin(q[0]) + 0.3 * np.sin(q.sum())
    np.testing.assert_allclose(chain.fk(q)[:3, 3], [x, y, 0], atol=1e-12)
    assert chain.joint_names == ("joint_1", "joint_2")
    assert chain.reach == pytest.approx(0.7)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(axes=[[0, 0, 0]], offsets=dq.identity((2,))), "zero-length"),
        (dict(axes=[[0, 0, 1]], offsets=dq.identity((3,))), r"shape \(2, 8\)"),
        (dict(axes=[[0, 0, 1]], offsets=dq.identity((2,)), lower=[1], upper=[0]), "lower <= upper"),
        (dict(axes=[[0, 0, 1]], offsets=dq.identity((2,)), joint_names=["a", "b"]), "1 distinct"),
    ],
)
def test_bad_chain_arrays_raise(kwargs, match):
    """Chains built from inconsistent arrays raise DQFabrikError saying what is wrong."""
    with pytest.raises(DQFabrikError, match=match):
        Chain(**kwargs)


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((2, 7)), np.array([0, 0, np.nan, 0, 0, 0])])
def test_bad_q_names_its_shape(bad):
    """fk and frames reject a q of the wrong length or with NaN, saying the shape they got."""
    chain = dqfabrik.robots.load("puma560")
    with pytest.raises(ValueError, match=re_escape(str(np.shape(bad)))):
        chain.fk(bad)
    with pytest.raises(DQFabrikError):
        chain.frames(bad)


def re_escape(text: str) -> str:
    import re

    return re.escape(text)
