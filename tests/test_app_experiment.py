"""The live experiment's controller (app.experiment), without viser or a browser."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from app.experiment import (
    PROGRESS_PERIOD,
    ExperimentRunner,
    check_index,
    check_n,
    colour_key_html,
    colours,
    csv_bytes,
    experiment_options,
    histogram_columns,
    nearest_to_ray,
    pick,
    table_html,
    target_pose,
)
from app.lesson import Lesson, Settings
from dqfabrik import robots
from dqfabrik.bench.experiment import run_experiment
from dqfabrik.bench.targets import scara_database
from tests.helpers import ReferenceFK


@pytest.fixture(scope="module")
def scara():
    return robots.load("scara")


@pytest.fixture(scope="module")
def puma():
    return robots.load("puma560")


def _run(runner: ExperimentRunner, *args, **kw):
    runner.start(*args, **kw)
    assert runner.wait(120)
    return runner.result


def _collect():
    seen: list[tuple[int, int, float]] = []
    done: list = []
    return (
        seen,
        done,
        ExperimentRunner(
            on_progress=lambda d, t, s: seen.append((d, t, s)),
            on_done=lambda e, err: done.append((e, err)),
            chunk=10,
        ),
    )


@pytest.mark.parametrize("name", ["scara", "puma560"])
def test_run_matches_run_experiment(name):
    """A run of 50 targets in the lesson's settings gives run_experiment's arrays and Table 1,
    reports progress to the end, and calls on_done once."""
    chain = robots.load(name)
    lesson = Lesson(chain)
    seen, done, runner = _collect()
    exp = _run(runner, chain, 50, "auto", lesson.settings, lesson.initial_q)
    assert len(exp) == 50 and not exp.cancelled
    assert exp.kind == ("rings" if name == "scara" else "random")
    ref = run_experiment(
        chain, 50, settings=experiment_options(lesson.settings, lesson.initial_q),
        targets="auto", chunk=10, exact=False,
    )  # fmt: skip
    for m in ("fabrik", "ccd"):
        np.testing.assert_array_equal(exp.runs[m].iterations, ref.runs[m].iterations)
        np.testing.assert_array_equal(exp.runs[m].converged, ref.runs[m].converged)
        for key in ("mean_iterations", "success_rate", "median_iterations"):
            assert exp.summary()[m][key] == ref.summary()[m][key]
    assert seen and seen[-1][:2] == (50, 50)
    assert [d for d, _, _ in seen] == sorted(d for d, _, _ in seen)
    assert len(done) == 1 and done[0][0] is exp and done[0][1] == ""


def test_progress_is_throttled(scara):
    """Progress comes at most every PROGRESS_PERIOD s (the last report always comes): on a
    clock that advances by a fixed tick per reading (no wall clock), 80 chunks of 5 targets
    are reported at the first chunk, then whenever a period has passed, and at the end."""
    tick = 0.0625  # exact in binary: the expected reports are exact too
    readings = iter(np.arange(10_000) * tick)
    seen, _, runner = _collect()
    runner.chunk = 5
    runner.clock = lambda: float(next(readings))
    _run(runner, scara, 400, "rings", Settings(orientation=False), scara.default_q())
    every = int(np.ceil(PROGRESS_PERIOD / tick))  # readings between two reports
    done = [d for d, _, _ in seen]
    assert done[0] == 5 and done[-1] == 400 and seen[-1][:2] == (400, 400)
    assert done[:-1] == list(range(5, 401, 5 * every))[: len(done) - 1]
    gaps = np.diff([s for _, _, s in seen[:-1]])
    assert np.all(gaps >= PROGRESS_PERIOD)


def test_cancel_keeps_the_targets_done(puma):
    """Cancel stops a run between chunks: a partial experiment, both methods on the same
    targets, reported as cancelled."""
    gate = threading.Event()
    seen, done, runner = _collect()

    def on_progress(d, t, s):
        seen.append((d, t, s))
        runner.cancel()
        gate.set()

    runner.on_progress = on_progress
    exp = _run(runner, puma, 200, "random", Settings(), puma.default_q())
    assert gate.is_set() and exp.cancelled
    assert 10 <= len(exp) < 200
    assert len(exp.runs["fabrik"]) == len(exp.runs["ccd"]) == len(exp)
    assert done[0][0] is exp


def test_reset_silences_the_old_run(puma):
    """A new robot resets the runner: the old run's result and callbacks never arrive."""
    seen, done, runner = _collect()
    runner.start(puma, 500, "random", Settings(), puma.default_q())
    runner.reset()
    assert runner.wait(120)
    assert runner.result is None and not done


def test_rings_on_a_non_scara_is_an_error_message(puma):
    """Rings on an arm that is no SCARA: no crash, an error message, no result."""
    _, done, runner = _collect()
    assert _run(runner, puma, 50, "rings", Settings(), puma.default_q()) is None
    assert done[0][0] is None and "SCARA" in done[0][1].upper() + runner.error.upper()


@pytest.mark.parametrize(
    "value, ok",
    [(1000, 1000), ("50000", 50000), (10.0, 10), (9, None), (50001, None), (1.5, None),
     (float("nan"), None), ("ten", None), (None, None), (True, None)],
)  # fmt: skip
def test_check_n(value, ok):
    """N is a whole number in 10..50,000; anything else is refused with a message."""
    if ok is None:
        with pytest.raises(ValueError):
            check_n(value)
    else:
        assert check_n(value) == ok


def test_start_refuses_bad_input(scara):
    runner = ExperimentRunner()
    with pytest.raises(ValueError, match="between"):
        runner.start(scara, 5, "auto", Settings(), scara.default_q())
    with pytest.raises(ValueError, match="targets must be"):
        runner.start(scara, 50, "grid", Settings(), scara.default_q())
    assert not runner.running


@pytest.fixture(scope="module")
def scara_exp(scara):
    runner = ExperimentRunner(chunk=50)
    return _run(runner, scara, 200, "rings", Settings(orientation=False), scara.default_q())


@pytest.fixture(scope="module")
def puma_exp(puma):
    runner = ExperimentRunner(chunk=50)
    return _run(runner, puma, 60, "random", Settings(), puma.default_q())


def test_rings_are_table1_targets(scara, scara_exp):
    """The SCARA's rings are the Table 1 database (the bench's), positions only."""
    db = scara_database(200, 0, chain=scara)
    np.testing.assert_allclose(scara_exp.positions, db.positions)
    assert scara_exp.poses is None


def test_pick_slowest_loads_that_target(scara_exp, puma_exp):
    """The slowest FABRIK / CCD target and the biggest difference are the arg-maxima; the
    loaded pose is that target's stored pose (arms) or its position in the current rotation
    (rings)."""
    for exp in (scara_exp, puma_exp):
        f, c = exp.runs["fabrik"].iterations, exp.runs["ccd"].iterations
        i = pick(exp, "slowest-fabrik")
        assert f[i] == f.max()
        assert c[pick(exp, "slowest-ccd")] == c.max()
        assert abs(f - c)[pick(exp, "difference")] == abs(f - c).max()
        with pytest.raises(ValueError):
            pick(exp, "fastest")
    current = np.eye(4)
    current[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    i = pick(puma_exp, "slowest-ccd")
    np.testing.assert_allclose(target_pose(puma_exp, i, current), puma_exp.poses[i])
    i = pick(scara_exp, "slowest-fabrik")
    pose = target_pose(scara_exp, i, current)
    np.testing.assert_allclose(pose[:3, 3], scara_exp.positions[i])
    np.testing.assert_allclose(pose[:3, :3], current[:3, :3])


def test_a_picked_target_solves_in_the_lesson(puma, puma_exp):
    """Loading the slowest FABRIK target into a lesson from the initial pose: the lesson's
    solve is of that pose, with the iterations the run found (no restart in the run)."""
    lesson = Lesson(puma)
    f = puma_exp.runs["fabrik"]
    ok = np.flatnonzero(f.attempts == 1)
    i = int(ok[np.argmax(f.iterations[ok])])
    lesson.change("start", "initial")
    job = lesson.set_target(target_pose(puma_exp, i, lesson.target))
    from app.lesson import run_job

    solved = run_job(puma, job)
    np.testing.assert_allclose(job.target, puma_exp.poses[i])
    assert solved["fabrik"].result.iterations == f.iterations[i]
    if solved["fabrik"].result.converged:  # checked with yourdfpy, not the solver's FK
        ref = ReferenceFK(puma, robots.path("puma560"))
        pos, _ = ref.errors(solved["fabrik"].result.q[None], puma_exp.poses[i][None])
        assert pos[0] <= lesson.settings.tol * 1.01


def test_check_index(puma_exp):
    assert check_index(puma_exp, "59") == 59
    for bad in (-1, 60, 2.5, "x"):
        with pytest.raises(ValueError):
            check_index(puma_exp, bad)


def test_colours_by_iterations_and_fewer(puma_exp):
    """Iteration colours run from the ramp's first colour (fewest) to its last (the 95th
    percentile and above); 'fewer' is blue FABRIK, red CCD, grey tie."""
    from app.experiment import RAMP, TIE_COLOR
    from app.traceview import METHOD_COLORS

    for m in ("fabrik", "ccd"):
        it = puma_exp.runs[m].iterations
        col = colours(puma_exp, "iterations", m)
        assert col.shape == (len(puma_exp), 3) and col.dtype == np.uint8
        np.testing.assert_array_equal(col[np.argmin(it)], RAMP[0])
        np.testing.assert_array_equal(col[np.argmax(it)], RAMP[-1])
        assert f"{int(it.min())}" in colour_key_html(puma_exp, "iterations", m)
    col = colours(puma_exp, "fewer", "fabrik")
    fewer = puma_exp.fewer()
    for who, rgb in (("fabrik", METHOD_COLORS["fabrik"]), ("ccd", METHOD_COLORS["ccd"])):
        assert np.all(col[fewer == who] == rgb)
    assert np.all(col[fewer == "tie"] == TIE_COLOR)
    assert "tie" in colour_key_html(puma_exp, "fewer", "fabrik")
    with pytest.raises(ValueError):
        colours(puma_exp, "distance", "fabrik")


def test_table_beside_the_paper_only_for_rings(scara_exp, puma_exp):
    """Table 1: both methods' mean iterations and success; the paper's 6.95 / 11.66 only for
    the SCARA's rings."""
    t = table_html(scara_exp)
    for m in ("fabrik", "ccd"):
        assert f"{scara_exp.summary()[m]['mean_iterations']:.2f}" in t
    assert "6.95" in t and "11.66" in t
    t = table_html(puma_exp)
    assert "11.66" not in t and "FABRIK" in t and "%" in t


def test_histogram_columns_integrate_to_all_targets(puma_exp):
    """The step lines are sorted in x and their area is 100 % of the targets per method."""
    x, f, c = histogram_columns(puma_exp)
    assert len(x) == len(f) == len(c) and np.all(np.diff(x) > 0)
    widths = x[1::2] - x[0::2]
    for col in (f, c):
        area = float(np.sum(col[0::2] * widths))
        assert area == pytest.approx(100.0, rel=2e-3)


def test_nearest_to_ray():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    assert nearest_to_ray(pts, [1.0, 0.0, 5.0], [0.0, 0.0, -1.0], 0.05) == 1
    assert nearest_to_ray(pts, [0.5, 0.5, 5.0], [0.0, 0.0, -1.0], 0.05) is None
    assert nearest_to_ray(pts, [0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 1.0) is None
    assert nearest_to_ray(pts[:0], [0.0, 0.0, 5.0], [0.0, 0.0, -1.0], 1.0) is None


def test_csv_round_trip(tmp_path, puma_exp):
    """The download is the bench's CSV: it reads back to the same iterations."""
    from dqfabrik.bench.experiment import read_csv

    path = tmp_path / "e.csv"
    path.write_bytes(csv_bytes(puma_exp))
    back = read_csv(path)
    np.testing.assert_array_equal(back.runs["ccd"].iterations, puma_exp.runs["ccd"].iterations)


def test_the_jacobian_methods_run_beside_fabrik_and_ccd(scara, puma):
    """With the Jacobian methods: every method solves the same targets, each converged answer
    checked by yourdfpy's FK; the table has a row per method (the paper's column "–" for
    those it has no figure for) and the target line names all five."""
    from app.traceview import JACOBIAN_METHODS, METHODS

    methods = METHODS + JACOBIAN_METHODS
    runner = ExperimentRunner(chunk=20)
    exp = _run(runner, scara, 48, "rings", Settings(orientation=False), scara.default_q(),
               methods=methods)  # fmt: skip
    assert tuple(exp.runs) == methods
    fk = ReferenceFK(scara, robots.path("scara"))
    for m in methods:
        run = exp.runs[m]
        for i in np.flatnonzero(run.converged)[:10]:
            tip = fk.tip(run.q[i])[:3, 3]
            assert np.linalg.norm(tip - exp.positions[i]) <= 1e-3 + 1e-12, m
    page = table_html(exp)
    for label in ("FABRIK", "CCD", "DLS", "Pseudo-inverse", "Jacobian transpose"):
        assert f">{label}</b>" in page
    assert page.count(">–</td>") == 3
    from app.experiment import describe_target

    line = describe_target(exp, 0)
    assert all(label in line for label in ("FABRIK", "CCD", "DLS"))
    with pytest.raises(ValueError, match="FABRIK and CCD"):
        runner.start(puma, 50, "auto", Settings(), puma.default_q(), methods=("dls",))
