"""The app's viser-free parts: poses, trace views, plot, readout, targets, worker."""

from __future__ import annotations

import dataclasses
import math
import threading

import numpy as np
import pytest

import dqfabrik
from app import plot, poses, targets, traceview
from app.lesson import Job, Settings, run_job
from app.readout import readout_html
from app.traceview import TraceView
from app.worker import LatestWorker
from dqfabrik import dq
from tests.helpers import ReferenceFK


@pytest.fixture(scope="module")
def puma() -> dqfabrik.Chain:
    return dqfabrik.robots.load("puma560")


@pytest.fixture(scope="module")
def marks(puma) -> dict[str, np.ndarray]:
    return targets.presets(puma)


@pytest.fixture(scope="module")
def far_solve(puma, marks) -> dict:
    """FABRIK and CCD from the initial pose to the far preset."""
    return _solve(puma, marks["far"], Settings(compare=True, beyond=True))


def _solve(chain, target, settings):
    return run_job(chain, Job("lesson", 1, target, chain.clip(chain.default_q()), settings, 0.0))


def _view(chain, solved, method="fabrik", orientation=True) -> TraceView:
    return TraceView.build(chain, solved[method].result.trace, method, orientation)


# ------------------------------------------------------------------------ poses, requests


def test_rpy_round_trip_and_matches_viser():
    """rpy -> quaternion -> rpy is the identity and agrees with viser's SO3.from_rpy_radians."""
    import viser.transforms as vtf

    rng = np.random.default_rng(0)
    for rpy in rng.uniform([-170, -80, -170], [170, 80, 170], size=(20, 3)):
        q = poses.rpy_to_wxyz(rpy)
        np.testing.assert_allclose(poses.wxyz_to_rpy(q), rpy, atol=1e-9)
        ref = vtf.SO3.from_rpy_radians(*np.radians(rpy)).wxyz
        assert min(np.abs(q - ref).max(), np.abs(q + ref).max()) < 1e-9


def test_pose_matrix_round_trip():
    """A gizmo pose becomes a rigid (4, 4) target and back, quaternion normalised."""
    wxyz = np.array([2.0, 0.2, -0.4, 0.1])  # not unit: gizmo values are normalised
    pos = np.array([0.3, -0.2, 0.5])
    pose = poses.pose_matrix(wxyz, pos)
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    w2, p2 = poses.pose_parts(pose)
    np.testing.assert_allclose(p2, pos)
    unit = wxyz / np.linalg.norm(wxyz)
    assert min(np.abs(w2 - unit).max(), np.abs(w2 + unit).max()) < 1e-12


def test_trace_view_shapes_and_skeleton_points(puma, far_solve):
    """Link poses per row, skeleton points = base (where the trace puts it), joint origins, tip."""
    tr = far_solve["fabrik"].result.trace
    v = _view(puma, far_solve)
    S = len(tr)
    assert len(v) == S
    assert v.link_poses.shape == (S, len(puma.link_names), 8)
    assert v.points.shape == (S, puma.dof + 2, 3)
    np.testing.assert_array_equal(v.attached, ~np.isnan(tr.q).any(axis=1))
    assert {traceview.stage_kind(s) for s in v.stage[~v.attached]} == {"forward"}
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
    blind = traceview.joint_angles(
        puma, tr.frames[rows], np.full_like(tr.q[rows], np.nan), tr.base[rows]
    )
    assert np.abs(traceview._wrap(blind - tr.q[rows])).max() < 1e-9
    forward = np.flatnonzero(~rows)
    fwd = traceview.joint_angles(puma, tr.frames, tr.q, tr.base)[forward]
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
    assert (cols_f == traceview.STAGE_COLORS["forward"]).all()
    assert (cols_b == traceview.STAGE_COLORS["backward"]).all()
    np.testing.assert_allclose(segs_b[0, 0], 0.0)  # attached: starts at the base origin
    both, cols = v.skeleton(np.array([k_fwd, k_bwd]))
    assert len(both) == len(segs_f) + len(segs_b)
    older = cols[: len(segs_f)].astype(float)
    assert (np.abs(older - traceview.FADE_TO) <= np.abs(cols_f - traceview.FADE_TO) + 1).all()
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
    v = _view(puma, far_solve)
    text = {traceview.stage_kind(v.stage[k]): v.describe(k) for k in range(len(v))}
    assert "start" in text["start"].lower()
    assert "beyond the paper" in text["forward"]  # folded orientation (the default)
    assert "eq. 20-27" in text["forward"] and "base has left its place" in text["forward"]
    assert "eq. 28-31" in text["backward"] and "turned most" in text["backward"]
    assert "points at where the joint below used to be" in text["forward"]
    ccd = _view(puma, far_solve, "ccd")
    assert "CCD sweep" in ccd.describe(1)
    paper = _solve(puma, marks["far"], Settings(max_iter=30))
    pv = _view(puma, paper)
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
    assert "damped least-squares" in v.describe(2) and "beyond the paper" in v.describe(2)
    assert "took over at iteration 6" in v.describe(2)


def test_an_error_beside_its_tolerance_shows_which_side_it_is_on(puma, far_solve):
    """An error just over its tolerance (1.04 mm, 0.104° against 1 mm, 0.1°) is not shown as
    the tolerance ("1.0 mm", "0.1°") in the step text nor in the readout; an error far from it
    keeps the usual decimals. Seen in the page: "Tip 0.3 mm and 0.1° from the target" on a
    solve that had not converged (0.1° tolerance)."""
    assert (
        traceview.beside(0.104, 0.1, 1) == "0.104" and traceview.beside(0.0998, 0.1, 1) == "0.0998"
    )
    assert traceview.beside(12.34, 1.0, 1) == "12.3" and traceview.beside(0.1, 0.1, 1) == "0.1"
    tol, otol = 1e-3, math.radians(0.1)
    q0 = puma.default_q()
    tr = dqfabrik.Trace(
        frames=puma.frames(np.stack([q0, q0])),
        base=dqfabrik.dq.identity((2,)),
        iteration=np.array([0, 1]),
        stage=np.array(["start", "refine"]),
        attempt=np.array([0, 0]),
        position_error=np.array([0.01234, 0.00104]),
        orientation_error=np.array([math.radians(4.5), math.radians(0.104)]),
        q=np.stack([q0, q0]),
        answer=1,
    )
    v = TraceView.build(puma, tr, "fabrik", tol=tol, orientation_tol=otol)
    assert "tip 12.3 mm and 4.5° from the target" in v.describe(0)
    assert "Tip 1.04 mm and 0.104° from the target" in v.describe(1)
    res = far_solve["fabrik"].result
    near = {"fabrik": dataclasses.replace(
        far_solve["fabrik"],
        result=dataclasses.replace(res, position_error=0.001004, orientation_error=otol * 1.004),
    )}  # fmt: skip
    text = readout_html(near, puma, True, tol, otol)
    assert "1.004 mm" in text and "0.1004°" in text
    assert "1.00 mm" in readout_html(near, puma, True) and "0.10°" in readout_html(near, puma, True)


# ------------------------------------------------------------------------ plot, readout


def test_readout_has_a_column_per_method(puma, far_solve):
    """The readout shows iterations, time, errors, convergence and limits for each method,
    each method's header in its colour."""
    text = readout_html(far_solve, puma, orientation=True)
    assert text.index("FABRIK") < text.index("CCD")
    for m in ("fabrik", "ccd"):
        assert "#{:02x}{:02x}{:02x}".format(*traceview.METHOD_COLORS[m]) in text
    for word in ("converged", "iterations", "attempts", "time", "position err.", "orient. err."):
        assert word in text
    assert "orient. err." not in readout_html(far_solve, puma, orientation=False)


def test_plot_in_mm_and_degrees_with_whole_iterations(puma, far_solve):
    """The plot's x counts whole iterations from 0 over all attempts; each method's curves are
    its errors in mm and degrees after each iteration; the step marker sits on the curve."""
    views = {m: _view(puma, far_solve, m) for m in far_solve}
    data = plot.build_plot(views, {"fabrik": 2, "ccd": 3}, orientation=True)
    x = data.columns[0]
    assert len({c.shape for c in data.columns}) == 1 and len(data.series) == len(data.columns)
    np.testing.assert_array_equal(x, np.arange(len(x)))
    last = max(far_solve[m].result.iterations for m in far_solve)
    assert data.x_max == last
    for m, label in (("fabrik", "FABRIK"), ("ccd", "CCD")):
        pos = data.column(f"{label} position (mm)")
        res = far_solve[m].result
        n = res.iterations
        assert pos[n] == pytest.approx(max(res.position_error * 1e3, plot.Y_RANGE[0]))
        ori = data.column(f"{label} orientation (°)")
        assert ori[n] == pytest.approx(max(np.degrees(res.orientation_error), plot.Y_RANGE[0]))
        assert np.isnan(pos[n + 1 :]).all()
    mark = data.column("FABRIK step shown")
    assert (
        np.count_nonzero(~np.isnan(mark)) == 1 and mark[2] == data.column("FABRIK position (mm)")[2]
    )
    only = plot.build_plot({"ccd": views["ccd"]}, {}, orientation=False)
    assert not any("FABRIK" in label for label in only.labels)
    assert not any("orientation" in label for label in only.labels)
    aux = [s for s in data.series if s.get("class") == plot.AUX_CLASS]
    assert all(
        "step shown" in s["label"] or "refine" in s["label"] or "restart" in s["label"] for s in aux
    )


def _uplot_height(scale: dict, v: float) -> float:
    """Where uPlot 1.6 draws ``v`` on the y ``scale``, as a share of the axis (0 bottom, 1 top):
    its getValPct for the log (3) and arcsinh (4) distributions, with uPlot's default clamp (a
    log axis draws every value that is not positive, NaN included, at a tenth of its minimum).
    NaN: no point, no line."""
    lo, hi = scale["range"]
    if scale["distr"] == 3:

        def f(x: float) -> float:
            return math.log10(x if x > 0 else lo / 10)  # NaN > 0 is false: clamped
    else:
        assert scale["distr"] == 4

        def f(x: float) -> float:
            return math.asinh(x / scale["asinh"])

    return (f(v) - f(lo)) / (f(hi) - f(lo))


def test_a_finished_method_draws_nothing_after_its_last_iteration(puma, far_solve):
    """Compare mode: after the last iteration of the method that finished first, its curves
    have no samples (NaN), and on the plot's y axis a NaN sample draws nothing, so each curve
    ends at its last value; on the log axis used before, the same samples plunged below the
    axis as if the error had reached zero. The axis is still log spaced over its decades."""
    views = {m: _view(puma, far_solve, m) for m in far_solve}
    data = plot.build_plot(views, {}, orientation=True)
    short = min(far_solve, key=lambda m: far_solve[m].result.iterations)
    n = far_solve[short].result.iterations
    assert 0 < n < data.x_max  # the methods finish at different iterations
    scale = plot.Y_SCALE
    old = {"distr": 3, "range": plot.Y_RANGE}
    label = traceview.METHOD_LABELS[short]
    for kind in ("position (mm)", "orientation (°)", "joint travel (°)"):
        column = data.column(f"{label} {kind}")
        tail = column[n + 1 :]
        assert len(tail) and np.isnan(tail).all()
        assert all(math.isnan(_uplot_height(scale, v)) for v in tail), kind
        assert all(_uplot_height(old, v) < 0 for v in tail)  # the plunge this replaces
    for kind in ("position (mm)", "orientation (°)"):
        last = data.column(f"{label} {kind}")[n]
        assert 0 <= _uplot_height(scale, last) <= 1  # the curve's end is drawn, on the axis
    decades = [_uplot_height(scale, 10.0**k) for k in range(-3, 5)]
    np.testing.assert_allclose(decades, np.linspace(0, 1, 8), atol=1e-4)


def test_plot_shades_refine_and_marks_restarts(puma):
    """Refine's iterations are a band (two edge series and a band fill); a restart is marked
    at its iteration."""
    q0 = puma.default_q()
    qs = np.stack([q0, q0 + 0.1, q0 + 0.2, q0 + 0.25, q0 + 0.3])
    tr = dqfabrik.Trace(
        frames=puma.frames(qs),
        base=dqfabrik.dq.identity((5,)),
        iteration=np.array([0, 1, 1, 2, 3]),
        stage=np.array(["start", "sweep", "restart", "refine", "refine"]),
        attempt=np.array([0, 0, 1, 1, 1]),
        position_error=np.array([0.5, 0.4, 0.3, 0.2, 0.1]),
        orientation_error=np.zeros(5),
        q=qs,
        answer=4,
    )
    data = plot.build_plot({"ccd": TraceView.build(puma, tr, "ccd")}, {"ccd": 3}, False)
    np.testing.assert_allclose(data.column("CCD position (mm)"), [500, 400, 200, 100])
    top = data.column("CCD refine")
    np.testing.assert_array_equal(~np.isnan(top), [False, True, True, True])
    bar = data.series[data.labels.index("CCD refine")]
    assert bar["width"] > 0 and "fill" not in bar and data.bands == ()  # a bar, not a band
    restart = data.column("CCD restart")
    np.testing.assert_array_equal(~np.isnan(restart), [False, True, False, False])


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
@pytest.mark.parametrize("name", ["puma560", "ur5", "scara", "iiwa7"])
def test_circle_targets_are_followable(name, step, n):
    """A horizontal circle `step` degrees apart, back to its start, clear of the base column
    and inside the reach; both methods reach every point (positions, as in Figure 6)."""
    chain = dqfabrik.robots.load(name)
    pts = targets.circle_targets(chain, np.eye(3), step)
    assert pts.shape == (n + 1, 4, 4)
    np.testing.assert_allclose(pts[0], pts[-1], atol=1e-12)
    radial = np.linalg.norm(pts[:, :2, 3], axis=1)
    assert radial.min() > 0.3 * chain.reach and radial.max() < 0.7 * chain.reach
    gaps = np.linalg.norm(np.diff(pts[:, :3, 3], axis=0), axis=1)
    np.testing.assert_allclose(gaps, 2 * 0.15 * chain.reach * np.sin(np.radians(step) / 2))
    ref = ReferenceFK(chain, dqfabrik.robots.path(name))
    for method in ("fabrik", "ccd"):
        q = chain.clip(chain.default_q())
        for pose in pts:
            res = dqfabrik.solve(
                chain, pose[:3, 3], method=method, q0=q, refine=False, fold_orientation=False
            )
            q = res.q
            assert np.linalg.norm(ref.tip(q)[:3, 3] - pose[:3, 3]) < 1e-3


def test_planar_arms_are_detected():
    """SCARA and planar3 turn every joint about z; the spatial arms do not."""
    for name in dqfabrik.robots.names():
        normal = targets.plane_normal(dqfabrik.robots.load(name))
        if name in ("scara", "planar3"):
            np.testing.assert_allclose(normal, [0, 0, 1], atol=1e-9)
        else:
            assert normal is None


def test_latest_worker_replaces_a_pending_job():
    """A job submitted while one of its kind waits replaces it, it is not queued: 50 submits to
    a held worker leave one job, the newest, and running it runs only that one."""
    seen = []
    w = LatestWorker({"solve": seen.append}, threaded=False)
    for i in range(50):
        w.submit("solve", i)
    assert w.pending("solve") and w.pending_payload("solve") == 49 and seen == []
    assert w.dropped["solve"] == 49 and w.ran["solve"] == 0
    assert w.run_pending() == 1 and seen == [49] and not w.pending("solve")
    assert w.run_pending() == 0
    w.submit("solve", 99)
    w.discard("solve")  # a pending job superseded by another kind is dropped quietly
    assert w.run_pending() == 0 and seen == [49] and w.dropped["solve"] == 49
    w.close()
    w.submit("solve", 100)
    assert w.run_pending() == 0 and seen == [49]
    with pytest.raises(RuntimeError):
        LatestWorker({"solve": seen.append}).run_pending()


def test_latest_worker_kind_order_and_errors():
    """Pending kinds run in the handlers' order; a job's own submits run in the same drain; a
    failing job does not stop the worker."""
    order = []
    w = LatestWorker(
        {
            "boom": lambda _: order.append("boom") or 1 / 0,
            "robot": lambda x: order.append(("robot", x)) or w.submit("solve", f"after {x}"),
            "solve": lambda x: order.append(("solve", x)),
        },
        threaded=False,
    )
    w.submit("solve", 1)
    w.submit("robot", "ur5")
    w.submit("solve", 2)
    assert w.run_pending() == 2
    assert order == [("robot", "ur5"), ("solve", "after ur5")]  # its submit replaced solve 2
    w.submit("solve", 3)
    w.submit("boom")
    assert w.run_pending() == 2
    assert order[-2:] == ["boom", ("solve", 3)]
    with pytest.raises(KeyError):
        w.submit("nope")


def test_latest_worker_thread_runs_the_newest_after_the_running_one():
    """With its thread: submits while a job runs leave one job waiting, the newest, which runs
    after the running one (events order the test, not time)."""
    seen = []
    running, gate = threading.Event(), threading.Event()

    def job(x):
        running.set()
        assert gate.wait(60)  # a hang guard: the test opens the gate
        seen.append(x)

    w = LatestWorker({"solve": job})
    try:
        w.submit("solve", 0)
        assert running.wait(60)
        for i in range(1, 50):
            w.submit("solve", i)
        assert w.pending_payload("solve") == 49 and w.dropped["solve"] == 48
        gate.set()
        assert w.wait_idle(60)
        assert seen == [0, 49] and not w.pending("solve")
    finally:
        gate.set()
        w.close()


def test_plot_shows_joint_travel_per_iteration(puma, far_solve):
    """The dotted series is each iteration's joint travel: the sum of every joint's turn from
    the previous iteration's configuration (degrees), as dqfabrik.motion measures it."""
    from dqfabrik.motion import motion

    view = _view(puma, far_solve)
    data = plot.build_plot({"fabrik": view}, {}, orientation=True)
    travel = data.column("FABRIK joint travel (°)")
    res = far_solve["fabrik"].result
    m = motion(puma, res.trace, res.trace.frames[0, -1])
    if res.attempts == 1:
        np.testing.assert_allclose(
            travel[1 : res.iterations + 1], np.maximum(np.degrees(m.travel), plot.Y_RANGE[0])
        )
    assert np.isnan(travel[0])


def test_a_ccd_joint_steps_sentence_names_what_its_dots_are():
    """CCD, step by joint turn, with orientation (issue 15 item 4): the sentence says the cyan
    dot is the tip only when it is; where the tip lies on the joint's axis (PUMA's joint_6)
    it says the dots are a tip-frame axis point and where the target frame puts it."""
    chain = dqfabrik.robots.load("puma560")
    target = chain.fk(chain.default_q() + np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.3]))
    res = dqfabrik.solve(chain, target, dqfabrik.PAPER, method="ccd", trace="joint")
    view = TraceView.build(chain, res.trace, "ccd")
    rows = np.flatnonzero(view.joint >= 0)
    seen = set()
    for k in rows[:60]:
        text = view.joint_text(int(k))
        at_tip = np.linalg.norm(view.aim[k, 0] - view.points[k - 1, -1]) < 1e-9
        if at_tip:
            assert "cyan dot: the tip;" in text
        else:
            assert "the tip lies on this joint's axis" in text and "(magenta)" in text
        seen.add(bool(at_tip))
        if view.joint[k] == 5:  # joint_6's axis passes through the tip (tool0)
            assert not at_tip
    assert seen == {True, False}
