"""The kernel against oracles that share no code with it, and its two ways of running.

Oracles: :mod:`dqfabrik.dq` (batched numpy algebra), yourdfpy's forward kinematics, a
brute-force scan of angles for each aim, and the invariants each stage of the paper promises.
The plain-Python and compiled runs of the same call must give the same answer.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dqfabrik
from dqfabrik import dq
from dqfabrik.kernel import algebra, joints
from dqfabrik.kernel.tables import tables_for
from tests.helpers import ROOT, ReferenceFK, assert_dq_close, joint_samples, random_poses

unit = st.floats(-1.0, 1.0, allow_nan=False)


# ------------------------------------------------------------------ algebra against dq.py


def test_scalar_products_and_fk_equal_the_batched_algebra():
    """The kernel's DQ product, translation and FK equal :mod:`dqfabrik.dq`'s and the chain's."""
    rng = np.random.default_rng(0)
    a, b = random_poses(rng, (20,)), random_poses(rng, (20,))
    for x, y in zip(a, b):
        out = np.empty(8)
        algebra.dqmul(x, y, out)
        assert_dq_close(out, dq.mul(x, y), atol=1e-12)
        np.testing.assert_allclose(algebra.translation(x), dq.translation(x), atol=1e-12)
    for name in ("puma560", "iiwa7", "ur5"):
        chain = dqfabrik.robots.load(name)
        for q in joint_samples(chain, rng, 5):
            frames = np.empty((chain.dof + 1, 8))
            algebra.fk(np.exp(0.5j * q), chain.axes, chain.offsets, frames)
            assert_dq_close(frames, chain.frames(q), atol=1e-12)


def test_kernel_fk_equals_yourdfpy():
    """The kernel's tip pose equals yourdfpy's, an FK that shares no code with dqfabrik."""
    chain = dqfabrik.robots.load("kuka_kr_y5")
    ref = ReferenceFK(chain, ROOT / "robots" / "kuka_kr_y5.urdf")
    for q in joint_samples(chain, np.random.default_rng(1), 5):
        frames = np.empty((chain.dof + 1, 8))
        algebra.fk(np.exp(0.5j * q), chain.axes, chain.offsets, frames)
        np.testing.assert_allclose(dq.to_matrix(frames[-1]), ref.tip(q), atol=1e-9)


# ------------------------------------------------------------- each aim, by a brute scan


def _scan_best(origin, axis, src, dst):
    """The angle about the axis line that best carries src onto dst, by scanning."""
    angles = np.linspace(-np.pi, np.pi, 20001)
    p = src - origin
    d = dst - origin
    best, arg = -np.inf, 0.0
    for a in angles:
        rot = dq.quat_to_matrix(np.r_[np.cos(a / 2), np.sin(a / 2) * axis])
        score = np.sum((p @ rot.T) * d)
        if score > best:
            best, arg = score, a
    return arg


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_aim_is_the_best_turn_a_scan_finds(seed, k):
    """:func:`joints.aim` (eq. 24 in least squares) picks the turn a 20,001-angle scan finds."""
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    origin, src, dst = rng.normal(size=3), rng.normal(size=(k, 3)), rng.normal(size=(k, 3))
    h = joints.aim(*origin, *axis, src, dst, 0, k)
    got = 2 * math.atan2(h.imag, h.real)
    want = _scan_best(origin, axis, src, dst)
    assert abs(math.remainder(got - want, 2 * math.pi)) < 2e-3


def test_aim_with_no_information_keeps_the_angle():
    """Points on the axis (a zero-length line vector) give the identity, not noise."""
    src = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -2.0]])
    assert joints.aim(0, 0, 0, 0, 0, 1, src, src[::-1].copy(), 0, 2) == 1


@settings(max_examples=50, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(0.1, 3.0), st.floats(-6.0, 6.0))
def test_clamp_keeps_an_angle_inside_its_limits(mid, half_range, q):
    """A clamped pair's angle lies inside the limits; inside them it is unchanged."""
    chain = dqfabrik.Chain(
        axes=[[0, 0, 1]], offsets=dq.from_translation([[0, 0, 0], [0.1, 0, 0]]),
        lower=[mid - half_range], upper=[mid + half_range],
    )  # fmt: skip
    lim = tables_for(chain, True, False).lim
    out = joints.clamp(complex(math.cos(q / 2), math.sin(q / 2)), 0, lim)
    angle = joints.angle_of(out, 0, 0.0, lim)
    assert mid - half_range - 1e-9 <= angle <= mid + half_range + 1e-9
    if mid - half_range < q < mid + half_range:
        assert abs(math.remainder(angle - q, 2 * math.pi)) < 1e-9


# ---------------------------------------------------------------- the paper's invariants


@pytest.mark.parametrize("name", ["puma560", "kuka_kr_z5", "iiwa7"])
@pytest.mark.parametrize("fold", [False, True])
def test_stage_invariants(name, fold):
    """After eq. (21) the tip is on the target and the base has left its place (forward rows);
    after eq. (28) the base is back in place (backward rows); every configuration row keeps
    every joint inside its limits."""
    chain = dqfabrik.robots.load(name)
    rng = np.random.default_rng(3)
    for q in joint_samples(chain, rng, 4):
        target = chain.fk(q)
        res = dqfabrik.solve(chain, target, trace="joint", refine=False, fold_orientation=fold)
        tr = res.trace
        fwd = np.isin(tr.stage, ["forward", "forward-pose"])
        opening = fwd & (tr.joint == -1)
        tips = dq.translation(tr.frames[opening, -1])
        np.testing.assert_allclose(tips, np.broadcast_to(target[:3, 3], tips.shape), atol=1e-9)
        if fold:  # the whole frame on the target
            assert_dq_close(tr.frames[opening, -1], np.broadcast_to(dq.from_matrix(target),
                            (int(opening.sum()), 8)), atol=1e-9)  # fmt: skip
        back = np.isin(tr.stage, ["backward", "backward-pose"])
        assert back.any()
        np.testing.assert_array_equal(
            tr.base[back], np.broadcast_to(dq.identity(), (back.sum(), 8))
        )
        zero = chain.frames(np.zeros(chain.dof))[0]
        for row in np.flatnonzero(back):  # joint 0's frame sits on the fixed base offset
            np.testing.assert_allclose(dq.translation(tr.frames[row, 0]), dq.translation(zero),
                                       atol=1e-12)  # fmt: skip
        config = ~np.isnan(tr.q[:, 0])
        assert np.all(tr.q[config] >= chain.lower - 1e-9)
        assert np.all(tr.q[config] <= chain.upper + 1e-9)


# ------------------------------------------------------------------- one answer, two runs


def _same(a, b, ctx=""):
    assert a.iterations == b.iterations, ctx
    assert a.attempts == b.attempts, ctx
    assert a.converged == b.converged, ctx
    np.testing.assert_allclose(a.q, b.q, atol=1e-9, err_msg=ctx)
    if a.trace is not None:
        np.testing.assert_array_equal(a.trace.stage, b.trace.stage, err_msg=ctx)
        np.testing.assert_array_equal(a.trace.joint, b.trace.joint, err_msg=ctx)
        assert a.trace.answer == b.trace.answer, ctx


CALLS = [
    ("ur5", {}),
    ("ur5", {"trace": "joint", "refine": False, "fold_orientation": False}),
    ("puma560", {"method": "ccd", "trace": True}),
    ("puma560", {"method": "ccd", "ccd_order": "base-first", "refine": False}),
    ("iiwa7", {"method": "ccd", "ccd_aim": "classic", "trace": "joint"}),
    ("kuka_kr_y5", {"refine": False, "fold_orientation": False, "trace": True}),
    ("scara", {}),
]


@pytest.mark.parametrize("name, kw", CALLS)
def test_plain_python_and_compiled_give_the_same_answer(name, kw):
    """The same call, as plain Python and compiled: the same iterations, attempts, convergence,
    trace stages and joints, and joint angles within 1e-9 rad."""
    chain = dqfabrik.robots.load(name)
    for i, q in enumerate(joint_samples(chain, np.random.default_rng(4), 5)):
        target = chain.fk(q) if chain.dof > 2 else chain.fk(q)[:3, 3]
        plain = dqfabrik.solve(chain, target, compiled=False, seed=i, **kw)
        fast = dqfabrik.solve(chain, target, compiled=True, seed=i, **kw)
        assert not plain.compiled and (fast.compiled or not dqfabrik.kernel.enabled())
        _same(plain, fast, f"{name} {kw} #{i}")


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_a_batch_answers_each_target_as_solve_does(name):
    """``solve_batch(T)[i]`` is ``solve(T[i])``, compiled (in parallel) and plain."""
    chain = dqfabrik.robots.load(name)
    T = chain.fk(joint_samples(chain, np.random.default_rng(5), 40))
    for compiled in (True, False):
        batch = dqfabrik.solve_batch(chain, T, compiled=compiled, seed=7)
        for i in range(0, 40, 7):
            one = dqfabrik.solve(chain, T[i], compiled=compiled, seed=7)
            _same(batch[i], one, f"{name} #{i}")


def test_restarts_depend_on_the_target_only():
    """A target's answer does not depend on the other targets of its batch."""
    chain = dqfabrik.robots.load("puma560")
    T = chain.fk(joint_samples(chain, np.random.default_rng(6), 12))
    whole = dqfabrik.solve_batch(chain, T, refine=False, fold_orientation=False)
    part = dqfabrik.solve_batch(chain, T[5:9], refine=False, fold_orientation=False)
    np.testing.assert_array_equal(whole.iterations[5:9], part.iterations)
    np.testing.assert_array_equal(whole.q[5:9], part.q)


def _python(code: str, **env) -> str:
    import os

    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
        env={**os.environ, **env}, timeout=300,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return run.stdout.strip()


def test_import_does_not_import_numba_and_jit_0_stays_plain():
    """``import dqfabrik`` loads no numba; with ``DQFABRIK_JIT=0`` solves run as plain Python
    and never compile."""
    out = _python(
        "import sys, numpy as np, dqfabrik\n"
        "a = 'numba' in sys.modules\n"
        "c = dqfabrik.robots.load('ur5')\n"
        "r = dqfabrik.solve(c, c.fk(c.default_q() + 0.3))\n"
        "print(a, r.converged, r.compiled, dqfabrik.warmup(), dqfabrik.compile_status()['state'],"
        " 'numba' in sys.modules)",
        DQFABRIK_JIT="0",
    )
    assert out == "False True False False disabled False"
