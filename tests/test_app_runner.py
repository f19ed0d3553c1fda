"""The app's non-viser logic: requests, solves, trace views, plot series, text, worker."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import dqfabrik
from app import runner
from app.runner import LatestWorker, Runner, Settings, SolveRequest, TraceView
from dqfabrik import dq


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


@pytest.fixture(scope="module")
def marks(puma) -> dict[str, np.ndarray]:
    return runner.presets(puma)


@pytest.fixture(scope="module")
def far_solve(puma, marks) -> dict[str, runner.Solved]:
    """FABRIK and CCD from the initial pose to the far preset."""
    req = SolveRequest(marks["far"], Settings(compare=True, continuity=False))
    return Runner(puma).solve(req)


def _view(chain, solved, method="fabrik", settings=None) -> TraceView:
    return TraceView.build(chain, solved[method].result.trace, method, settings)


# ------------------------------------------------------------------------ poses, requests


def test_rpy_round_trip_and_matches_viser():
    """rpy -> quaternion -> rpy is the identity and agrees with viser's SO3.from_rpy_radians."""
    import viser.transforms as vtf

    rng = np.random.default_rng(0)
    for rpy in rng.uniform([-170, -80, -170], [170, 80, 170], size=(20, 3)):
        q = runner.rpy_to_wxyz(rpy)
        np.testing.assert_allclose(runner.wxyz_to_rpy(q), rpy, atol=1e-9)
        ref = vtf.SO3.from_rpy_radians(*np.radians(rpy)).wxyz
        assert min(np.abs(q - ref).max(), np.abs(q + ref).max()) < 1e-9


def test_pose_matrix_round_trip():
    """A gizmo pose becomes a rigid (4, 4) target and back, quaternion normalised."""
    wxyz = np.array([2.0, 0.2, -0.4, 0.1])  # not unit: gizmo values are normalised
    pos = np.array([0.3, -0.2, 0.5])
    pose = runner.pose_matrix(wxyz, pos)
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    w2, p2 = runner.pose_parts(pose)
    np.testing.assert_allclose(p2, pos)
    unit = wxyz / np.linalg.norm(wxyz)
    assert min(np.abs(w2 - unit).max(), np.abs(w2 + unit).max()) < 1e-12


def test_gizmo_pose_to_request_to_result(puma):
    """A gizmo at a reachable pose yields a request whose solve puts the tip on it."""
    q = np.clip(puma.default_q() + 0.4, puma.lower, puma.upper)
    wxyz, pos = runner.pose_parts(puma.fk(q))
    req = SolveRequest.from_gizmo(wxyz, pos, Settings(), seq=7)
    assert req.seq == 7 and req.t_request > 0
    out = Runner(puma).solve(req)
    assert list(out) == ["fabrik"]
    res = out["fabrik"].result
    assert res.converged and res.trace is not None
    np.testing.assert_allclose(puma.fk(res.q)[:3, 3], pos, atol=2e-3)


def test_compare_runs_both_methods_selected_first(puma, marks):
    """Compare mode solves with the selected method first, then the other."""
    out = Runner(puma).solve(SolveRequest(marks["mid"], Settings(method="ccd", compare=True)))
    assert list(out) == ["ccd", "fabrik"]
    assert all(s.ms > 0 for s in out.values())


def test_continuity_warm_starts_from_previous_answer(puma, marks):
    """With continuity the second solve starts at the first answer; without, at the default."""
    run = Runner(puma)
    first = run.solve(SolveRequest(marks["mid"], Settings()))["fabrik"]
    again = run.solve(SolveRequest(marks["mid"], Settings()))["fabrik"]
    np.testing.assert_allclose(again.q0, first.result.q)
    assert again.result.iterations == 0
    cold = run.solve(SolveRequest(marks["mid"], Settings(continuity=False)))["fabrik"]
    np.testing.assert_allclose(cold.q0, puma.default_q())
    fresh = run.solve(SolveRequest(marks["mid"], Settings(), fresh=True))["fabrik"]
    np.testing.assert_allclose(fresh.q0, puma.default_q())


def test_paper_only_switches_refine_and_folding_off(puma, marks):
    """'Paper only' solves without refine and with the paper's separate orientation stage."""
    kw = Settings(paper_only=True).solve_kwargs()
    assert kw["refine"] is False and kw["fold_orientation"] is False and kw["trace"] is True
    req = SolveRequest(marks["far"], Settings(paper_only=True, continuity=False, max_iter=40))
    stages = set(Runner(puma).solve(req)["fabrik"].result.trace.stage.tolist())
    assert "orientation" in stages and "refine" not in stages


# ------------------------------------------------------------------------------ traces


def test_trace_view_shapes_and_skeleton_points(puma, far_solve):
    """Link poses per row, skeleton points = base (where the trace puts it), joint origins, tip."""
    tr = far_solve["fabrik"].result.trace
    v = _view(puma, far_solve)
    S = len(tr)
    assert len(v) == S
    assert v.link_poses.shape == (S, len(puma.link_names), 8)
    assert v.points.shape == (S, puma.dof + 2, 3)
    np.testing.assert_array_equal(v.attached, ~np.isnan(tr.q).any(axis=1))
    assert {runner.stage_kind(s) for s in v.stage[~v.attached]} == {"forward"}
    np.testing.assert_allclose(v.points[:, 0], dq.translation(tr.base), atol=1e-12)
    assert np.linalg.norm(v.points[~v.attached, 0], axis=-1).max() > 1e-3
    np.testing.assert_allclose(v.points[v.attached, 0], 0.0)
    for k in np.flatnonzero(v.attached):
        np.testing.assert_allclose(v.points[k, 1:], dq.translation(puma.frames(tr.q[k])), atol=1e-9)


def test_forward_rows_detach_the_base(puma, far_solve):
    """FABRIK's forward stage leaves joint 0 off its place; configuration rows keep it there."""
    v = _view(puma, far_solve)
    assert v.base_gap[~v.attached].max() > 1e-3
    assert v.base_gap[v.attached].max() < 1e-9


def test_joint_angles_read_back_from_frames(puma, far_solve):
    """Angles read from frames and base alone equal the trace's q; on forward rows they are
    the angles the backward stage then starts from."""
    tr = far_solve["fabrik"].result.trace
    rows = ~np.isnan(tr.q).any(axis=1)
    blind = runner.joint_angles(
        puma, tr.frames[rows], np.full_like(tr.q[rows], np.nan), tr.base[rows]
    )
    assert np.abs(runner._wrap(blind - tr.q[rows])).max() < 1e-9
    forward = np.flatnonzero(~rows)
    fwd = runner.joint_angles(puma, tr.frames, tr.q, tr.base)[forward]
    assert np.all(np.isfinite(fwd))
    # The hanging chain is base (.) FK(angles): its frames come back from those angles.
    k = forward[0]
    again = dq.mul(tr.base[k], puma.frames(fwd[0]))
    np.testing.assert_allclose(dq.to_matrix(again), dq.to_matrix(tr.frames[k]), atol=1e-9)


def test_moved_joint_is_the_one_that_turned_most(puma):
    """A synthetic trace where joint 3 then joint 1 turn names those joints and their turns."""
    q0 = puma.default_q()
    qs = np.stack(
        [
            q0,
            q0 + np.eye(puma.dof)[3] * 0.5,
            q0 + np.eye(puma.dof)[3] * 0.5 - 0.2 * np.eye(puma.dof)[1],
        ]
    )
    tr = dqfabrik.Trace(
        frames=puma.frames(qs),
        base=dqfabrik.dq.identity((3,)),
        iteration=np.array([0, 1, 2]),
        stage=np.array(["start", "sweep", "sweep"]),
        attempt=np.zeros(3, dtype=int),
        position_error=np.array([0.3, 0.2, 0.1]),
        orientation_error=np.array([0.3, 0.2, 0.1]),
        q=qs,
        answer=2,
    )
    v = TraceView.build(puma, tr, "ccd")
    assert v.moved.tolist() == [-1, 3, 1]
    assert v.delta[1, 3] == pytest.approx(0.5)
    assert v.delta[2, 1] == pytest.approx(-0.2)
    assert "joint_4" in v.describe(1) and "+28.6°" in v.describe(1)


def test_iteration_and_ghost_rows(puma, far_solve):
    """One ghost row per iteration (a configuration), at most `count`, the newest kept."""
    v = _view(puma, far_solve)
    rows = v.iteration_rows()
    assert v.attached[rows].all()
    assert len(np.unique(v.iteration[rows])) == len(rows)
    last = len(v) - 1
    few = v.ghost_rows(last, 4)
    assert len(few) == min(4, len(rows)) and few[-1] == rows[-1]
    assert (v.ghost_rows(3, 50) <= 3).all()
    assert len(v.ghost_rows(last, 0)) == 0
    stages = v.stage_rows(few, last)
    assert set(v.iteration[stages]) == set(v.iteration[few])


def test_skeleton_segments_and_colours(puma, far_solve):
    """Skeleton segments join consecutive points, in the stage's colour, no base for detached."""
    v = _view(puma, far_solve)
    k_fwd = int(np.flatnonzero(~v.attached)[0])
    k_bwd = k_fwd + 1
    segs_f, cols_f = v.skeleton(np.array([k_fwd]), fade=False)
    segs_b, cols_b = v.skeleton(np.array([k_bwd]), fade=False)
    assert segs_f.shape[1:] == (2, 3) and cols_f.shape == segs_f.shape
    assert not np.isnan(segs_f).any()
    assert (cols_f == runner.STAGE_COLORS["forward"]).all()
    assert (cols_b == runner.STAGE_COLORS["backward"]).all()
    np.testing.assert_allclose(segs_b[0, 0], 0.0)  # attached: starts at the base origin
    both, cols = v.skeleton(np.array([k_fwd, k_bwd]))
    assert len(both) == len(segs_f) + len(segs_b)
    older = cols[: len(segs_f)].astype(float)
    assert (np.abs(older - runner.FADE_TO) <= np.abs(cols_f - runner.FADE_TO) + 1).all()
    assert not np.array_equal(older, cols_f)  # the older row is faded toward grey


def test_ghost_instances(puma, far_solve):
    """Instance poses per ghost link and row are the link poses of those rows."""
    v = _view(puma, far_solve)
    rows = v.ghost_rows(len(v) - 1, 3)
    links = (1, 2, 6)
    wxyz, pos = v.ghost_instances(rows, links)
    assert wxyz.shape == (3, len(rows), 4) and pos.shape == (3, len(rows), 3)
    np.testing.assert_allclose(pos[1], dq.translation(v.link_poses[rows, 2]))


def test_step_text_cites_the_paper(puma, far_solve, marks):
    """Each stage's sentence names what it does and the paper's equations."""
    v = _view(puma, far_solve, settings=Settings())
    text = {runner.stage_kind(v.stage[k]): v.describe(k) for k in range(len(v))}
    assert "start" in text["start"].lower()
    assert "beyond the paper" in text["forward"]  # folded orientation (the default)
    assert "eq. 20-27" in text["forward"] and "base has left its place" in text["forward"]
    assert "eq. 28-31" in text["backward"] and "turned most" in text["backward"]
    ccd = _view(puma, far_solve, "ccd")
    assert "CCD sweep" in ccd.describe(1)
    paper = Runner(puma).solve(
        SolveRequest(marks["far"], Settings(paper_only=True, continuity=False, max_iter=30))
    )
    pv = _view(puma, paper, settings=Settings(paper_only=True))
    k = int(np.flatnonzero(pv.stage == "orientation")[0])
    assert "Algorithm 2" in pv.describe(k) and "eq. 34-38" in pv.describe(k)
    assert "beyond the paper" not in pv.describe(int(np.flatnonzero(pv.stage == "forward")[0]))


def test_refine_and_restart_text(puma):
    """Refine and restart rows say what they are."""
    q0 = puma.default_q()
    qs = np.stack([q0, q0 + 0.1, q0 + 0.2])
    tr = dqfabrik.Trace(
        frames=puma.frames(qs),
        base=dqfabrik.dq.identity((3,)),
        iteration=np.array([0, 5, 6]),
        stage=np.array(["start", "restart", "refine"]),
        attempt=np.array([0, 1, 1]),
        position_error=np.full(3, 0.1),
        orientation_error=np.full(3, 0.1),
        q=qs,
        answer=2,
    )
    v = TraceView.build(puma, tr, "fabrik")
    assert "Restart (attempt 2)" in v.describe(1)
    assert "damped least squares" in v.describe(2) and "beyond the paper" in v.describe(2)


# ------------------------------------------------------------------------ plot, readout


def test_error_series_columns(puma, far_solve):
    """Plot columns share one sorted x; absent methods are NaN; one step marker; log-safe."""
    views = {m: _view(puma, far_solve, m) for m in far_solve}
    cols = runner.error_series(views, ("fabrik", 2))
    assert len(cols) == 6 and len({c.shape for c in cols}) == 1
    x = cols[0]
    assert (np.diff(x) > 0).all() and x[0] == 0
    for c in cols[1:5]:
        assert np.nanmin(c) >= np.log10(runner.ERROR_FLOOR)
    v = views["fabrik"]
    np.testing.assert_allclose(
        cols[1][np.searchsorted(x, v.iteration[v.iteration_rows()])],
        np.log10(np.maximum(v.position_error[v.iteration_rows()], runner.ERROR_FLOOR)),
    )
    assert np.count_nonzero(~np.isnan(cols[5])) == 1
    fwd = int(np.flatnonzero(~v.attached)[0])  # the marker shows the configuration before it
    mark = runner.error_series(views, ("fabrik", fwd))[5]
    assert np.nanmax(mark) == pytest.approx(np.log10(v.position_error[fwd - 1]))
    only = runner.error_series({"fabrik": views["fabrik"]})
    assert np.isnan(only[3]).all() and np.isnan(only[4]).all()
    assert np.count_nonzero(~np.isnan(only[1])) == len(views["fabrik"].iteration_rows())
    no_ori = TraceView.build(
        puma, far_solve["ccd"].result.trace, "ccd", Settings(orientation=False)
    )
    assert np.isnan(runner.error_series({"ccd": no_ori})[4]).all()


def test_readout_has_a_column_per_method(puma, far_solve):
    """The readout shows iterations, time, errors, convergence and limits for each method."""
    md = runner.readout_markdown(far_solve, puma)
    assert "| FABRIK | CCD |" in md
    for word in ("converged", "iterations", "time", "position err.", "orient. err.", "limits hit"):
        assert word in md


# ----------------------------------------------------------------------- targets, demo


def test_presets_are_ordered_by_distance(puma, marks):
    """Near < mid < far within reach; unreachable is beyond the reach from the shoulder."""
    from app.robot import shoulder

    sh = shoulder(puma)
    d = {k: np.linalg.norm(v[:3, 3] - sh) for k, v in marks.items()}
    assert d["near"] < d["mid"] < d["far"] < puma.reach < d["unreachable"]
    for pose in marks.values():
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-9)


@pytest.mark.parametrize("step, n", [(10.0, 36), (30.0, 12)])
def test_circle_targets(step, n, marks):
    """A horizontal circle through the start, `step` degrees apart, ending at the start."""
    start = marks["mid"]
    poses = runner.circle_targets(start, 0.1, step)
    assert poses.shape == (n, 4, 4)
    np.testing.assert_allclose(poses[:, 2, 3], start[2, 3])
    np.testing.assert_allclose(poses[-1], start, atol=1e-12)
    np.testing.assert_allclose(poses[:, :3, :3], np.broadcast_to(start[:3, :3], (n, 3, 3)))
    gaps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    np.testing.assert_allclose(gaps, 2 * 0.1 * np.sin(np.radians(step) / 2))


def test_tip_path_uses_configuration_rows(puma, far_solve):
    """A trail piece is the tip through the solve's configuration rows."""
    v = _view(puma, far_solve)
    path = runner.tip_path(v)
    assert path.shape == (int(v.attached.sum()), 3)
    np.testing.assert_allclose(path[-1], puma.fk(far_solve["fabrik"].result.trace.q[-1])[:3, 3])


# ------------------------------------------------------------------------------ worker


def test_latest_worker_drops_stale_jobs():
    """50 submits during slow jobs run only a few, never two at once, the newest last."""
    seen, active, overlap = [], [0], [False]
    lock = threading.Lock()

    def job(x):
        with lock:
            active[0] += 1
            overlap[0] |= active[0] > 1
        time.sleep(0.03)
        seen.append(x)
        with lock:
            active[0] -= 1

    w = LatestWorker({"solve": job})
    try:
        for i in range(50):
            w.submit("solve", i)
            time.sleep(0.002)
        assert w.wait_idle(5)
        assert seen[-1] == 49
        assert len(seen) < 15 and not overlap[0]
        assert seen == sorted(seen)
        assert w.dropped["solve"] == 50 - len(seen)
    finally:
        w.close()


def test_latest_worker_kind_order_and_errors():
    """Pending kinds run in the handlers' order; a failing job does not stop the worker."""
    order = []
    gate = threading.Event()

    def slow(_):
        gate.wait(2)

    def boom(_):
        order.append("boom")
        raise RuntimeError("job failed")

    w = LatestWorker(
        {
            "boom": boom,
            "robot": lambda x: order.append(("robot", x)),
            "solve": lambda x: order.append(("solve", x)),
            "slow": slow,
        }
    )
    try:
        w.submit("slow")
        time.sleep(0.05)
        w.submit("solve", 1)
        w.submit("robot", "ur5")
        w.submit("solve", 2)
        gate.set()
        assert w.wait_idle(5)
        assert order == [("robot", "ur5"), ("solve", 2)]
        w.submit("boom")
        w.submit("solve", 3)
        assert w.wait_idle(5)
        assert order[-2:] == ["boom", ("solve", 3)]
        with pytest.raises(KeyError):
            w.submit("nope")
    finally:
        w.close()
