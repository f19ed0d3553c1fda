"""The URDF loader on randomly generated arm descriptions: FK equals yourdfpy's everywhere.

Each file has a random mix of what real-world URDFs do: a ``world`` root, fixed joints before,
between and after the moving ones, arbitrary rpy origins, axes of any length and sign,
continuous joints, limits that exclude zero, side branches (shorter than the arm) with
revolute or prismatic joints, and joints and links listed in a shuffled order.
"""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy

from dqfabrik import Chain


def _fmt(v) -> str:
    return " ".join(f"{x:.9g}" for x in v)


def random_arm(rng: np.random.Generator, dof: int) -> tuple[str, list[str], str]:
    """URDF text, the moving joints' names in base-to-tip order, and the tip link."""
    links, joints, moving = ["world"], [], []
    parent = "world"

    def add(kind: str, parent: str, name: str, axis=None, limit=None, mimic=None) -> str:
        child = f"link_{name}"
        xyz = rng.uniform(-0.3, 0.3, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3) * (rng.random() < 0.8)
        body = f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>'
        if axis is not None:
            body += f'<axis xyz="{_fmt(axis)}"/>'
        if limit is not None:
            body += (
                f'<limit lower="{limit[0]:.6f}" upper="{limit[1]:.6f}" effort="1" velocity="1"/>'
            )
        if mimic is not None:
            body += f'<mimic joint="{mimic}" multiplier="-1"/>'
        joints.append(
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{body}</joint>'
        )
        links.append(child)
        return child

    parent = add("fixed", parent, "mount")
    for i in range(dof):
        for k in range(rng.integers(0, 3)):  # fixed joints in between
            parent = add("fixed", parent, f"fix_{i}_{k}")
        axis = rng.normal(size=3)
        axis *= rng.choice([0.5, 1.0, 2.0]) / np.linalg.norm(axis)
        if rng.random() < 0.2:
            axis = np.eye(3)[rng.integers(3)] * rng.choice([-1, 1])
        name = f"q{i}"
        if rng.random() < 0.25:
            parent = add("continuous", parent, name, axis=axis)
        else:
            lo = rng.uniform(-3, 2)
            parent = add("revolute", parent, name, axis=axis, limit=(lo, lo + rng.uniform(0.3, 3)))
        moving.append(name)
        if i < dof - 2 and rng.random() < 0.3:  # a short side branch
            add("revolute", parent, f"side_{i}", axis=[0, 0, 1], limit=(-1, 1))
    parent = add("fixed", parent, "tool")
    tip = parent
    add("prismatic", tip, "finger_a", axis=[0, 1, 0], limit=(0, 0.04))
    add("prismatic", tip, "finger_b", axis=[0, -1, 0], limit=(0, 0.04), mimic="finger_a")
    order = rng.permutation(len(joints))
    body = "".join(joints[i] for i in order) + "".join(f'<link name="{n}"/>' for n in links)
    return f'<robot name="random">{body}</robot>', moving, tip


@pytest.mark.parametrize("seed", range(25))
def test_random_arm_fk_matches_yourdfpy(tmp_path, seed):
    """Default base and tip, joint order and FK to 1e-9 agree with yourdfpy on random arms."""
    rng = np.random.default_rng(seed)
    text, moving, tip = random_arm(rng, dof=int(rng.integers(2, 8)))
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    chain = Chain.from_urdf(path)
    assert chain.base_link == "world"
    assert chain.tip_link == tip
    assert chain.joint_names == tuple(moving)
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    names = urdf.actuated_joint_names
    lo = np.maximum(chain.lower, -2 * np.pi)
    hi = np.minimum(chain.upper, 2 * np.pi)
    for q in rng.uniform(lo, hi, size=(20, chain.dof)):
        cfg = rng.uniform(0, 0.04, len(names))  # off-chain joints anywhere
        for name, value in zip(chain.joint_names, q):
            cfg[names.index(name)] = value
        urdf.update_cfg(cfg)
        ref = urdf.get_transform(frame_to=tip, frame_from="world")
        np.testing.assert_allclose(chain.fk(q), ref, atol=1e-9, rtol=0)
