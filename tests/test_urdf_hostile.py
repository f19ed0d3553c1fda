"""The URDF loader on hostile and careless files: each is a DQFabrikError naming the file and the
joint or link, never a hang, a crash inside yourdfpy or a silent acceptance."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dqfabrik import Chain, DQFabrikError
from dqfabrik.urdf import check_tree

REV = '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
LOAD_SECONDS = 10.0
"""A load that takes longer than this is taken as a hang (a normal one takes milliseconds)."""


def joint(name, parent, child, kind="revolute", origin='<origin xyz="0 0 0.1"/>', extra=REV):
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f"{origin}{extra}</joint>"
    )


def robot(links, joints) -> str:
    body = "".join(f'<link name="{n}"/>' for n in links) + "".join(joints)
    return f'<?xml version="1.0"?><robot name="r">{body}</robot>'


ARM = [joint("a1", "base", "a"), joint("a2", "a", "b")]
LINKS = ["base", "a", "b"]


def with_a1(**kw) -> str:
    return robot(LINKS, [joint("a1", "base", "a", **kw), ARM[1]])


# (file text, from_urdf kwargs, words the message must contain besides the file name)
CASES = {
    "cycle_default": (
        robot(
            [*LINKS, "l1", "l2", "l3"],
            [*ARM, joint("c1", "l1", "l2"), joint("c2", "l2", "l3"), joint("c3", "l3", "l1")],
        ),
        {},
        ["cycle", "l1", "l2", "l3"],
    ),
    "cycle_base_in_cycle": (
        robot(
            [*LINKS, "l1", "l2", "l3"],
            [*ARM, joint("c1", "l1", "l2"), joint("c2", "l2", "l3"), joint("c3", "l3", "l1")],
        ),
        {"base_link": "l1"},
        ["cycle", "'c1'", "'c3'"],
    ),
    "cycle_tip_in_cycle": (
        robot(
            [*LINKS, "l1", "l2", "l3"],
            [*ARM, joint("c1", "l1", "l2"), joint("c2", "l2", "l3"), joint("c3", "l3", "l1")],
        ),
        {"tip_link": "l2"},
        ["cycle"],
    ),
    "cycle_everything": (
        robot(
            ["a", "b", "c"], [joint("c1", "a", "b"), joint("c2", "b", "c"), joint("c3", "c", "a")]
        ),
        {},
        ["cycle", "a -> "],
    ),
    "joint_to_itself": (robot(LINKS, [*ARM, joint("s", "base", "base")]), {}, ["'s'", "itself"]),
    "two_parents": (robot(LINKS, [*ARM, joint("a3", "base", "b")]), {}, ["'b'", "'a2'", "'a3'"]),
    "duplicate_link": (robot([*LINKS, "a"], ARM), {}, ["two links", "'a'"]),
    "duplicate_joint": (robot([*LINKS, "c"], [*ARM, joint("a2", "b", "c")]), {}, ["'a2'"]),
    "unknown_link": (robot(LINKS, [*ARM, joint("x", "b", "nowhere")]), {}, ["'x'", "nowhere"]),
    "nan_origin": (with_a1(origin='<origin xyz="0 nan 0"/>'), {}, ["'a1'", "origin", "finite"]),
    "huge_origin": (with_a1(origin='<origin xyz="1e300 0 0"/>'), {}, ["'a1'", "beyond"]),
    "inf_origin_rpy": (with_a1(origin='<origin rpy="inf 0 0"/>'), {}, ["'a1'", "rpy"]),
    "nan_limit": (
        with_a1(extra='<axis xyz="0 0 1"/><limit lower="nan" upper="1" effort="1" velocity="1"/>'),
        {},
        ["'a1'", "lower"],
    ),
    "inf_limit": (
        with_a1(extra='<axis xyz="0 0 1"/><limit lower="-1" upper="inf" effort="1" velocity="1"/>'),
        {},
        ["'a1'", "upper"],
    ),
    "nan_axis": (with_a1(kind="continuous", extra='<axis xyz="0 nan 1"/>'), {}, ["'a1'", "axis"]),
    "two_number_axis": (with_a1(kind="continuous", extra='<axis xyz="0 1"/>'), {}, ["'a1'", "2"]),
    "two_number_xyz": (with_a1(origin='<origin xyz="0 0.1"/>'), {}, ["'a1'", "xyz", "needs 3"]),
    "word_in_xyz": (with_a1(origin='<origin xyz="0 zero 0"/>'), {}, ["'a1'", "zero"]),
    "nan_mimic": (
        robot(
            [*LINKS, "c"],
            [*ARM, joint("m", "b", "c", extra=REV + '<mimic joint="a2" multiplier="nan"/>')],
        ),
        {},
        ["'m'", "multiplier"],
    ),
    "no_parent": (
        robot(LINKS, [f'<joint name="a1" type="revolute"><child link="a"/>{REV}</joint>', ARM[1]]),
        {},
        ["'a1'", "<parent"],
    ),
    "no_child": (
        robot(
            LINKS, [f'<joint name="a1" type="revolute"><parent link="base"/>{REV}</joint>', ARM[1]]
        ),
        {},
        ["'a1'", "<child"],
    ),
    "nameless_joint": (
        robot(
            LINKS, ['<joint type="revolute"><parent link="base"/><child link="a"/></joint>', ARM[1]]
        ),
        {},
        ["<joint> number 1", "no name"],
    ),
    "nameless_link": (robot(LINKS, ARM).replace('<link name="b"/>', "<link/>"), {}, ["<link>"]),
    "nan_visual_origin": (
        robot(LINKS, ARM).replace(
            '<link name="b"/>',
            '<link name="b"><visual><origin xyz="nan 0 0"/><geometry><box size="1 1 1"/>'
            "</geometry></visual></link>",
        ),
        {},
        ["link 'b'", "xyz"],
    ),
    "two_number_box": (
        robot(LINKS, ARM).replace(
            '<link name="b"/>',
            '<link name="b"><visual><geometry><box size="1 1"/></geometry></visual></link>',
        ),
        {},
        ["link 'b'", "size"],
    ),
    "entity_bomb": (
        '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
        + "".join(f'<!ENTITY {c} "{("&" + b + ";") * 10}">' for b, c in zip("abcdefgh", "bcdefghi"))
        + ']><robot name="r"><link name="&i;"/></robot>',
        {},
        ["not well-formed XML"],
    ),
    "external_entity": (
        '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
        '<robot name="r"><link name="&x;"/></robot>',
        {},
        ["external entity"],
    ),
    "two_roots_default_base": (
        robot(
            [*LINKS, "base2", "x", "y"], [*ARM, joint("x1", "base2", "x"), joint("x2", "x", "y")]
        ),
        {},
        ["root", "base2"],
    ),
}


def load_within_limit(path: Path, **kwargs) -> Chain:
    """Chain.from_urdf in a daemon thread; fails the test if it does not end in LOAD_SECONDS."""
    out: dict = {}

    def run() -> None:
        try:
            out["chain"] = Chain.from_urdf(path, **kwargs)
        except BaseException as exc:  # handed to the test thread
            out["error"] = exc

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(LOAD_SECONDS)
    assert not worker.is_alive(), f"Chain.from_urdf({path.name}, {kwargs}) hangs"
    if "error" in out:
        raise out["error"]
    return out["chain"]


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_hostile_urdf_is_an_error_naming_file_and_part(tmp_path: Path, case: str):
    """Each hostile file is a DQFabrikError naming the file and the joint or link, promptly."""
    text, kwargs, words = CASES[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    with pytest.raises(DQFabrikError) as info:
        load_within_limit(path, **kwargs)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, (word, message)


def test_two_roots_load_with_a_base_link(tmp_path: Path):
    """A file with two roots is fine once the base is named: either tree can be the chain."""
    path = tmp_path / "two_roots.urdf"
    path.write_text(CASES["two_roots_default_base"][0])
    assert load_within_limit(path, base_link="base2").joint_names == ("x1", "x2")
    assert load_within_limit(path, base_link="base").joint_names == ("a1", "a2")


def test_cycle_in_a_yourdfpy_object_is_an_error():
    """A yourdfpy.URDF built in code (no file checks) with a cycle is rejected, not walked."""
    links = [yourdfpy.Link(name=n) for n in ("base", "a", "b", "l1", "l2")]

    def rev(name, parent, child):
        return yourdfpy.Joint(
            name=name, type="revolute", parent=parent, child=child, axis=[0.0, 0.0, 1.0]
        )

    joints = [
        rev("a1", "base", "a"),
        rev("a2", "a", "b"),
        rev("c1", "l1", "l2"),
        rev("c2", "l2", "l1"),
    ]
    urdf = yourdfpy.URDF(
        yourdfpy.Robot(name="r", links=links, joints=joints),
        build_scene_graph=False,
        load_meshes=False,
    )
    for kwargs in ({}, {"base_link": "l1"}, {"tip_link": "l2"}):
        with pytest.raises(DQFabrikError, match="cycle"):
            Chain.from_urdf(urdf, **kwargs)


def test_check_tree_accepts_a_forest():
    """Two separate trees (two roots) are a valid forest; the chain picks one by its base."""
    check_tree(["a", "b", "c", "d"], [("j1", "a", "b"), ("j2", "c", "d")], "f.urdf")
    with pytest.raises(DQFabrikError, match=r"cycle d -> c -> d \(joints .j3., .j2.\)"):
        check_tree(
            ["a", "b", "c", "d"], [("j1", "a", "b"), ("j2", "c", "d"), ("j3", "d", "c")], "f.urdf"
        )


# --------------------------------------------------------------------------------------
# generated trees: cycles, two parents, duplicates, bad numbers, any base and tip
# --------------------------------------------------------------------------------------

LINK_NAMES = ["base", "a", "b", "c", "d", "e", "f"]
NUMBERS = ["0 0 0.1", "0.1 0 0", "0 0 0", "1 2", "0 nan 0", "inf 0 0", "x 0 0", "1e300 0 0"]


@st.composite
def urdf_trees(draw) -> tuple[str, dict]:
    """A URDF over a few links whose joints may form cycles, give a link two parents, reuse
    names, name unknown links or carry bad numbers; plus from_urdf's base and tip."""
    links = draw(st.lists(st.sampled_from(LINK_NAMES), min_size=1, max_size=7))
    ends = st.sampled_from([*links, "nowhere"]) if draw(st.booleans()) else st.sampled_from(links)
    joints = []
    for _ in range(draw(st.integers(0, 8))):
        name = draw(st.sampled_from(["j1", "j2", "j3", "j4", "j5", "j6", "j7"]))
        kind = draw(st.sampled_from(["revolute", "continuous", "fixed", "prismatic", "bogus"]))
        origin = f'<origin xyz="{draw(st.sampled_from(NUMBERS))}"/>'
        axis = f'<axis xyz="{draw(st.sampled_from(NUMBERS))}"/>'
        lo, hi = draw(st.sampled_from([("-1", "1"), ("1", "-1"), ("nan", "1"), ("-inf", "inf")]))
        limit = f'<limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/>'
        mimic = '<mimic joint="j1"/>' if draw(st.booleans()) and draw(st.booleans()) else ""
        joints.append(joint(name, draw(ends), draw(ends), kind, origin, axis + limit + mimic))
    kwargs = {}
    for key in ("base_link", "tip_link"):
        if draw(st.booleans()):
            kwargs[key] = draw(st.sampled_from(links))
    return robot(links, joints), kwargs


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=urdf_trees())
def test_generated_trees_load_or_raise_the_package_error(tmp_path_factory, case):
    """Any generated tree loads to a chain with finite FK, or raises DQFabrikError; no hang."""
    text, kwargs = case
    path = tmp_path_factory.mktemp("tree") / "tree.urdf"
    path.write_text(text)
    try:
        chain = load_within_limit(path, **kwargs)
    except DQFabrikError:
        return
    assert np.all(np.isfinite(chain.fk(chain.default_q())))
