"""The compiled path (numba, dqfabrik._jit) against the numpy reference, target by target.

One pytest run covers both paths: every test here calls the numpy reference
(``solver._solve(..., jit=False)``) and the compiled kernels explicitly, so CI's plain
``python -m pytest`` checks the equivalence whatever ``DQFABRIK_JIT`` says.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import zlib

import numpy as np
import pytest

import dqfabrik
from dqfabrik import _fast, _random, solver
from tests.helpers import ROOT, ReferenceFK, joint_samples

ROBOTS = dqfabrik.robots.names()
DEFAULTS = dict(
    q0=None,
    trace=False,
    seed=0,
    orientation=True,
    limits=True,
    tol=1e-3,
    orientation_tol=1e-3,
    max_iter=None,
    refine=True,
    fold_orientation=True,
    method="fabrik",
)
MODES = {
    "default": {},
    "paper": {"refine": False, "fold_orientation": False},
}


@pytest.fixture(scope="module", autouse=True)
def compiled():
    """Compile (or load from cache) once, blocking; these tests need the kernels."""
    if not _fast.enabled():
        pytest.skip("DQFABRIK_JIT=0")
    assert dqfabrik.warmup(), f"compile failed: {_fast._error!r}"


def reference(chain, target, **kw):
    """The numpy path's answer and trace for one target."""
    opts = DEFAULTS | kw
    res, tr = solver._solve(chain, target, batch=False, jit=False, **opts)
    return res[0], tr


def compiled_solve(chain, target, **kw):
    res = dqfabrik.solve(chain, target, **kw)
    assert _fast.last_path == "compiled"
    return res


def targets_for(name: str, n: int, seed: int):
    """``n`` FK targets inside the limits, then one pulled toward the shoulder (near the base)
    and one pushed out of reach (one attempt), both in the plane of a planar arm: (4, 4) poses.

    Targets whose best answers tie exactly (a planar arm asked for a point off its plane: every
    in-plane solution is as far) are left out: there rounding noise picks the answer in either
    path, and the two cannot agree beyond the tie.
    """
    chain = dqfabrik.robots.load(name)
    T = chain.fk(joint_samples(chain, np.random.default_rng(seed), n + 1))
    shoulder = dqfabrik.dq.translation(chain.offsets[0])
    v = T[-1, :3, 3] - shoulder
    near, far = T[-1].copy(), T[-1].copy()
    near[:3, 3] = shoulder + 0.3 * v
    far[:3, 3] = shoulder + 1.5 * chain.reach * v / np.linalg.norm(v)
    return chain, np.concatenate([T[:-1], near[None], far[None]])


def assert_same(a, b, ctx):
    assert a.iterations == b.iterations, ctx
    assert a.attempts == b.attempts, ctx
    assert a.converged == b.converged, ctx
    np.testing.assert_allclose(a.q, b.q, atol=1e-9, rtol=0, err_msg=ctx)
    np.testing.assert_array_equal(a.limited, b.limited, err_msg=ctx)
    assert abs(a.position_error - b.position_error) <= 1e-9, ctx
    assert abs(a.orientation_error - b.orientation_error) <= 1e-7, ctx


def assert_same_trace(ta, tb, ctx):
    assert len(ta) == len(tb), ctx
    np.testing.assert_array_equal(ta.stage, tb.stage, err_msg=ctx)
    np.testing.assert_array_equal(ta.iteration, tb.iteration, err_msg=ctx)
    np.testing.assert_array_equal(ta.attempt, tb.attempt, err_msg=ctx)
    assert ta.answer == tb.answer, ctx
    np.testing.assert_allclose(ta.frames, tb.frames, atol=1e-9, rtol=0, err_msg=ctx)
    np.testing.assert_allclose(ta.base, tb.base, atol=1e-9, rtol=0, err_msg=ctx)
    np.testing.assert_allclose(ta.q, tb.q, atol=1e-9, rtol=0, err_msg=ctx)
    np.testing.assert_allclose(ta.position_error, tb.position_error, atol=1e-9, err_msg=ctx)
    np.testing.assert_allclose(ta.orientation_error, tb.orientation_error, atol=1e-7, err_msg=ctx)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("method", ["fabrik", "ccd"])
def test_compiled_equals_numpy_target_by_target(name, method):
    """Every shipped robot, position and full pose, limits on and off, default and paper
    mode, traced: same iterations, attempts, convergence, q (1e-9 rad) and trace rows (stages,
    iterations, attempts, answer row; frames, q and errors within 1e-9) on FK targets.

    The near-base and out-of-reach targets (``targets_for``) are ill-conditioned on purpose
    (folded or fully stretched arms, refine phases stuck far from the target, ties between
    equally good answers): there the two paths must take the same decisions (iterations,
    attempts, convergence, stages) and end equally close, and rounding may move the joints
    apart by more than 1e-9.
    """
    chain, T = targets_for(name, 3, seed=zlib.crc32(f"{name} {method}".encode()) % 1000)
    for mode, opts in MODES.items():
        if method == "ccd" and mode == "paper":
            opts = {"refine": False}
        for limits in (True, False):
            for kind in ("position", "pose"):
                for i, t in enumerate(T):
                    target = t[:3, 3].copy() if kind == "position" else t
                    kw = dict(method=method, limits=limits, trace=True, **opts)
                    ctx = f"{name} {method} {mode} limits={limits} {kind} target {i}"
                    want, want_tr = reference(chain, target, **kw)
                    got = compiled_solve(chain, target, **kw)
                    if i < len(T) - 2:
                        assert_same(got, want, ctx)
                        assert_same_trace(got.trace, want_tr, ctx)
                    else:
                        assert_same_decisions(got, want, want_tr, ctx)


def assert_same_decisions(a, b, b_trace, ctx):
    assert (a.iterations, a.attempts, a.converged) == (b.iterations, b.attempts, b.converged), ctx
    assert abs(a.position_error - b.position_error) <= 1e-6, ctx
    assert abs(a.orientation_error - b.orientation_error) <= 1e-5, ctx
    np.testing.assert_array_equal(a.trace.stage, b_trace.stage, err_msg=ctx)
    np.testing.assert_array_equal(a.trace.iteration, b_trace.iteration, err_msg=ctx)
    np.testing.assert_array_equal(a.trace.attempt, b_trace.attempt, err_msg=ctx)


@pytest.mark.parametrize("name", ["ur5", "puma560", "iiwa7", "kuka_kr_y5"])
def test_compiled_batch_equals_numpy_batch_and_single_solves(name):
    """solve_batch on the compiled path equals the numpy batch and each target's own solve(),
    restarting targets included."""
    chain = dqfabrik.robots.load(name)
    T = chain.fk(joint_samples(chain, np.random.default_rng(7), 40))
    for targets, kw in ((T[:, :3, 3].copy(), {}), (T, {"method": "ccd"}), (T, {})):
        want, _ = solver._solve(chain, targets, batch=True, jit=False, **(DEFAULTS | kw))
        got = dqfabrik.solve_batch(chain, targets, seed=0, **kw)
        assert _fast.last_path == "compiled"
        np.testing.assert_array_equal(got.iterations, want.iterations)
        np.testing.assert_array_equal(got.attempts, want.attempts)
        np.testing.assert_array_equal(got.converged, want.converged)
        np.testing.assert_allclose(got.q, want.q, atol=1e-9, rtol=0)
        for i in range(len(targets)):
            assert_same(dqfabrik.solve(chain, targets[i], **kw), got[i], f"{name} {kw} {i}")
        # The compiled answers' claims, checked by yourdfpy's FK.
        pos, ori = ReferenceFK(chain, dqfabrik.robots.path(name)).errors(got.q, targets)
        np.testing.assert_allclose(pos, got.position_error, atol=1e-9)
        if targets.ndim == 3:
            np.testing.assert_allclose(ori, got.orientation_error, atol=1e-6)
        assert np.all(got.q >= chain.lower - 1e-9) and np.all(got.q <= chain.upper + 1e-9)
        assert np.mean(got.converged) >= 0.95


def test_batch_with_restarts_equals_single_solves():
    """Targets that restart: their batch answer is their own solve's, on both paths."""
    chain = dqfabrik.robots.load("puma560")
    T = chain.fk(joint_samples(chain, np.random.default_rng(3), 40))[:, :3, 3].copy()
    got = dqfabrik.solve_batch(chain, T, seed=11)
    want, _ = solver._solve(chain, T, batch=True, jit=False, **(DEFAULTS | {"seed": 11}))
    assert np.sum(got.attempts > 1) >= 2
    for i in np.flatnonzero(got.attempts > 1):
        one = dqfabrik.solve(chain, T[i], seed=11)
        ref, _ = reference(chain, T[i], seed=11)
        assert_same(one, got[i], f"target {i}")
        assert_same(ref, want[i], f"target {i}")
        assert_same(one, ref, f"target {i}")


def test_random_streams_are_the_same_bits_on_both_paths():
    """The restart generator: numpy's and numba's give bit-identical keys and samples."""
    from dqfabrik import _jit

    rng = np.random.default_rng(0)
    for m in (3, 8, 16):
        raw = rng.normal(size=(5, m))
        for seed in (0, 1, 2**63 + 5, 2**64 - 1):
            keys = _random.target_keys(seed, raw)
            for i in range(5):
                assert _jit.target_key(np.uint64(seed), raw[i]) == keys[i]
            u = _random.uniforms(keys, np.array([0, 3, 6, 9, 12]), 4)
            for i in range(5):
                for j in range(4):
                    assert _jit.uniform(keys[i], 3 * i + j) == u[i, j]
    assert np.all((u >= 0) & (u < 1))
    # Small batches hash with Python integers, large ones with numpy: the same bits.
    raw = rng.normal(size=(9, 16))
    for seed in (0, 2**64 - 1):
        big = _random.target_keys(seed, raw)
        small = np.concatenate([_random.target_keys(seed, raw[i : i + 1]) for i in range(9)])
        np.testing.assert_array_equal(big, small)


def test_options_the_kernel_does_not_take_fall_back_to_numpy():
    """Arguments of other types (np.bool_, lists) or other modes are answered by numpy."""
    chain = dqfabrik.robots.load("ur5")
    t = np.array([0.3, 0.2, 0.4])
    dqfabrik.solve(chain, t)
    assert _fast.last_path == "compiled"
    dqfabrik.solve(chain, t, limits=np.bool_(True))
    assert _fast.last_path == "numpy"
    dqfabrik.solve(chain, [0.3, 0.2, 0.4])
    assert _fast.last_path == "compiled"
    a = dqfabrik.solve(chain, t, trace="stage")
    assert _fast.last_path == "compiled"
    assert list(a.trace.stage) == list(dqfabrik.solve(chain, t, trace=True).trace.stage)
    for kw in ({"trace": "joint"}, {"method": "ccd", "ccd_order": "base-first"},
               {"method": "ccd", "ccd_aim": "classic"}):  # fmt: skip
        dqfabrik.solve(chain, t, **kw)
        assert _fast.last_path == "numpy", kw
        dqfabrik.solve_batch(chain, t[None], **{k: v for k, v in kw.items() if k != "trace"})
        assert _fast.last_path == ("compiled" if "trace" in kw else "numpy"), kw
    with pytest.raises(dqfabrik.DQFabrikError, match="NaN"):
        dqfabrik.solve(chain, np.array([0.3, np.nan, 0.4]))
    with pytest.raises(dqfabrik.DQFabrikError, match="outside the joint limits"):
        dqfabrik.solve(chain, t, q0=np.full(6, 9.0))


def _run(code: str, **env) -> str:
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        env={**os.environ, **env},
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_no_call_waits_for_a_compile(tmp_path):
    """With an empty numba cache, importing dqfabrik loads no numba, and the first solves are
    answered by the numpy path while the kernels compile in the background."""
    out = _run(
        """
        import sys
        import numpy as np
        import dqfabrik
        from dqfabrik import _fast
        print("numba" in sys.modules)
        chain = dqfabrik.robots.load("ur5")
        res = dqfabrik.solve(chain, np.array([0.3, 0.2, 0.4]), trace=True)
        print(_fast.last_path, _fast.status(), res.converged)
        batch = dqfabrik.solve_batch(chain, np.array([[0.3, 0.2, 0.4]]))
        print(_fast.last_path, _fast.status())
        """,
        NUMBA_CACHE_DIR=str(tmp_path),
    )
    assert out.splitlines() == ["False", "numpy compiling True", "numpy compiling"]


def test_dqfabrik_jit_0_keeps_numpy():
    """DQFABRIK_JIT=0: every call on numpy, numba never imported, warmup() says False."""
    out = _run(
        """
        import sys
        import numpy as np
        import dqfabrik
        from dqfabrik import _fast
        chain = dqfabrik.robots.load("ur5")
        dqfabrik.solve(chain, np.array([0.3, 0.2, 0.4]))
        a = _fast.last_path
        dqfabrik.solve_batch(chain, np.array([[0.3, 0.2, 0.4]]))
        print(a, _fast.last_path, dqfabrik.warmup(), _fast.status(), "numba" in sys.modules)
        """,
        DQFABRIK_JIT="0",
    )
    assert out == "numpy numpy False disabled False"
