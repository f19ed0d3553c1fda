"""The paper's other families (issue 17): the Jacobian methods and original point FABRIK.

Checked against yourdfpy's forward kinematics (an FK that shares no code with dqfabrik) and
the invariants the methods promise; the rates are those of the README's table.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from dqfabrik import Method, Stage, dq
from dqfabrik.bench.verify import UrdfFK
from dqfabrik.kernel import trace as ktrace
from dqfabrik.points import joint_mismatch
from tests.helpers import ReferenceFK, joint_samples

ARMS = ["puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7"]
JACOBIAN = ["dls", "pseudo-inverse", "jacobian-transpose"]
# Success over 20 FK targets (1 mm; pose also 1 degree), at least: the README's rates on 300
# targets per arm, less a margin for the smaller sample.
FLOOR = {
    ("dls", "position"): 0.95,
    ("dls", "pose"): 0.95,
    ("pseudo-inverse", "position"): 0.95,
    ("pseudo-inverse", "pose"): 0.9,
    ("jacobian-transpose", "position"): 0.8,
    ("jacobian-transpose", "pose"): 0.4,
}


def test_stage_and_method_codes_agree_with_the_kernel():
    """The kernel's stage and method codes are the enums' positions."""
    names = ["START", "FORWARD", "BACKWARD", "ORIENTATION", "FORWARD_POSE", "BACKWARD_POSE",
             "SWEEP", "REFINE", "RESTART", "STEP"]  # fmt: skip
    for name in names:
        assert getattr(ktrace, name) == Stage[name].code
    from dqfabrik.kernel import driver

    for m in Method:
        assert getattr(driver, m.name) == m.code


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("method", JACOBIAN)
@pytest.mark.parametrize("kind", ["position", "pose"])
def test_jacobian_methods_reach_fk_targets(name, method, kind):
    """Each Jacobian method reaches FK targets of every shipped 6- and 7-DOF arm at the
    README's rate, judged by yourdfpy, with every joint inside its limits."""
    chain = dqfabrik.robots.load(name)
    qs = joint_samples(chain, np.random.default_rng(21), 20)
    poses = chain.fk(qs)
    targets = poses if kind == "pose" else poses[:, :3, 3].copy()
    res = dqfabrik.solve_batch(chain, targets, method=method)
    check = UrdfFK(dqfabrik.robots.path(name), chain).check(
        res.q, targets, tol=1.001e-3, orientation_tol=np.radians(1.0) if kind == "pose" else None
    )
    assert check.success.mean() >= FLOOR[method, kind]
    np.testing.assert_array_equal(check.success[res.converged], True)  # its claims hold
    assert np.all(res.q >= chain.lower - 1e-9) and np.all(res.q <= chain.upper + 1e-9)


def test_a_jacobian_trace_has_a_row_per_step_and_dls_shows_its_damping():
    """One "step" row per iteration; the DLS rows carry their damping, the others NaN."""
    chain = dqfabrik.robots.load("ur5")
    target = chain.fk(joint_samples(chain, np.random.default_rng(2), 1)[0])
    for method in JACOBIAN:
        res = dqfabrik.solve(chain, target, method=method, trace=True, refine=True)
        tr = res.trace
        steps = tr.stage == Stage.STEP.value
        assert set(tr.stage) <= {"start", "step", "restart"}  # refine is no part of them
        assert steps.sum() == res.iterations
        damped = np.isfinite(tr.damping)
        if method == "dls":
            np.testing.assert_array_equal(damped, steps)
            assert np.all(tr.damping[steps] > 0)
            # A row shows the damping its own step used: the first step's is the first one.
            from dqfabrik.kernel.tables import REFINE_DAMPING

            assert tr.damping[np.flatnonzero(steps)[0]] == REFINE_DAMPING
        else:
            assert not damped.any()


# ---------------------------------------------------------------------------- point FABRIK


@pytest.mark.parametrize("name", ["scara", "planar3", "puma560", "ur5", "iiwa7"])
def test_point_fabrik_keeps_the_link_lengths_and_meets_reachable_targets(name):
    """Every iteration keeps every link's length to 1e-9; reachable targets are met."""
    chain = dqfabrik.robots.load(name)
    qs = joint_samples(chain, np.random.default_rng(3), 10)
    for q in qs:
        target = dq.translation(chain.frames(q)[-1])
        res = dqfabrik.point_fabrik(chain, target, tol=1e-4)
        lengths = np.linalg.norm(np.diff(res.trace, axis=1), axis=2)
        np.testing.assert_allclose(lengths, np.broadcast_to(res.lengths, lengths.shape),
                                   atol=1e-9)  # fmt: skip
        np.testing.assert_allclose(
            res.trace[:, 0], res.trace[:1, 0].repeat(len(res.trace), 0), atol=1e-12
        )  # fmt: skip  (the base stays)
        assert res.converged, (name, res.position_error)
        np.testing.assert_allclose(res.points[-1], target, atol=1e-4)


def test_point_fabrik_stretches_toward_an_unreachable_target():
    """Beyond the summed lengths, every point lies on the line from the base to the target."""
    chain = dqfabrik.robots.load("puma560")
    res = dqfabrik.point_fabrik(chain, np.array([5.0, 0.0, 0.5]))
    assert not res.converged and res.iterations == 1
    d = res.points - res.points[0]
    line = np.array([5.0, 0.0, 0.5]) - res.points[0]
    np.testing.assert_allclose(np.cross(d, line), 0.0, atol=1e-9)


def test_joint_mismatch_is_zero_for_a_turn_the_joint_can_make():
    """A point chain made by turning one joint of the arm asks nothing of the other joints,
    and of that joint a turn about its own axis (axis angle 0, the turn it made)."""
    chain = dqfabrik.robots.load("scara")
    q = chain.default_q()
    q2 = q.copy()
    q2[1] += 0.4
    points = dq.translation(chain.frames(q2))
    m = joint_mismatch(chain, q, points)
    assert abs(m.axis_angle[1]) < 1e-9 and abs(m.reachable_turn[1] - 0.4) < 1e-9
    assert abs(m.needed_q[1] - q2[1]) < 1e-9 and m.over_limit[1] == 0
    others = np.arange(chain.dof) != 1
    np.testing.assert_allclose(m.turn[others], 0.0, atol=1e-9)
    np.testing.assert_allclose(m.needed_q[others], q[others], atol=1e-9)
    assert m.tip_gap < 1e-9


def test_joint_mismatch_fits_a_planar_arm_exactly():
    """A planar arm's joints can make any of its point chains: fitted base first, the joints
    land on the angles that made the points (checked by yourdfpy's FK of them)."""
    chain = dqfabrik.robots.load("planar3")
    rng = np.random.default_rng(5)
    fk = ReferenceFK(chain, dqfabrik.robots.path("planar3"))
    for q2 in joint_samples(chain, rng, 20):
        points = dq.translation(chain.frames(q2))
        m = joint_mismatch(chain, chain.default_q(), points)
        turned = np.isfinite(m.axis_angle)
        np.testing.assert_allclose(m.axis_angle[turned], 0.0, atol=1e-7)
        tip = fk.tip(m.fitted_q)
        np.testing.assert_allclose(tip[:3, 3], points[-1], atol=1e-9)
        assert m.tip_gap < 1e-9 and not m.over_limit.any()


def test_joint_mismatch_refuses_points_of_the_wrong_shape():
    chain = dqfabrik.robots.load("scara")
    with pytest.raises(dqfabrik.DQFabrikError, match="points"):
        joint_mismatch(chain, chain.default_q(), np.zeros((2, 3)))


def test_joint_mismatch_names_the_axis_a_puma_shoulder_cannot_turn_about():
    """On the PUMA, point FABRIK's first iteration asks joint 1 (about z) to tip its link,
    which lies on its axis: 90 degrees from anything it can do."""
    chain = dqfabrik.robots.load("puma560")
    target = dq.translation(chain.frames(chain.default_q() + 0.5)[-1])
    res = dqfabrik.point_fabrik(chain, target)
    m = joint_mismatch(chain, chain.default_q(), res.trace[1])
    assert np.isclose(np.degrees(m.axis_angle[0]), 90.0, atol=1e-6)


# ---------------------------------------------------------------------------- closed form


def test_closed_form_solutions_reach_the_target_on_puma560():
    """Every closed-form solution's forward kinematics (yourdfpy's) equals the target to 1e-9,
    every one is inside the limits, and the joint vector the target was made from is one."""
    from dqfabrik.closed_form import closed_form
    from tests.helpers import ROOT, ReferenceFK

    chain = dqfabrik.robots.load("puma560")
    ref = ReferenceFK(chain, ROOT / "robots" / "puma560.urdf")
    counts = []
    for q in joint_samples(chain, np.random.default_rng(9), 12):
        target = chain.fk(q)
        sols = closed_form(chain, target)
        counts.append(len(sols))
        assert len(sols) >= 1
        for s in sols:
            np.testing.assert_allclose(ref.tip(s), target, atol=1e-9)
        assert np.all(sols >= chain.lower - 1e-9) and np.all(sols <= chain.upper + 1e-9)
        assert np.min(np.abs(sols - q).max(axis=1)) < 1e-9
    assert max(counts) > 2  # several configurations (elbow, shoulder, wrist flips)


def test_closed_form_says_why_an_arm_has_none():
    """Arms without a shoulder point and a spherical wrist get the reason, not a guess."""
    from dqfabrik.closed_form import NoClosedForm, closed_form, closed_form_reason

    reasons = {n: closed_form_reason(dqfabrik.robots.load(n)) for n in dqfabrik.robots.names()}
    assert reasons["puma560"] is None
    assert "first two axes do not meet (25 mm apart)" in reasons["kuka_kr_z5"]
    assert "last three axes do not meet in one point" in reasons["ur5"]
    assert "has 7" in reasons["iiwa7"] and "redundant" in reasons["iiwa7"]
    with pytest.raises(NoClosedForm, match="no spherical wrist"):
        ur5 = dqfabrik.robots.load("ur5")
        closed_form(ur5, ur5.fk(ur5.default_q()))


def test_an_unreachable_target_has_no_closed_form_solution():
    """A target beyond the arm's reach gives no solution (an empty array), not a wrong one."""
    from dqfabrik.closed_form import closed_form

    chain = dqfabrik.robots.load("puma560")
    target = np.eye(4)
    target[:3, 3] = [3.0, 0.0, 0.5]
    assert closed_form(chain, target).shape == (0, 6)
