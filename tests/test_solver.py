"""FABRIK and CCD: targets made by FK are reached (checked with yourdfpy), limits hold, bad
input is refused, and the edge cases the paper leaves open end cleanly."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError, dq
from tests.helpers import ReferenceFK, joint_samples

ARMS = ["planar3", "puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7"]
FULL_POSE_ARMS = ["puma560", "kuka_kr_z5", "kuka_kr_y5", "ur5", "iiwa7"]
MM, DEG = 1e-3, np.radians(1.0)


def fk_targets(name: str, n: int, seed: int):
    chain = dqfabrik.robots.load(name)
    qs = joint_samples(chain, np.random.default_rng(seed), n)
    return chain, chain.fk(qs)


def check(name, chain, res, targets):
    """Success flags judged by yourdfpy's FK of the returned q, and limits held."""
    assert np.all(np.isfinite(res.q))
    assert np.all(res.q >= chain.lower - 1e-9) and np.all(res.q <= chain.upper + 1e-9)
    pos, ori = ReferenceFK(chain, dqfabrik.robots.path(name)).errors(res.q, targets)
    np.testing.assert_allclose(pos, res.position_error, atol=1e-9)
    if targets.ndim == 3:
        np.testing.assert_allclose(ori, res.orientation_error, atol=1e-6)
    return pos, ori


@pytest.mark.parametrize("name", ARMS)
def test_fabrik_position_only_reaches_99_percent(name):
    """Position-only FABRIK reaches at least 99% of FK targets within 1 mm, limits held."""
    chain, T = fk_targets(name, 200, seed=1)
    res = dqfabrik.solve_batch(chain, T[:, :3, 3])
    pos, _ = check(name, chain, res, T[:, :3, 3])
    assert np.mean(pos < MM) >= 0.99


@pytest.mark.parametrize("name", FULL_POSE_ARMS)
def test_fabrik_full_pose_reaches_95_percent(name):
    """Full-pose FABRIK reaches at least 95% of FK targets within 1 mm and 1 degree."""
    chain, T = fk_targets(name, 100, seed=2)
    res = dqfabrik.solve_batch(chain, T)
    pos, ori = check(name, chain, res, T)
    assert np.mean((pos < MM) & (ori < DEG)) >= 0.95


@pytest.mark.parametrize("name", ARMS)
def test_ccd_position_only_reaches_95_percent(name):
    """Position-only CCD reaches at least 95% of FK targets within 1 mm, limits held."""
    chain, T = fk_targets(name, 100, seed=3)
    res = dqfabrik.solve_batch(chain, T[:, :3, 3], method="ccd")
    pos, _ = check(name, chain, res, T[:, :3, 3])
    assert np.mean(pos < MM) >= 0.95


@pytest.mark.parametrize("name", ["puma560", "iiwa7"])
def test_paper_only_method_still_reaches_targets(name):
    """The paper FABRIK (no refine, Algorithm 2 for orientation) reaches most targets."""
    chain, T = fk_targets(name, 60, seed=4)
    res = dqfabrik.solve_batch(chain, T[:, :3, 3], refine=False, fold_orientation=False)
    pos, _ = check(name, chain, res, T[:, :3, 3])
    assert np.mean(pos < MM) >= 0.95
    res = dqfabrik.solve_batch(chain, T, refine=False, fold_orientation=False)
    pos, ori = check(name, chain, res, T)
    assert np.mean((pos < MM) & (ori < DEG)) >= 0.85


@pytest.mark.parametrize("name", ["kuka_kr_z5", "kuka_kr_y5", "puma560"])
@pytest.mark.parametrize("method", ["fabrik", "ccd"])
def test_figure_7_target_rotated_90_degrees_about_z(name, method):
    """The paper's Figure 7 case: the end effector, turned 90 degrees about z from its home
    orientation at a point below and behind its home position, is reached in position and
    orientation."""
    chain = dqfabrik.robots.load(name)
    home = chain.fk(chain.default_q())
    target = np.eye(4)
    target[:3, :3] = dq.quat_to_matrix(dq.from_axis_angle(np.array([0, 0, 1.0]), np.pi / 2))
    target[:3, :3] = target[:3, :3] @ home[:3, :3]
    target[:3, 3] = home[:3, 3] * [0.8, 1.0, 0.8]
    res = dqfabrik.solve(chain, target, method=method)
    pos, ori = ReferenceFK(chain, dqfabrik.robots.path(name)).errors(res.q[None], target[None])
    assert res.converged
    assert pos[0] < MM and ori[0] < DEG


def test_single_solve_is_a_batch_of_one():
    """solve() and solve_batch() on one target give the same answer."""
    chain, T = fk_targets("ur5", 1, seed=5)
    one = dqfabrik.solve(chain, T[0])
    batch = dqfabrik.solve_batch(chain, T)
    np.testing.assert_allclose(one.q, batch.q[0], atol=1e-12)
    assert one.iterations == batch.iterations[0]


def test_target_already_reached_takes_zero_iterations():
    """Starting on the target costs no iteration, for both methods."""
    chain = dqfabrik.robots.load("puma560")
    q0 = chain.default_q() + 0.2
    for method in ("fabrik", "ccd"):
        res = dqfabrik.solve(chain, chain.fk(q0), method=method, q0=q0, trace=True)
        assert res.iterations == 0 and res.converged
        assert len(res.trace) == 1 and res.trace.stage[0] == "start"
        np.testing.assert_allclose(res.q, q0, atol=1e-12)


@pytest.mark.parametrize("method", ["fabrik", "ccd"])
@pytest.mark.parametrize("kw", [{}, {"refine": False, "fold_orientation": False}])
def test_trace_is_well_formed(method, kw):
    """Traces are stacked arrays of one length; FABRIK has forward (NaN q) and backward rows;
    configuration rows match FK of their q; the answer row's errors are the result's."""
    chain, T = fk_targets("kuka_kr_y5", 1, seed=6)
    res = dqfabrik.solve(chain, T[0], method=method, trace=True, **kw)
    tr = res.trace
    S = len(tr)
    assert S >= 2
    assert tr.frames.shape == (S, chain.dof + 1, 8)
    for arr in (tr.iteration, tr.stage, tr.attempt, tr.position_error, tr.orientation_error):
        assert arr.shape == (S,)
    assert tr.q.shape == (S, chain.dof)
    assert np.all(np.diff(tr.iteration) >= 0)
    assert tr.position_error[tr.answer] == pytest.approx(res.position_error, abs=1e-12)
    assert tr.orientation_error[tr.answer] == pytest.approx(res.orientation_error, abs=1e-9)
    if res.converged:
        assert tr.answer == S - 1
    np.testing.assert_allclose(np.linalg.norm(tr.frames[..., :4], axis=-1), 1.0, atol=1e-9)
    configs = ~np.isnan(tr.q).any(axis=1)
    np.testing.assert_allclose(
        chain.frames(tr.q[configs])[..., -1, :4] ** 2,
        tr.frames[configs][..., -1, :4] ** 2,
        atol=1e-9,
    )
    stages = set(tr.stage.tolist())
    if method == "fabrik":
        fwd, bwd = ("forward", "backward") if kw else ("forward-pose", "backward-pose")
        assert {fwd, bwd} <= stages
        assert np.all(np.isnan(tr.q[tr.stage == fwd]))
        assert np.all(configs[tr.stage == bwd])
        if kw:
            assert "orientation" in stages and "refine" not in stages
    else:
        assert "sweep" in stages and "forward" not in stages


def test_forward_stage_hangs_the_chain_from_the_target():
    """After a full-pose forward stage the tip is on the target and the base has moved."""
    chain, T = fk_targets("puma560", 1, seed=7)
    res = dqfabrik.solve(chain, T[0], trace=True, refine=False)
    fwd = res.trace.frames[res.trace.stage == "forward-pose"][0]
    np.testing.assert_allclose(dq.to_matrix(fwd[-1]), T[0], atol=1e-9)
    start = res.trace.frames[0]
    assert np.linalg.norm(dq.translation(fwd[0]) - dq.translation(start[0])) > 1e-3
    # The trace's base pose places the hanging chain: base (.) FK(q) is the forward row, for
    # the joint angles of the backward stage that follows it (which starts from them).
    row = int(np.flatnonzero(res.trace.stage == "forward-pose")[0])
    base = res.trace.base[row]
    assert np.linalg.norm(dq.translation(base)) > 1e-3
    np.testing.assert_array_equal(res.trace.base[res.trace.stage != "forward-pose"][:, 0], 1.0)
    links = chain.link_poses(fwd, base)
    np.testing.assert_allclose(links[0], base, atol=1e-12)  # the base link rides along


def test_no_trigonometry_inside_the_iterations(monkeypatch):
    """FABRIK, CCD and refine iterations call no trigonometric function (the paper's claim):
    the plain-Python kernel runs them with every trigonometric function of ``math`` removed
    from the kernel's modules (the start pose and the reported angles may use them)."""
    import math
    import types

    from dqfabrik.kernel import algebra, ccd, driver, fabrik, joints, refine, trace

    modules = (algebra, ccd, fabrik, joints, refine, trace)
    trig = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "hypot")
    no_trig = types.SimpleNamespace(
        **{k: getattr(math, k) for k in dir(math) if not k.startswith("_") and k not in trig}
    )

    def guard(fn):
        def wrapped(*args):
            with monkeypatch.context() as m:
                for mod in modules:
                    if hasattr(mod, "math"):
                        m.setattr(mod, "math", no_trig)
                return fn(*args)

        return wrapped

    calls = {}
    for name in ("fabrik_iteration", "ccd_sweep", "refine_step"):
        inner = guard(getattr(driver, name))

        def counted(*args, _inner=inner, _name=name):
            calls[_name] = calls.get(_name, 0) + 1
            return _inner(*args)

        monkeypatch.setattr(driver, name, counted)
    chain, T = fk_targets("iiwa7", 3, seed=8)
    for kw in ({}, {"method": "ccd"}, {"fold_orientation": False}):
        res = dqfabrik.solve_batch(chain, T, compiled=False, **kw)
        assert res.iterations.sum() > 0
    assert set(calls) == {"fabrik_iteration", "ccd_sweep", "refine_step"}


@pytest.mark.parametrize("method", ["fabrik", "ccd"])
def test_unreachable_target_ends_cleanly(method):
    """A target beyond reach: finite errors, converged False, limits held, tip pointing at it."""
    chain = dqfabrik.robots.load("ur5")
    far = np.array([3.0, 1.0, 0.5])
    res = dqfabrik.solve(chain, far, method=method, trace=True)
    assert not res.converged
    assert np.isfinite(res.position_error) and np.all(np.isfinite(res.q))
    assert np.all(np.isfinite(res.trace.frames))
    assert res.position_error > np.linalg.norm(far) - chain.reach - 1e-6
    assert np.all(res.q >= chain.lower) and np.all(res.q <= chain.upper)
    # As close as the arm gets: near its full reach from the shoulder, toward the target.
    assert res.position_error < np.linalg.norm(far) - 0.5 * chain.reach


@pytest.mark.parametrize("method", ["fabrik", "ccd"])
@pytest.mark.parametrize("name", ["puma560", "iiwa7", "scara"])
def test_target_on_the_base_and_stretched_arm(method, name):
    """A target at the base origin and a fully stretched pose: no NaN, no exception."""
    chain = dqfabrik.robots.load(name)
    res = dqfabrik.solve(chain, np.zeros(3), method=method, trace=True)
    assert np.isfinite(res.position_error) and np.all(np.isfinite(res.trace.frames))
    assert res.converged == (res.position_error <= 1e-3)
    stretched = chain.fk(np.clip(np.zeros(chain.dof), chain.lower, chain.upper))
    res = dqfabrik.solve(chain, stretched, method=method, q0=chain.default_q())
    assert res.converged and res.iterations == 0
    res = dqfabrik.solve(chain, stretched[:3, 3] * 1.0001, method=method)
    assert np.isfinite(res.position_error)


def test_limits_off_may_leave_the_range_but_on_never_does():
    """With limits=False the solver may use angles outside the range; with limits=True never."""
    chain, T = fk_targets("puma560", 40, seed=9)
    on = dqfabrik.solve_batch(chain, T[:, :3, 3], limits=True)
    assert np.all(on.q >= chain.lower - 1e-12) and np.all(on.q <= chain.upper + 1e-12)
    off = dqfabrik.solve_batch(chain, T[:, :3, 3], limits=False)
    assert np.all(np.isfinite(off.q))
    assert off.converged.mean() >= 0.95


@pytest.mark.parametrize(
    "target, match",
    [
        (np.array([0.1, np.nan, 0.2]), "NaN"),
        (np.array([0.1, 0.2]), r"got shape \(2,\)"),
        (np.eye(3), r"got shape \(3, 3\)"),
        (2 * np.eye(4), "rigid transform"),
        (np.ones(8), "unit dual quaternion"),
        (np.full((4, 4), np.inf), "NaN or inf"),
    ],
)
def test_bad_targets_are_refused(target, match):
    """Non-finite targets and wrong shapes raise DQFabrikError saying what they got."""
    chain = dqfabrik.robots.load("puma560")
    with pytest.raises(DQFabrikError, match=match):
        dqfabrik.solve(chain, target)


def test_bad_options_and_q0_are_refused():
    """A q0 of the wrong length or outside the limits, and bad options, raise clearly."""
    chain = dqfabrik.robots.load("puma560")
    t = np.array([0.3, 0.2, 0.8])
    with pytest.raises(DQFabrikError, match=r"shape \(5,\)"):
        dqfabrik.solve(chain, t, q0=np.zeros(5))
    with pytest.raises(DQFabrikError, match="outside the joint limits at joint 'joint_2'"):
        dqfabrik.solve(chain, t, q0=np.array([0, 5.0, 0, 0, 0, 0]))
    with pytest.raises(DQFabrikError, match="NaN"):
        dqfabrik.solve(chain, t, q0=np.array([0, np.nan, 0, 0, 0, 0]))
    with pytest.raises(DQFabrikError, match="method"):
        dqfabrik.solve(chain, t, method="jacobian")
    with pytest.raises(DQFabrikError, match="tol"):
        dqfabrik.solve(chain, t, tol=0)
    with pytest.raises(DQFabrikError, match=r"\(N, 4, 4\), \(N, 8\) or \(N, 3\)"):
        dqfabrik.solve_batch(chain, t)
    with pytest.raises(DQFabrikError, match=r"q0 must have shape"):
        dqfabrik.solve_batch(chain, np.tile(t, (3, 1)), q0=np.zeros((2, 6)))
    res = dqfabrik.solve(chain, t, q0=np.array([0, 5.0, 0, 0, 0, 0]), limits=False)
    assert np.isfinite(res.position_error)


def test_position_targets_report_no_orientation_error():
    """A (3,) target has no orientation: its orientation error is 0, in the result and trace;
    a (4, 4) target solved with orientation=False still reports the true angle."""
    chain, T = fk_targets("ur5", 1, seed=12)
    res = dqfabrik.solve(chain, T[0, :3, 3], trace=True)
    assert res.orientation_error == 0 and np.all(res.trace.orientation_error == 0)
    res = dqfabrik.solve(chain, T[0], orientation=False, q0=chain.default_q() + 0.5)
    _, ori = ReferenceFK(chain, dqfabrik.robots.path("ur5")).errors(res.q[None], T[:1])
    assert res.orientation_error == pytest.approx(ori[0], abs=1e-6)


def test_dual_quaternion_target_equals_matrix_target():
    """An (8,) unit DQ target means the same as its (4, 4) matrix."""
    chain, T = fk_targets("ur5", 1, seed=10)
    a = dqfabrik.solve(chain, T[0])
    b = dqfabrik.solve(chain, dq.from_matrix(T[0]))
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_restarts_are_seeded():
    """The same seed gives the same answer; attempts and iterations add up over restarts."""
    chain, T = fk_targets("iiwa7", 30, seed=11)
    a = dqfabrik.solve_batch(chain, T, seed=3)
    b = dqfabrik.solve_batch(chain, T, seed=3)
    np.testing.assert_array_equal(a.q, b.q)
    assert np.all(a.attempts >= 1) and np.all(a.iterations >= 0)


@pytest.mark.parametrize("name", ["puma560", "kuka_kr_z5", "kuka_kr_y5"])
def test_joints_grouped_by_direction_of_rotation_as_the_paper_does(name):
    """PUMA and KUKA: joint 1 alone (z), joints 2 and 3 together (y), the wrist on its own;
    the paper's method positions with joints 1-3 in two groups and orients with 4-6."""
    from dqfabrik.kernel.tables import axis_groups, tables_for, wrist_joints

    chain = dqfabrik.robots.load(name)
    assert axis_groups(chain) == [[0], [1, 2], [3], [4], [5]]
    tb = tables_for(chain, limits=True, paper_passes=True)
    passes = [list(p[1 : 1 + p[0]]) for p in tb.passes]
    assert passes == [[0], [1, 2]] and wrist_joints(chain) == [3, 4, 5]
    assert axis_groups(dqfabrik.robots.load("planar3")) == [[0, 1, 2]]


@pytest.mark.parametrize("seed", [100, 103, 112])
def test_random_arms_are_solved(tmp_path, seed):
    """Arms of random geometry (random rpy, axes, limits, fixed joints, branches; see
    test_urdf_random) are solved like the shipped ones: position and full pose, by yourdfpy."""
    from dqfabrik import Chain
    from tests.test_urdf_random import random_arm

    rng = np.random.default_rng(seed)
    text, _, _ = random_arm(rng, dof=int(rng.integers(5, 8)))
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    chain = Chain.from_urdf(path)
    T = chain.fk(joint_samples(chain, rng, 40))
    ref = ReferenceFK(chain, path)
    pos, _ = ref.errors(dqfabrik.solve_batch(chain, T[:, :3, 3]).q, T[:, :3, 3])
    assert np.mean(pos < MM) >= 0.95
    res = dqfabrik.solve_batch(chain, T)
    assert np.all(res.q >= chain.lower - 1e-9) and np.all(res.q <= chain.upper + 1e-9)
    pos, ori = ref.errors(res.q, T)
    assert np.mean((pos < MM) & (ori < DEG)) >= 0.95


def test_trace_holds_every_attempt():
    """A solve that restarts keeps every attempt's rows: the trace's last iteration is the
    result's count, each attempt begins with a start or restart row, and the answer row is
    the result."""
    chain, T = fk_targets("puma560", 4, seed=3)
    res = dqfabrik.solve(chain, T[3, :3, 3], trace=True)
    tr = res.trace
    assert res.attempts >= 2
    assert tr.iteration[-1] == res.iterations
    assert sorted(set(tr.attempt.tolist())) == list(range(res.attempts))
    firsts = [int(np.flatnonzero(tr.attempt == a)[0]) for a in range(res.attempts)]
    assert [tr.stage[i] for i in firsts] == ["start"] + ["restart"] * (res.attempts - 1)
    np.testing.assert_allclose(tr.q[tr.answer], res.q, atol=1e-9)


def test_restarts_depend_on_seed_and_target_only():
    """solve_batch(targets)[i] is solve(targets[i]) for every i, restarting targets included:
    a target's restarts do not depend on the rest of the batch."""
    chain, T = fk_targets("puma560", 12, seed=3)
    P = T[:, :3, 3]
    batch = dqfabrik.solve_batch(chain, P, seed=4)
    assert np.any(batch.attempts > 1)
    part = dqfabrik.solve_batch(chain, P[::-1][:5], seed=4)
    for i in range(len(P)):
        one = dqfabrik.solve(chain, P[i], seed=4)
        assert one.iterations == batch.iterations[i] and one.attempts == batch.attempts[i]
        np.testing.assert_allclose(one.q, batch.q[i], atol=1e-12)
    np.testing.assert_allclose(part.q, batch.q[::-1][:5], atol=1e-12)
    other = dqfabrik.solve_batch(chain, P, seed=5)
    restarted = (batch.attempts > 1) & (other.attempts > 1)
    assert not np.allclose(other.q[restarted], batch.q[restarted])


def test_options_hash_by_value_and_travel_between_processes():
    """Equal options are one key (a solve looks its setup up by them), whatever made them; a
    pickled copy is equal and hashes again where it lands (a string's hash differs between
    processes, so a cached hash must not travel); the seed is no part of the solver's key."""
    import pickle
    import subprocess
    import sys

    a = dqfabrik.Options(method="ccd", tol=2e-3)
    b = dqfabrik.DEFAULT.replace(method="ccd", tol=2e-3)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != a.replace(tol=3e-3)
    copy = pickle.loads(pickle.dumps(a))
    assert copy == a and hash(copy) == hash(a)
    code = (
        "import pickle, sys, dqfabrik; o = pickle.loads(sys.stdin.buffer.read()); "
        "print(hash(o) == hash(dqfabrik.Options(method='ccd', tol=2e-3)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], input=pickle.dumps(a), capture_output=True, check=True
    )
    assert out.stdout.strip() == b"True"
    assert a.replace(seed=7).solver_key == a.solver_key == a
