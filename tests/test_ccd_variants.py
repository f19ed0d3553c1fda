"""CCD's variants: the sweep order (``ccd_order``) and the classic one-line aim (``ccd_aim``)."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError
from dqfabrik.kernel.tables import wrist_joints
from tests.helpers import ReferenceFK, joint_samples

MM = 1e-3
DEG = np.radians(1.0)


def _targets(name: str, n: int, seed: int = 11):
    chain = dqfabrik.robots.load(name)
    return chain, chain.fk(joint_samples(chain, np.random.default_rng(seed), n))


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_base_first_sweeps_from_the_first_joint():
    """ccd_order="base-first": each sweep turns joint 0 first and the last joint last, and
    between rows only that joint moves."""
    chain, T = _targets("puma560", 1)
    tr = dqfabrik.solve(
        chain, T[0, :3, 3], method="ccd", ccd_order="base-first", trace="joint", refine=False
    ).trace
    sweep = np.flatnonzero(tr.stage == "sweep")
    first_sweep = sweep[tr.iteration[sweep] == 1]
    assert tr.joint[first_sweep].tolist() == list(range(chain.dof))
    for k in sweep:
        if tr.joint[k - 1] >= 0 or tr.stage[k - 1] in ("start", "restart"):
            d = _wrap(tr.q[k] - tr.q[k - 1])
            assert np.all(np.abs(np.delete(d, tr.joint[k])) < 1e-9)


@pytest.mark.parametrize("name", ["puma560", "iiwa7"])
@pytest.mark.parametrize("kind", ["position", "pose"])
def test_base_first_reaches_fk_targets(name, kind):
    """Base-first CCD reaches FK targets (checked with yourdfpy), limits held."""
    chain, T = _targets(name, 6)
    targets = T[:, :3, 3] if kind == "position" else T
    res = dqfabrik.solve_batch(chain, targets, method="ccd", ccd_order="base-first")
    assert np.all(res.q >= chain.lower - 1e-9) and np.all(res.q <= chain.upper + 1e-9)
    pos, ori = ReferenceFK(chain, dqfabrik.robots.path(name)).errors(res.q, targets)
    assert np.mean((pos < MM) & (ori < DEG)) >= 5 / 6


def test_base_first_differs_from_tip_first():
    """The sweep order changes the path (SCARA, from the stretched start)."""
    chain = dqfabrik.robots.load("scara")
    target = np.array([0.2, 0.3, 0.3])
    a = dqfabrik.solve(chain, target, method="ccd", trace=True, tol=0.01, refine=False)
    b = dqfabrik.solve(
        chain, target, method="ccd", trace=True, tol=0.01, refine=False, ccd_order="base-first"
    )
    assert a.converged and b.converged
    assert not np.allclose(a.trace.q[1], b.trace.q[1])


def test_classic_aim_is_the_least_squares_aim_for_positions():
    """Without orientation the least-squares aim has one point, so classic CCD is the same
    solver: identical answers and traces."""
    chain, T = _targets("kuka_kr_z5", 4)
    a = dqfabrik.solve_batch(chain, T[:, :3, 3], method="ccd")
    b = dqfabrik.solve_batch(chain, T[:, :3, 3], method="ccd", ccd_aim="classic")
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.iterations, b.iterations)


def test_classic_aim_with_orientation_reaches_poses():
    """Classic CCD on full poses (position joints aim the tip, the wrist aims the tip frame):
    a different path from the least-squares aim that still reaches FK targets (yourdfpy)."""
    chain, T = _targets("puma560", 6)
    ls = dqfabrik.solve(chain, T[0], method="ccd", trace=True, refine=False)
    cl = dqfabrik.solve(chain, T[0], method="ccd", trace=True, refine=False, ccd_aim="classic")
    assert not np.allclose(ls.trace.q[1], cl.trace.q[1])
    assert list(wrist_joints(chain)) == [3, 4, 5]
    res = dqfabrik.solve_batch(chain, T, method="ccd", ccd_aim="classic")
    pos, ori = ReferenceFK(chain, dqfabrik.robots.path("puma560")).errors(res.q, T)
    assert np.mean((pos < MM) & (ori < DEG)) >= 5 / 6


def test_default_ccd_options_are_todays_ccd():
    """Naming the defaults changes nothing."""
    chain, T = _targets("ur5", 3)
    a = dqfabrik.solve_batch(chain, T, method="ccd")
    b = dqfabrik.solve_batch(chain, T, method="ccd", ccd_order="tip-first", ccd_aim="least-squares")
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize(
    "kw,word", [({"ccd_order": "middle"}, "ccd_order"), ({"ccd_aim": "best"}, "ccd_aim")]
)
def test_bad_ccd_options_are_refused(kw, word):
    """An unknown sweep order or aim is a DQFabrikError naming the option."""
    chain, T = _targets("scara", 1)
    with pytest.raises(DQFabrikError, match=word):
        dqfabrik.solve(chain, T[0, :3, 3], method="ccd", **kw)


@pytest.mark.parametrize(
    "kw",
    [
        {"ccd_order": "base-first"},
        {"ccd_aim": "classic"},
        {"ccd_order": "base-first", "ccd_aim": "classic"},
    ],
)
def test_batch_honours_the_ccd_options(kw):
    """solve_batch and solve give the same answers with each CCD option (targets solved
    without a restart): a faster path must not drop the option."""
    chain, T = _targets("kuka_kr_z5", 5, seed=2)
    batch = dqfabrik.solve_batch(chain, T, method="ccd", **kw)
    plain = dqfabrik.solve_batch(chain, T, method="ccd")
    checked = 0
    for i in range(len(T)):
        one = dqfabrik.solve(chain, T[i], method="ccd", trace="joint", **kw)  # numpy only
        if one.attempts == 1 and batch.attempts[i] == 1:
            np.testing.assert_allclose(batch.q[i], one.q, atol=1e-9)
            assert batch.iterations[i] == one.iterations
            checked += 1
    assert checked >= 3
    assert not np.allclose(batch.q, plain.q)  # the option changes the answers
