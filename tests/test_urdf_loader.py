"""Tests for ``Chain.from_urdf``: chain selection, limits, axes, FK against yourdfpy, errors.

The fixtures in ``tests/data`` are hand-written arms in the style of vendor URDFs; see the
comment at the top of each file for what it exercises.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from dqfabrik import Chain, DQFabrikError

DATA = Path(__file__).parent / "data"
N_CONFIGS = 100
FK_TOL = 1e-9


@dataclass(frozen=True)
class Case:
    """A fixture, the from_urdf arguments, and the chain it must produce."""

    id: str
    file: str
    base: str
    tip: str
    joints: tuple[str, ...]
    kwargs: dict = field(default_factory=dict)


def _arm(prefix: str, n: int, start: int = 1) -> tuple[str, ...]:
    return tuple(f"{prefix}{i}" for i in range(start, start + n))


CASES = [
    Case(
        "ur_default",
        "ur_style_6dof_tool0.urdf",
        "world",
        "tool0",
        (
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ),
    ),
    Case(
        "ur_sub_chain",
        "ur_style_6dof_tool0.urdf",
        "shoulder_link",
        "flange",
        ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"),
        {"base_link": "shoulder_link", "tip_link": "flange"},
    ),
    Case(
        "cobot7_default",
        "cobot_7dof_parallel_hand.urdf",
        "world",
        "cobot7_hand_tcp",
        _arm("cobot7_joint", 7),
    ),
    Case(
        "irb_default",
        "irb_style_6dof_mimic_gripper.urdf",
        "base_link",
        "gripper_tcp",
        _arm("joint_", 6),
    ),
    Case(
        "irb_link2_to_link5",
        "irb_style_6dof_mimic_gripper.urdf",
        "link_2",
        "link_5",
        ("joint_3", "joint_4", "joint_5"),
        {"base_link": "link_2", "tip_link": "link_5"},
    ),
    Case(
        "irb_tip_on_finger_driver",
        "irb_style_6dof_mimic_gripper.urdf",
        "base_link",
        "gripper_left_outer_finger",
        _arm("joint_", 6) + ("gripper_finger_joint",),
        {"tip_link": "gripper_left_outer_finger"},
    ),
    Case(
        "mobile5_default_tie",
        "mobile_5dof_mast_two_fingers.urdf",
        "base_footprint",
        "gripper_palm_link",
        _arm("arm_joint_", 5),
    ),
    Case(
        "mobile5_camera_branch",
        "mobile_5dof_mast_two_fingers.urdf",
        "base_footprint",
        "camera_optical_frame",
        ("camera_pan_joint", "camera_tilt_joint"),
        {"tip_link": "camera_optical_frame"},
    ),
    Case(
        "mobile5_left_finger",
        "mobile_5dof_mast_two_fingers.urdf",
        "arm_link_0",
        "gripper_finger_link_l",
        _arm("arm_joint_", 5) + ("gripper_finger_joint_l",),
        {"base_link": "arm_link_0", "tip_link": "gripper_finger_link_l"},
    ),
    Case(
        "gen3_default",
        "gen3_style_7dof_continuous.urdf",
        "base_link",
        "tool_frame",
        _arm("joint_", 7),
    ),
    Case(
        "curved_wrist_default",
        "curved_wrist_6dof_oblique_axes.urdf",
        "root",
        "arm_end_effector",
        _arm("arm_joint_", 6),
    ),
    Case(
        "track_from_carriage",
        "linear_track_6dof.urdf",
        "track_carriage_link",
        "robot_tool0",
        _arm("robot_joint_", 6),
        {"base_link": "track_carriage_link"},
    ),
]
CASE_IDS = [c.id for c in CASES]


@functools.cache
def _reference(file: str) -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(DATA / file), build_scene_graph=True, load_meshes=False)


@functools.cache
def _chain_by_id(case_id: str) -> Chain:
    case = CASES[CASE_IDS.index(case_id)]
    return Chain.from_urdf(DATA / case.file, **case.kwargs)


def _chain(case: Case) -> Chain:
    return _chain_by_id(case.id)


def _ref_limits(urdf: yourdfpy.URDF, name: str) -> tuple[float, float]:
    joint = urdf.joint_map[name]
    if joint.type == "continuous" or joint.limit is None or joint.limit.lower is None:
        return -np.inf, np.inf
    return float(joint.limit.lower), float(joint.limit.upper)


def _sample(rng: np.random.Generator, urdf: yourdfpy.URDF, names) -> np.ndarray:
    """One value per joint: inside the limits, or in [-2pi, 2pi] for continuous joints."""
    out = []
    for name in names:
        lo, hi = _ref_limits(urdf, name)
        if not np.isfinite(lo):
            lo, hi = -2 * np.pi, 2 * np.pi
        out.append(rng.uniform(lo, hi))
    return np.array(out)


def _full_cfg(urdf: yourdfpy.URDF, chain_names, q, rng: np.random.Generator) -> np.ndarray:
    """A cfg over urdf.actuated_joint_names: q at the chain's joints, random elsewhere."""
    names = list(urdf.actuated_joint_names)
    cfg = _sample(rng, urdf, names)  # off-chain joints (fingers, mast, track): any value
    for name, value in zip(chain_names, q, strict=True):
        cfg[names.index(name)] = value
    return cfg


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# --------------------------------------------------------------------------------------
# fixtures are valid URDFs (sanity of the test data itself)
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_fixture_reference_tip_moves_with_every_chain_joint(case):
    """In yourdfpy, the expected tip pose changes when any expected chain joint moves."""
    urdf = _reference(case.file)
    names = list(urdf.actuated_joint_names)
    rng = np.random.default_rng(7)
    cfg0 = _full_cfg(urdf, (), (), rng)
    urdf.update_cfg(cfg0)
    t0 = urdf.get_transform(frame_to=case.tip, frame_from=case.base).copy()
    for joint in case.joints:
        cfg = cfg0.copy()
        i = names.index(joint)
        lo, hi = _ref_limits(urdf, joint)
        cfg[i] = cfg[i] + 0.1 if cfg[i] + 0.1 <= hi else cfg[i] - 0.1
        urdf.update_cfg(cfg)
        t1 = urdf.get_transform(frame_to=case.tip, frame_from=case.base)
        assert np.abs(t1 - t0).max() > 1e-4, joint


# --------------------------------------------------------------------------------------
# chain selection
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_chain_joints_and_links(case):
    """from_urdf picks the expected joints (base-to-tip order), dof, base and tip link."""
    chain = _chain(case)
    assert isinstance(chain.joint_names, tuple)
    assert chain.joint_names == case.joints
    assert chain.dof == len(case.joints)
    assert chain.base_link == case.base
    assert chain.tip_link == case.tip


def test_accepts_str_path():
    """from_urdf accepts a str path as well as a Path."""
    chain = Chain.from_urdf(str(DATA / "ur_style_6dof_tool0.urdf"))
    assert chain.dof == 6 and chain.tip_link == "tool0"


def test_package_exception_type():
    """DQFabrikError is an Exception subclass."""
    assert issubclass(DQFabrikError, Exception)


# --------------------------------------------------------------------------------------
# limits and axes
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_limits_match_file(case):
    """lower/upper are the file's limits in radians, -inf/inf for continuous joints."""
    chain = _chain(case)
    urdf = _reference(case.file)
    expected = np.array([_ref_limits(urdf, n) for n in case.joints])
    assert np.shape(chain.lower) == (chain.dof,)
    assert np.shape(chain.upper) == (chain.dof,)
    np.testing.assert_array_equal(np.asarray(chain.lower, float), expected[:, 0])
    np.testing.assert_array_equal(np.asarray(chain.upper, float), expected[:, 1])


def test_limits_excluding_zero_and_continuous():
    """Limit ranges that exclude zero are kept as written; continuous joints are unbounded."""
    mobile = _chain(CASES[CASE_IDS.index("mobile5_default_tie")])
    np.testing.assert_array_equal(mobile.lower, [0.0101, 0.0101, -5.0265, 0.0221, 0.1106])
    np.testing.assert_array_equal(mobile.upper, [5.8401, 2.618, -0.0157, 3.4292, 5.6416])
    irb = _chain(CASES[CASE_IDS.index("irb_default")])
    assert (irb.lower[2], irb.upper[2]) == (-3.0, -0.5)
    assert (irb.lower[5], irb.upper[5]) == (-np.inf, np.inf)
    gen3 = _chain(CASES[CASE_IDS.index("gen3_default")])
    for i in (0, 2, 4, 6):
        assert gen3.lower[i] == -np.inf and gen3.upper[i] == np.inf
    np.testing.assert_array_equal(gen3.lower[[1, 3, 5]], [-2.41, -2.66, -2.23])
    np.testing.assert_array_equal(gen3.upper[[1, 3, 5]], [2.41, 2.66, 2.23])


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_axes_unit_and_as_in_file(case):
    """axes are the file's axes (joint frame), normalised to unit length, sign kept."""
    chain = _chain(case)
    urdf = _reference(case.file)
    axes = np.asarray(chain.axes, dtype=float)
    assert axes.shape == (chain.dof, 3)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, atol=1e-12)
    expected = np.array([_unit(urdf.joint_map[n].axis) for n in case.joints])
    np.testing.assert_allclose(axes, expected, atol=1e-12)


def test_axes_specific_values():
    """Non-unit and negative axes: 0 0 -1 stays -z, 0 0 2 -> z, 0.3 0 0.4 -> 0.6 0 0.8."""
    curved = _chain(CASES[CASE_IDS.index("curved_wrist_default")])
    np.testing.assert_allclose(curved.axes[0], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(curved.axes[4], [0.6, 0, 0.8], atol=1e-12)
    np.testing.assert_allclose(curved.axes[5], _unit([0, -0.5, 0.866]), atol=1e-12)
    gen3 = _chain(CASES[CASE_IDS.index("gen3_default")])
    np.testing.assert_allclose(gen3.axes[2], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(gen3.axes[6], [0, 0, -1], atol=1e-12)
    irb = _chain(CASES[CASE_IDS.index("irb_default")])
    np.testing.assert_allclose(irb.axes[1], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(irb.axes[3], [0, 0, -1], atol=1e-12)


# --------------------------------------------------------------------------------------
# forward kinematics against yourdfpy
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_fk_matches_yourdfpy(case):
    """chain.fk(q) equals yourdfpy's base->tip transform to 1e-9 at 100 random in-limit q."""
    chain = _chain(case)
    urdf = _reference(case.file)
    rng = np.random.default_rng(1000 + CASE_IDS.index(case.id))
    worst = 0.0
    for _ in range(N_CONFIGS):
        q = _sample(rng, urdf, case.joints)
        urdf.update_cfg(_full_cfg(urdf, case.joints, q, rng))
        expected = urdf.get_transform(frame_to=case.tip, frame_from=case.base)
        got = chain.fk(q)
        assert got.shape == (4, 4)
        err = float(np.abs(got - expected).max())
        worst = max(worst, err)
        assert err <= FK_TOL, f"q={q.tolist()} max|dT|={err:.3e}"
    assert worst <= FK_TOL


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_frames_are_unit_dual_quaternions(case):
    """frames(q) is (dof + 1, 8): unit real part, dual part orthogonal to it ([real, dual])."""
    chain = _chain(case)
    urdf = _reference(case.file)
    rng = np.random.default_rng(2000 + CASE_IDS.index(case.id))
    for _ in range(10):
        f = np.asarray(chain.frames(_sample(rng, urdf, case.joints)), dtype=float)
        assert f.shape == (chain.dof + 1, 8)
        assert np.all(np.isfinite(f))
        np.testing.assert_allclose(np.linalg.norm(f[:, :4], axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(np.sum(f[:, :4] * f[:, 4:], axis=1), 0.0, atol=1e-12)


# --------------------------------------------------------------------------------------
# loader errors
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("file", "kwargs", "name"),
    [
        ("linear_track_6dof.urdf", {"tip_link": "robot_tool0"}, "linear_track_joint"),
        ("linear_track_6dof.urdf", {"tip_link": "robot_link_3"}, "linear_track_joint"),
        (
            "linear_track_6dof.urdf",
            {"base_link": "world", "tip_link": "robot_link_1"},
            "linear_track_joint",
        ),
        (
            "cobot_7dof_parallel_hand.urdf",
            {"tip_link": "cobot7_leftfinger"},
            "cobot7_finger_joint1",
        ),
    ],
    ids=["track_to_tool0", "track_to_link3", "track_explicit_base", "prismatic_finger"],
)
def test_prismatic_on_path_rejected(file, kwargs, name):
    """A prismatic joint between base and tip raises DQFabrikError naming the joint."""
    with pytest.raises(DQFabrikError, match=re.escape(name)):
        Chain.from_urdf(DATA / file, **kwargs)


@pytest.mark.parametrize("joint_type", ["prismatic", "planar", "floating"])
def test_unsupported_joint_type_on_path_rejected(tmp_path, joint_type):
    """A prismatic, planar or floating joint on the default path raises, naming the joint."""
    text = (DATA / "ur_style_6dof_tool0.urdf").read_text()
    old = '<joint name="elbow_joint" type="revolute">'
    assert old in text
    path = tmp_path / f"ur_{joint_type}_elbow.urdf"
    path.write_text(text.replace(old, f'<joint name="elbow_joint" type="{joint_type}">'))
    with pytest.raises(DQFabrikError, match="elbow_joint"):
        Chain.from_urdf(path, tip_link="tool0")


@pytest.mark.parametrize(
    ("file", "kwargs", "name"),
    [
        ("bad_mimic_on_path.urdf", {}, "parallel_link_joint"),
        ("bad_mimic_on_path.urdf", {"tip_link": "tool0"}, "parallel_link_joint"),
        (
            "bad_mimic_on_path.urdf",
            {"base_link": "upper_arm_link", "tip_link": "flange_link"},
            "parallel_link_joint",
        ),
        (
            "irb_style_6dof_mimic_gripper.urdf",
            {"tip_link": "gripper_left_inner_finger"},
            "gripper_left_inner_finger_joint",
        ),
    ],
    ids=["palletizer_default", "palletizer_tool0", "palletizer_sub_chain", "gripper_mimic"],
)
def test_mimic_on_path_rejected(file, kwargs, name):
    """A mimic joint between base and tip raises DQFabrikError naming the joint."""
    with pytest.raises(DQFabrikError, match=re.escape(name)):
        Chain.from_urdf(DATA / file, **kwargs)


def test_mimic_fixture_below_mimic_joint_loads():
    """A sub-chain of the palletizer that avoids its mimic joint is fine."""
    chain = Chain.from_urdf(DATA / "bad_mimic_on_path.urdf", base_link="wrist_link")
    assert chain.joint_names == ("flange_rotation_joint",)
    assert chain.tip_link == "tool0"


def test_zero_length_axis_rejected():
    """A zero-length joint axis raises DQFabrikError naming the joint."""
    with pytest.raises(DQFabrikError, match="elbow_pitch_joint"):
        Chain.from_urdf(DATA / "bad_zero_axis.urdf")


@pytest.mark.parametrize(
    "file", ["bad_not_a_urdf.xml", "bad_malformed.urdf", "does_not_exist.urdf"]
)
def test_bad_file_rejected(file):
    """A non-URDF XML file, malformed XML or a missing file raises, naming the file."""
    with pytest.raises(DQFabrikError, match=re.escape(Path(file).stem)):
        Chain.from_urdf(DATA / file)


def test_bad_file_not_urdf_root_rejected(tmp_path):
    """Well-formed XML whose root is not <robot> raises, naming the file."""
    path = tmp_path / "launch_file.urdf"
    path.write_text('<?xml version="1.0"?>\n<launch><node name="x" pkg="y" type="z"/></launch>\n')
    with pytest.raises(DQFabrikError, match="launch_file"):
        Chain.from_urdf(path)


@pytest.mark.parametrize(
    ("file", "kwargs", "name"),
    [
        ("ur_style_6dof_tool0.urdf", {"tip_link": "tool99"}, "tool99"),
        ("ur_style_6dof_tool0.urdf", {"base_link": "no_such_base"}, "no_such_base"),
        (
            "ur_style_6dof_tool0.urdf",
            {"base_link": "no_such_base", "tip_link": "tool0"},
            "no_such_base",
        ),
        (
            "irb_style_6dof_mimic_gripper.urdf",
            {"base_link": "link_5", "tip_link": "link_2"},
            "link_2",
        ),
        (
            "mobile_5dof_mast_two_fingers.urdf",
            {"base_link": "camera_link", "tip_link": "arm_link_3"},
            "arm_link_3",
        ),
    ],
    ids=[
        "tip_missing",
        "base_missing",
        "base_missing_tip_given",
        "tip_above_base",
        "tip_in_other_branch",
    ],
)
def test_bad_links_rejected(file, kwargs, name):
    """A missing base/tip link, or a tip not below the base, raises naming the link."""
    with pytest.raises(DQFabrikError, match=re.escape(name)):
        Chain.from_urdf(DATA / file, **kwargs)


# --------------------------------------------------------------------------------------
# fk input validation
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ur_chain() -> Chain:
    return Chain.from_urdf(DATA / "ur_style_6dof_tool0.urdf")


@pytest.mark.parametrize("n", [0, 5, 7])
def test_fk_wrong_length_raises(ur_chain, n):
    """fk with a q of the wrong length raises ValueError mentioning the shape it got."""
    with pytest.raises(ValueError, match=re.escape(f"({n},)")):
        ur_chain.fk(np.zeros(n))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_fk_non_finite_raises(ur_chain, bad):
    """fk with NaN or +-inf in q raises ValueError mentioning the shape it got."""
    q = np.zeros(6)
    q[3] = bad
    with pytest.raises(ValueError, match=re.escape("(6,)")):
        ur_chain.fk(q)
