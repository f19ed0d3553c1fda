"""Motion figures of a solve (dqfabrik.motion) and ``dqfabrik bench motion``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError, cli
from dqfabrik.bench import plots
from dqfabrik.motion import iteration_configurations, motion, summarize_motions
from tests.helpers import DATA, ReferenceFK, joint_samples

HAS_MATPLOTLIB = plots.matplotlib_missing() is None


def _solve(name="puma560", kind="pose", method="fabrik", seed=3, **kw):
    chain = dqfabrik.robots.load(name)
    pose = chain.fk(joint_samples(chain, np.random.default_rng(seed), 1)[0])
    target = pose[:3, 3] if kind == "position" else pose
    return chain, target, dqfabrik.solve(chain, target, method=method, trace=True, **kw)


@pytest.mark.parametrize("method", ["fabrik", "ccd"])
def test_motion_follows_the_configuration_after_each_iteration(method):
    """One configuration per iteration from the start to the answer; the tips are yourdfpy's FK
    of those joints; travel is sum |dq| per iteration, max step the largest |dq|."""
    chain, target, res = _solve(method=method, refine=False, fold_orientation=False)
    m = motion(chain, res.trace, target)
    assert res.attempts == 1
    assert m.iterations == res.iterations
    assert m.iteration.tolist() == list(range(res.iterations + 1))
    np.testing.assert_allclose(m.q[0], chain.default_q())
    np.testing.assert_allclose(m.q[-1], res.q, atol=1e-12)
    ref = ReferenceFK(chain, dqfabrik.robots.path("puma560"))
    np.testing.assert_allclose(m.tip, [ref.tip(q)[:3, 3] for q in m.q], atol=1e-9)
    steps = np.diff(m.q, axis=0)
    np.testing.assert_allclose(m.travel, np.abs(steps).sum(axis=1), atol=1e-12)
    assert m.max_step == pytest.approx(np.abs(steps).max())
    assert m.max_step_joint == int(np.argmax(np.abs(steps).max(axis=0)))
    assert m.direct == pytest.approx(np.abs(m.q[-1] - m.q[0]).sum())
    assert m.total_travel >= m.direct - 1e-12 and m.travel_ratio >= 1 - 1e-12
    # the tip ends within tolerance of the target, so its path is at least the straight line
    assert m.tip_path >= m.straight - 1e-3 - 1e-9
    assert m.straight == pytest.approx(np.linalg.norm(target[:3, 3] - m.tip[0]))


def test_joint_trace_gives_the_same_motion():
    """The motion of a trace="joint" solve is that of its trace=True solve."""
    chain, target, res = _solve("iiwa7", method="ccd")
    joint = dqfabrik.solve(chain, target, method="ccd", trace="joint")
    a, b = motion(chain, res.trace, target), motion(chain, joint.trace, target)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.total_travel == b.total_travel and a.tip_path == b.tip_path


def test_motion_of_a_restarted_solve_is_the_answers_attempt():
    """A solve that restarted: the motion starts at the answer attempt's restart row."""
    chain = dqfabrik.robots.load("puma560")
    T = chain.fk(joint_samples(chain, np.random.default_rng(3), 4))
    res = dqfabrik.solve(chain, T[3, :3, 3], trace=True)
    assert res.attempts >= 2
    tr = res.trace
    rows = iteration_configurations(tr)
    assert np.all(tr.attempt[rows] == tr.attempt[tr.answer])
    assert tr.stage[rows[0]] == "restart" and rows[-1] == tr.answer
    m = motion(chain, tr, T[3, :3, 3])
    assert m.restarted and m.iterations == tr.iteration[tr.answer] - tr.iteration[rows[0]]


def test_continuous_joints_count_the_short_way_round():
    """Continuous joints (no limits) count each change the short way round; limited ones
    (even +-2 pi) the change of their angle."""
    chain = dqfabrik.Chain.from_urdf(DATA / "gen3_style_7dof_continuous.urdf")
    continuous = ~np.isfinite(chain.lower)
    assert continuous.any()
    q = joint_samples(chain, np.random.default_rng(1), 1)[0]
    res = dqfabrik.solve(chain, chain.fk(q)[:3, 3], method="ccd", trace=True)
    m = motion(chain, res.trace, chain.fk(q)[:3, 3])
    raw = np.diff(m.q, axis=0)
    assert np.all(np.abs(m.step[:, continuous]) <= np.pi + 1e-12)
    np.testing.assert_array_equal(m.step[:, ~continuous], raw[:, ~continuous])


def test_start_on_target_has_no_motion():
    """A solve that starts on its target has no iteration and is left out of the summary."""
    chain = dqfabrik.robots.load("scara")
    tip = chain.fk(chain.default_q())[:3, 3]
    res = dqfabrik.solve(chain, tip, trace=True)
    m = motion(chain, res.trace, tip)
    assert m.iterations == 0 and m.max_step == 0 and m.max_step_joint == -1
    assert np.isnan(m.tip_path_ratio)
    s = summarize_motions([m])
    assert s == {"solves": 1, "moving_solves": 0}


def test_bad_motion_input_is_refused():
    """Wrong chain, a non-trace or a malformed target: DQFabrikError naming it."""
    chain, target, res = _solve()
    with pytest.raises(DQFabrikError, match="joints"):
        motion(dqfabrik.robots.load("scara"), res.trace, target)
    with pytest.raises(DQFabrikError, match="trace"):
        motion(chain, None, target)
    with pytest.raises(DQFabrikError, match="target"):
        motion(chain, res.trace, np.zeros(5))


def test_summary_profile_and_ratios():
    """The summary's profile starts with the mean first-iteration travel; ratios are >= 1."""
    chain = dqfabrik.robots.load("kuka_kr_z5")
    T = chain.fk(joint_samples(chain, np.random.default_rng(5), 5))
    ms = [motion(chain, dqfabrik.solve(chain, t, trace=True).trace, t) for t in T]
    s = summarize_motions(ms)
    assert s["moving_solves"] == 5
    assert s["profile_mean_travel_rad"][0] == pytest.approx(
        np.mean([m.travel[0] for m in ms]), abs=1e-5
    )
    assert s["travel_over_direct"]["median"] >= 1 - 1e-9
    assert 0 < s["first_iteration_share"]["mean"] <= 1


def test_bench_motion_runs_on_a_handful_of_targets(tmp_path):
    """'dqfabrik bench motion' on a few targets: every robot, kind and setting has FABRIK's
    and CCD's figures, success judged by yourdfpy; the plot is written."""
    path = tmp_path / "m.json"
    plot_args = ["--plots", str(tmp_path)] if HAS_MATPLOTLIB else ["--no-plots"]
    args = ["bench", "motion", "--targets", "6", "--arm-targets", "2", "--quiet", *plot_args]
    assert cli.main([*args, "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    keys = set(data["rows"])
    assert {"scara/position/paper", "scara/position/default"} <= keys
    for name in ("puma560", "kuka_kr_z5", "ur5", "iiwa7"):
        for kind in ("position", "pose"):
            assert f"{name}/{kind}/paper" in keys and f"{name}/{kind}/default" in keys
    for block in data["rows"].values():
        for method in ("fabrik", "ccd"):
            r = block[method]
            assert 0 <= r["success_rate"] <= 1
            if r["moving_solves"]:
                assert r["total_travel_rad"]["mean"] > 0 and r["max_step_rad"]["mean"] > 0
                assert r["tip_path_over_straight"]["median"] > 0.5
    assert data["rows"]["scara/position/paper"]["fabrik"]["success_rate"] == 1.0
    if HAS_MATPLOTLIB:
        assert (tmp_path / "motion.png").read_bytes()[:4] == b"\x89PNG"
