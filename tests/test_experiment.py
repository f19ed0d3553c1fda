"""The experiment runner shared by ``dqfabrik bench experiment`` and the app."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError, cli
from dqfabrik.bench import read_csv, run_experiment, scara_database, write_csv
from dqfabrik.bench.experiment import PLAIN_CHUNK
from dqfabrik.bench.runner import SETTINGS
from tests.helpers import ReferenceFK

PAPER = dict(SETTINGS["paper"], tol=0.01)


@pytest.fixture(scope="module")
def scara():
    return dqfabrik.robots.load("scara")


@pytest.fixture(scope="module")
def rings(scara):
    return run_experiment(scara, 40, settings=PAPER, chunk=7)


def test_rings_answers_are_solves_seeded_by_index(scara, rings):
    """SCARA: the targets are the Table 1 rings; every answer is solve(seed=i)'s, whatever
    the chunk (restarted targets included); yourdfpy's FK of the answers is on target."""
    db = scara_database(40, 0, chain=scara)
    assert rings.kind == "rings" and len(rings) == 40 and not rings.cancelled
    np.testing.assert_array_equal(rings.positions, db.positions)
    np.testing.assert_allclose(rings.distance_from_base, db.distance_from_base, atol=1e-12)
    ref = ReferenceFK(scara, dqfabrik.robots.path("scara"))
    for m, run in rings.runs.items():
        assert len(run) == 40
        for i in range(40):
            one = dqfabrik.solve(scara, db.positions[i], method=m, seed=i, **PAPER)
            assert run.iterations[i] == one.iterations and run.attempts[i] == one.attempts
            np.testing.assert_allclose(run.q[i], one.q, atol=1e-12)
        pos, _ = ref.errors(run.q, rings.positions)
        np.testing.assert_allclose(pos, run.position_error, atol=1e-9)
        assert np.all(run.converged == (pos <= 0.01 + 1e-12))


def test_chunk_size_does_not_change_the_answers(scara, rings):
    """One chunk or many give the same per-target figures (to rounding: the compiled batch
    path may sum in another order), with and without exact re-solves."""
    for exact in (True, False):
        one = run_experiment(scara, 40, settings=PAPER, chunk=40, exact=exact)
        many = run_experiment(scara, 40, settings=PAPER, chunk=7, exact=exact)
        for m in one.runs:
            np.testing.assert_array_equal(one.runs[m].iterations, many.runs[m].iterations)
            np.testing.assert_allclose(one.runs[m].q, many.runs[m].q, atol=1e-12)
    for m in rings.runs:
        np.testing.assert_allclose(
            one.runs[m].q[rings.runs[m].attempts == 1],
            rings.runs[m].q[rings.runs[m].attempts == 1],
            atol=1e-12,
        )


def test_summary_and_histograms(rings):
    """Table 1 row per method; histograms count every target once; fewer() splits them."""
    s = rings.summary()
    for m, run in rings.runs.items():
        assert s[m]["mean_iterations"] == pytest.approx(run.iterations.mean(), abs=1e-4)
        assert s[m]["success_rate"] == pytest.approx(run.converged.mean())
        assert s[m]["ms_per_target"] > 0
    h = rings.histograms()
    assert sum(h["fabrik"]) == sum(h["ccd"]) == 40
    assert h["edges"][0] == 0 and h["edges"][-1] > max(
        r.iterations.max() for r in rings.runs.values()
    )
    fewer = rings.fewer()
    d = rings.runs["ccd"].iterations - rings.runs["fabrik"].iterations
    assert np.all((fewer == "fabrik") == (d > 0)) and np.all((fewer == "tie") == (d == 0))


def test_progress_reports_and_cancel_stops_between_chunks(scara):
    """progress(done, total) after each chunk; a set cancel Event stops the run there, with
    both methods on the same targets."""
    stop = threading.Event()
    seen = []

    def progress(done, total):
        seen.append((done, total))
        if done >= 10:
            stop.set()

    exp = run_experiment(scara, 50, settings=PAPER, chunk=5, progress=progress, cancel=stop)
    assert seen == [(5, 50), (10, 50)]
    assert exp.cancelled and len(exp) == 10 and exp.n_requested == 50
    assert all(len(r) == 10 for r in exp.runs.values())
    done = run_experiment(scara, 12, settings=PAPER, chunk=5, progress=lambda d, t: seen.append(d))
    assert seen[-3:] == [5, 10, 12] and not done.cancelled
    assert len(run_experiment(scara, 8, cancel=lambda: True)) == 0


def test_plain_python_solves_in_small_chunks(scara):
    """While plain Python answers, a batch call takes at most PLAIN_CHUNK targets, so that a
    cancel and a progress report wait less (1,000 puma560 targets: 58 s as plain Python,
    0.13 s compiled); compiled, the chunk asked for. The answers are the same."""
    seen = []
    plain = run_experiment(scara, 25, settings=dict(PAPER, compiled=False), chunk=500,
                           progress=lambda d, t: seen.append(d))  # fmt: skip
    assert PLAIN_CHUNK == 10 and seen == [10, 20, 25]
    seen.clear()
    fast = run_experiment(scara, 25, settings=dict(PAPER, compiled=True), chunk=500,
                          progress=lambda d, t: seen.append(d))  # fmt: skip
    assert seen == [25]
    for m in plain.runs:
        np.testing.assert_array_equal(plain.runs[m].iterations, fast.runs[m].iterations)
        np.testing.assert_allclose(plain.runs[m].q, fast.runs[m].q, atol=1e-9)


def test_random_pose_targets_on_an_arm():
    """A non-SCARA chain gets FK targets of random joints as full poses; converged answers
    reach them by yourdfpy's FK."""
    chain = dqfabrik.robots.load("puma560")
    exp = run_experiment(chain, 6, seed=3, chunk=4, methods=("fabrik",))
    assert exp.kind == "random" and exp.poses.shape == (6, 4, 4) and set(exp.runs) == {"fabrik"}
    run = exp.runs["fabrik"]
    pos, ori = ReferenceFK(chain, dqfabrik.robots.path("puma560")).errors(run.q, exp.poses)
    ok = run.converged
    assert ok.mean() >= 5 / 6
    assert np.all(pos[ok] < 1e-3 + 1e-9) and np.all(ori[ok] < 1e-3 + 1e-9)
    with pytest.raises(DQFabrikError, match="both"):
        exp.fewer()


def test_csv_round_trip(tmp_path, rings):
    """write_csv then read_csv gives back the same experiment, arrays exactly."""
    chain = dqfabrik.robots.load("iiwa7")
    poses = run_experiment(chain, 3, seed=1)
    for exp in (rings, poses):
        back = read_csv(write_csv(exp, tmp_path / f"{exp.robot}.csv"))
        assert (back.robot, back.kind, back.seed, back.n_requested) == (
            exp.robot,
            exp.kind,
            exp.seed,
            exp.n_requested,
        )
        assert back.settings == exp.settings and back.cancelled == exp.cancelled
        np.testing.assert_array_equal(back.positions, exp.positions)
        np.testing.assert_array_equal(back.distance_from_base, exp.distance_from_base)
        if exp.poses is None:
            assert back.poses is None
        else:
            np.testing.assert_array_equal(back.poses, exp.poses)
        for m, run in exp.runs.items():
            for f in (
                "iterations",
                "converged",
                "attempts",
                "seconds",
                "position_error",
                "orientation_error",
                "q",
            ):
                np.testing.assert_array_equal(getattr(back.runs[m], f), getattr(run, f))
        assert back.summary() == exp.summary()


def test_bad_experiment_input_is_refused(tmp_path, scara):
    """Clear errors: a method in settings, rings on a non-SCARA, no targets, a foreign CSV."""
    with pytest.raises(DQFabrikError, match="method"):
        run_experiment(scara, 3, settings={"method": "ccd"})
    with pytest.raises(DQFabrikError, match="SCARA|2-joint"):
        run_experiment(dqfabrik.robots.load("puma560"), 3, targets="rings")
    with pytest.raises(DQFabrikError, match="n must"):
        run_experiment(scara, 0)
    with pytest.raises(DQFabrikError, match="targets"):
        run_experiment(scara, 3, targets="grid")
    bad = tmp_path / "x.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(DQFabrikError, match="not a dqfabrik experiment"):
        read_csv(bad)


def test_bench_experiment_writes_tables_and_csv(tmp_path):
    """'dqfabrik bench experiment' on a few targets: a Table 1 per robot and settings, the
    CSVs beside the JSON, and the histogram plot."""
    path = tmp_path / "e.json"
    args = ["bench", "experiment", "--targets", "8", "--arm-targets", "2", "--quiet"]
    assert cli.main([*args, "--json", str(path), "--plots", str(tmp_path)]) == 0
    data = json.loads(path.read_text())
    assert set(data["runs"]) == {
        f"{r}/{s}" for r in ("scara", "puma560", "iiwa7") for s in ("paper", "default")
    }
    for entry in data["csv"]:
        assert (tmp_path / entry.split("/")[-1]).is_file()
    exp = read_csv(tmp_path / "experiment_scara_paper.csv")
    assert len(exp) == 8 and exp.kind == "rings"
    assert data["runs"]["scara/paper"]["summary"]["ccd"]["n_targets"] == 8


def test_the_experiment_bench_runs_every_method_the_paper_names():
    """``dqfabrik bench experiment``: FABRIK and CCD in both settings, the Jacobian methods
    beside them in the default settings, a row each in the printed table; each method's
    converged answers on the arm checked by yourdfpy's forward kinematics."""
    from dqfabrik.bench import format_experiment, run_experiment_bench
    from dqfabrik.bench.verify import UrdfFK

    data, raw = run_experiment_bench(48, arm_targets_n=4, arms=("puma560",), progress=False)
    jac = ["dls", "pseudo-inverse", "jacobian-transpose"]
    for key, run in data["runs"].items():
        want = ["fabrik", "ccd"] + (jac if key.endswith("/default") else [])
        assert list(run["summary"]) == want, key
    text = format_experiment(data)
    for label in ("DQ FABRIK", "DQ CCD", "DLS", "Pseudo-inverse", "Jacobian transpose"):
        assert label in text
    exp = raw["puma560/default"]
    fk = UrdfFK(dqfabrik.robots.path("puma560"), dqfabrik.robots.load("puma560"))
    for m in jac:
        run = exp.runs[m]
        check = fk.check(run.q, exp.poses, tol=1e-3, orientation_tol=1e-3)
        assert np.all(check.success[run.converged]), m
