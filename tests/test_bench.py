"""Benchmarks (dqfabrik.bench, ``dqfabrik bench``): target databases, each subcommand's JSON."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import dqfabrik
from dqfabrik import bench, cli
from dqfabrik.bench import experiments, plots
from dqfabrik.bench.verify import UrdfFK
from tests.helpers import ROOT

HAS_MATPLOTLIB = plots.matplotlib_missing() is None
ROW_FIELDS = ("mean_iterations", "ms_per_solve", "ms_per_iteration", "success_rate")


def _run(tmp_path_factory, *args: str) -> tuple[dict, object]:
    out = tmp_path_factory.mktemp("bench")
    path = out / "out.json"
    plot_args = ["--plots", str(out)] if HAS_MATPLOTLIB else ["--no-plots"]
    status = cli.main(["bench", *args, "--json", str(path), "--quiet", *plot_args])
    assert status == 0
    return json.loads(path.read_text()), out


@pytest.fixture(scope="module")
def table1(tmp_path_factory):
    return _run(tmp_path_factory, "table1", "--targets", "48", "--arm-targets", "4")


@pytest.fixture(scope="module")
def figure4(tmp_path_factory):
    return _run(tmp_path_factory, "figure4")


@pytest.fixture(scope="module")
def circle(tmp_path_factory):
    return _run(tmp_path_factory, "circle")


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    return _run(tmp_path_factory, "models")


# ------------------------------------------------------------------------------ targets


def test_scara_database_is_seeded_reachable_and_spread():
    """The Table 1 database is reproducible, reachable (checked by yourdfpy) and fills each ring."""
    db = bench.scara_database(240, seed=3)
    again = bench.scara_database(240, seed=3)
    other = bench.scara_database(240, seed=4)
    np.testing.assert_array_equal(db.positions, again.positions)
    assert not np.allclose(db.positions, other.positions)
    assert db.positions.shape == (240, 3) and len(db) == 240
    assert np.all(np.bincount(db.ring, minlength=db.rings) == 240 // db.rings)
    assert db.r_min == pytest.approx(0.1168, abs=1e-4) and db.r_max == pytest.approx(0.7)
    r = db.distance_from_base
    assert r.min() >= db.r_min - 1e-12 and r.max() <= db.r_max + 1e-12
    assert db.distance_from_start.min() >= 0.01
    assert db.distance_from_start.max() > 1.0  # far side of the workspace is covered too
    chain = dqfabrik.robots.load("scara")
    assert np.all((db.reference_q >= chain.lower) & (db.reference_q <= chain.upper))
    fk = UrdfFK(dqfabrik.robots.path("scara"), chain)
    tips = fk.tip_poses(db.reference_q)
    np.testing.assert_allclose(tips[:, :3, 3], db.positions, atol=1e-9)
    info = db.describe()
    assert info["n"] == 240 and info["targets_per_ring"] == 10


def test_scara_database_default_size_is_the_papers():
    """scara_database() gives the paper's 7,200 targets by default."""
    assert len(bench.scara_database()) == 7200


def test_arm_targets_are_reachable_poses():
    """arm_targets are tip poses (yourdfpy FK) of joint vectors inside the limits."""
    chain = dqfabrik.robots.load("iiwa7")
    tg = bench.arm_targets(chain, 5, seed=2)
    assert tg.poses.shape == (5, 4, 4) and tg.positions.shape == (5, 3)
    assert np.all((tg.q >= chain.lower) & (tg.q <= chain.upper))
    fk = UrdfFK(dqfabrik.robots.path("iiwa7"), chain)
    np.testing.assert_allclose(fk.tip_poses(tg.q), tg.poses, atol=1e-9)


# ------------------------------------------------------------------------------ table1


def test_table1_json_has_the_issue_fields(table1):
    """table1 JSON: fabrik, ccd, paper and machine, with the four figures each."""
    data, _ = table1
    for key in ("fabrik", "ccd", "paper", "machine"):
        assert key in data
    for method in ("fabrik", "ccd"):
        row = data[method]
        for field in ROW_FIELDS:
            assert field in row
        assert 1 <= row["mean_iterations"] <= 300
        assert row["ms_per_solve"] > 0 and row["ms_per_iteration"] > 0
        assert 0.9 <= row["success_rate"] <= 1.0
        assert row["n_targets"] == 48 and row["timed_solves"] == 48
        assert data["paper"][method]["success_rate"] is None
    assert data["paper"]["fabrik"]["mean_iterations"] == pytest.approx(6.9485)
    assert data["paper"]["ccd"]["mean_iterations"] == pytest.approx(11.66467)
    assert data["paper"]["fabrik"]["ms_per_solve"] == pytest.approx(62.16)
    assert data["paper"]["ccd"]["ms_per_solve"] == pytest.approx(66.03)
    assert data["paper"]["fabrik"]["ms_per_iteration"] == pytest.approx(8.685)
    assert data["paper"]["ccd"]["ms_per_iteration"] == pytest.approx(5.3075)
    for key in ("cpu", "cores", "python", "numpy", "dqfabrik", "date"):
        assert data["machine"][key]
    assert data["settings"]["tolerance_m"] == 0.01
    assert data["settings"]["refine"] is False and data["settings"]["fold_orientation"] is False
    assert data["database"]["n"] == 48


def test_table1_reports_default_settings_arms_and_near_base(table1):
    """table1 also gives default settings, puma560 and iiwa7 at 1 mm, and near-base bins."""
    data, _ = table1
    for method in ("fabrik", "ccd"):
        row = data["default_settings"][method]
        assert 0.9 <= row["success_rate"] <= 1.0 and row["ms_per_solve"] > 0
    assert set(data["arms"]) == {"puma560", "iiwa7"}
    for arm in data["arms"].values():
        assert arm["tolerance_m"] == 0.001 and arm["n_targets"] == 4
        keys = {"position/paper", "position/default", "pose/paper", "pose/default"}
        assert set(arm["rows"]) == keys
        for block in arm["rows"].values():
            for method in ("fabrik", "ccd"):
                row = block[method]
                assert 0.0 <= row["success_rate"] <= 1.0
                assert row["mean_iterations"] >= 1 and row["ms_per_solve"] > 0
    bins = data["near_base"]["by_distance_from_base"]
    assert sum(bins["count"]) == 48
    assert len(bins["fabrik_mean_iterations"]) == len(bins["edges_m"]) - 1


def test_table1_measures_the_jacobian_methods_in_the_default_settings(table1):
    """The Jacobian methods the paper names get Table 1's figures beside FABRIK and CCD, once
    (in the default settings: the paper's stages change nothing of theirs), on the SCARA and
    on the arms, and the printed tables show them."""
    data, _ = table1
    jac = ("dls", "pseudo-inverse", "jacobian-transpose")
    assert list(data["default_settings"]) == ["fabrik", "ccd", *jac]
    for method in jac:
        row = data["default_settings"][method]
        assert 0.0 <= row["success_rate"] <= 1.0 and row["mean_iterations"] >= 1
    for arm in data["arms"].values():
        for key, block in arm["rows"].items():
            want = ["fabrik", "ccd"] + (list(jac) if key.endswith("/default") else [])
            assert list(block) == want, key
    text = experiments.format_table1(data)
    for label in ("DLS", "Pseudo-inverse", "Jacobian transpose"):
        assert label in text


def test_table1_text_names_both_timings_and_the_machine(table1):
    """The printed table shows the paper's rows, says which timing is which, names the machine."""
    data, _ = table1
    text = experiments.format_table1(data)
    assert "62.16" in text and "66.03" in text and "8.685" in text
    assert "solve_batch()" in text and "solve()" in text
    assert "machine:" in text and data["machine"]["cpu"] in text


# ------------------------------------------------------------------------ other figures


def test_figure4_errors_fall_for_both_methods(figure4):
    """figure4 JSON: per-iteration errors for both methods, falling below 0.01 m."""
    data, _ = figure4
    for method in ("fabrik", "ccd"):
        r = data[method]
        errs = np.array(r["position_error_m"])
        assert len(r["iteration"]) == len(errs) >= 2
        assert errs[-1] < errs[0]
        assert r["iterations_to_table1_tolerance"] >= 1
        assert r["final_position_error_m_yourdfpy"] < 0.01


def test_circle_follows_every_point(circle):
    """circle JSON: 36 and 12 points, per-point iterations and errors for both methods."""
    data, _ = circle
    assert set(data["steps"]) == {"10", "30"}
    for step, points in (("10", 36), ("30", 12)):
        block = data["steps"][step]
        assert block["points"] == points
        for setting in ("paper", "default"):
            for method in ("fabrik", "ccd"):
                r = block[setting][method]
                assert len(r["iterations"]) == len(r["position_error_m"]) == points
                assert 0.0 <= r["success_rate"] <= 1.0
                assert r["tip_path_over_target_path"] >= 0.9


def test_models_trace_position_and_orientation(models):
    """models JSON: the three Figure 7 arms, per-iteration position and orientation errors."""
    data, _ = models
    assert list(data["robots"]) == ["kuka_kr_z5", "kuka_kr_y5", "puma560"]
    for name, block in data["robots"].items():
        target = np.array(block["target_pose"])
        chain = dqfabrik.robots.load(name)
        start = chain.fk(chain.default_q())
        z_turn = start[:3, :3].T @ target[:3, :3]
        # the target frame is the start frame turned 90 deg about the base z axis
        np.testing.assert_allclose(
            target[:3, :3] @ start[:3, :3].T @ [1, 0, 0], [0, 1, 0], atol=1e-9
        )
        assert abs(np.trace(z_turn) - 1.0) < 1e-9  # a 90-degree rotation
        for setting in ("paper", "default"):
            for method in ("fabrik", "ccd"):
                r = block[setting][method]
                n = len(r["trace_iteration"])
                assert (
                    n == len(r["trace_position_error_m"]) == len(r["trace_orientation_error_rad"])
                )
                assert n >= 2 and isinstance(r["success"], bool)
        assert block["default"]["fabrik"]["success"]


def test_peers_compares_ikpy_on_the_same_targets():
    """peers: FABRIK, CCD and ikpy rows on each arm, both target kinds."""
    pytest.importorskip("ikpy")
    data, _ = experiments.run_peers(2, seed=0, arms=("puma560", "iiwa7"), progress=False)
    assert data["ikpy"].startswith("ikpy defaults")
    for block in data["robots"].values():
        for kind in ("position", "pose"):
            assert set(block[kind]) == {"fabrik", "ccd", "ikpy"}
            for row in block[kind].values():
                assert 0.0 <= row["success_rate"] <= 1.0 and row["median_ms_per_solve"] > 0
    assert "ikpy" in experiments.format_peers(data)


def test_peers_without_ikpy_skips_cleanly(monkeypatch):
    """Without ikpy, peers still runs FABRIK and CCD and says ikpy was skipped and how to get it."""
    monkeypatch.setattr(experiments, "ikpy_missing", lambda: "ikpy is not installed; pip install")
    data, _ = experiments.run_peers(1, seed=0, arms=("puma560",), progress=False)
    assert data["ikpy"].startswith("skipped")
    assert set(data["robots"]["puma560"]["position"]) == {"fabrik", "ccd"}
    assert "skipped" in experiments.format_peers(data)


def test_bench_all_runs_every_subcommand(tmp_path, monkeypatch):
    """'bench all' runs every benchmark and writes one JSON with a section for each."""
    calls = []

    def fake(name):
        def run(**kwargs):
            calls.append((name, kwargs))
            return {"name": name}, {}

        return run

    fakes = {
        name: bench.Benchmark(name, b.help, fake(name), lambda d: d["name"], None)
        for name, b in bench.BENCHMARKS.items()
    }
    monkeypatch.setattr(bench, "BENCHMARKS", fakes)
    path = tmp_path / "all.json"
    assert cli.main(["bench", "all", "--targets", "30", "--json", str(path), "--no-plots"]) == 0
    data = json.loads(path.read_text())
    assert [c[0] for c in calls] == list(bench.BENCHMARKS)
    assert (
        dict(calls)["table1"]["n"] == 30 and dict(calls)["peers"]["n"] == cli.DEFAULT_PEER_TARGETS
    )
    assert set(data) == {*bench.BENCHMARKS, "seconds"}


# ------------------------------------------------------------------------------- plots


@pytest.mark.skipif(not HAS_MATPLOTLIB, reason="matplotlib (the bench extra) is not installed")
def test_plots_are_written(table1, figure4, circle, models):
    """With matplotlib, each figure subcommand writes its PNG."""
    for (_, out), name in (
        (table1, "table1_near_base.png"),
        (figure4, "figure4_error_per_iteration.png"),
        (circle, "figure6_circle.png"),
        (models, "figure7_models.png"),
    ):
        png = out / name
        assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_missing_matplotlib_is_said_clearly(tmp_path, monkeypatch, capsys):
    """Without matplotlib: --plots DIR fails naming the extra; by default the run goes on."""
    monkeypatch.setattr(
        plots, "matplotlib_missing", lambda: "matplotlib is not installed; '.[bench]'"
    )
    path = tmp_path / "f.json"
    status = cli.main(["bench", "figure4", "--plots", str(tmp_path), "--json", str(path)])
    assert status == 2 and "[bench]" in capsys.readouterr().err and not path.exists()
    assert cli.main(["bench", "figure4", "--json", str(path), "--quiet"]) == 0
    assert "matplotlib is not installed" in capsys.readouterr().err
    assert path.exists() and not list(tmp_path.glob("*.png"))


# --------------------------------------------------------------------------------- cli


def test_help_lists_the_commands(capsys):
    """'dqfabrik --help' names bench; 'dqfabrik bench --help' lists every subcommand."""
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    assert "bench" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["bench", "--help"])
    text = capsys.readouterr().out
    for name in (*bench.BENCHMARKS, "all", "--targets", "--seed", "--json", "--plots"):
        assert name in text
    assert cli.main([]) == 2


def test_bad_arguments_are_refused(capsys):
    """An unknown subcommand or a non-positive --targets is refused with a message."""
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "nope"])
    assert exc.value.code == 2
    assert cli.main(["bench", "table1", "--targets", "0", "--no-plots"]) == 2
    assert "--targets" in capsys.readouterr().err


def test_package_imports_without_optional_extras():
    """dqfabrik, dqfabrik.bench and dqfabrik.cli import with matplotlib, ikpy and viser absent."""
    code = (
        "import sys\n"
        "for m in ('matplotlib', 'ikpy', 'viser'): sys.modules[m] = None\n"
        "import dqfabrik, dqfabrik.bench, dqfabrik.cli\n"
        "from dqfabrik.bench.plots import matplotlib_missing\n"
        "from dqfabrik.bench.peers import ikpy_missing\n"
        "assert matplotlib_missing() and ikpy_missing()\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_module_runs_as_a_script():
    """'python -m dqfabrik.cli --help' works (the console script's entry point)."""
    out = subprocess.run(
        [sys.executable, "-m", "dqfabrik.cli", "bench", "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    assert "table1" in out.stdout


def test_rates_rows_fields_and_ranges():
    """'rates' gives every row for each robot with rates in [0, 1] and positive figures."""
    from dqfabrik.bench.rates import RATE_ROWS, format_rates, run_rates

    data, _ = run_rates(n=4, timed=2, names=("puma560",), progress=False)
    rows = data["robots"]["puma560"]
    assert len(rows) == len(RATE_ROWS)
    for row in rows:
        assert 0.0 <= row["success_rate"] <= 1.0
        assert row["mean_iterations"] >= 0 and row["median_ms_per_solve"] > 0
    assert {r["settings"] for r in rows} == {"default", "paper", "no refine", "jacobian"}
    text = format_rates(data)
    assert "puma560" in text and "default settings" in text


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["table1", "--seed", "-1"], "--seed -1: must be >= 0"),
        (["table1", "--targets", "99999999999"], "above the ceiling of 1,000,000"),
        (["table1", "--targets", "99999999999"], "273 TiB of memory"),
        (["peers", "--targets", "2000000"], "5.59 GiB of memory"),
        (["table1", "--targets", "48", "--arm-targets", "1000001"], "--arm-targets 1,000,001"),
        (["all", "--peer-targets", "1000001"], "--peer-targets"),
    ],
)
def test_bad_counts_are_one_line_errors(capsys, tmp_path, args, words):
    """A negative seed or a target count over the ceiling (with the memory it would take):
    exit code 2, one line, before anything runs."""
    status = cli.main(["bench", *args, "--no-plots", "--json", str(tmp_path / "x.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and words in err[0], err
    assert not (tmp_path / "x.json").exists()


def _bad_paths(tmp_path):
    (tmp_path / "file.txt").write_text("x")
    ro = tmp_path / "ro"
    ro.mkdir()
    return {
        "json_folder": (["--json", str(tmp_path), "--no-plots"], "is a folder"),
        "json_slash": (["--json", f"{tmp_path}/new/", "--no-plots"], "is a folder"),
        "json_under_file": (
            ["--json", str(tmp_path / "file.txt" / "x.json"), "--no-plots"],
            "not a folder",
        ),
        "json_in_proc": (["--json", "/proc/no/such/x.json", "--no-plots"], "cannot write"),
        "plots_file": (["--plots", str(tmp_path / "file.txt")], "not a folder"),
        "plots_in_proc": (["--plots", "/proc/no/such"], "cannot write"),
    }


@pytest.mark.parametrize(
    "case",
    ["json_folder", "json_slash", "json_under_file", "json_in_proc", "plots_file", "plots_in_proc"],
)
def test_unwritable_outputs_are_one_line_errors(capsys, tmp_path, monkeypatch, case):
    """--json naming a folder or a place no file can be made, an unwritable --plots folder:
    exit code 2 with one line, and the benchmark does not run first."""
    monkeypatch.setattr(plots, "matplotlib_missing", lambda: None)
    ran = []
    monkeypatch.setattr(
        bench,
        "BENCHMARKS",
        {"figure4": bench.Benchmark("figure4", "", lambda **k: ran.append(1), str, None)},
    )
    args, words = _bad_paths(tmp_path)[case]
    status = cli.main(["bench", "figure4", *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and words in err[0], err
    assert not ran


def test_json_in_a_missing_folder_is_written(tmp_path):
    """A --json path in folders that do not exist yet makes them (like the default bench-out/)."""
    path = tmp_path / "a" / "b" / "fig4.json"
    assert cli.main(["bench", "figure4", "--json", str(path), "--no-plots", "--quiet"]) == 0
    assert path.is_file() and json.loads(path.read_text())


def test_scara_database_needs_targets_and_rings():
    """No targets or no rings is the package's error, not a numpy one (fewer targets than
    rings spread one per ring: tests/test_bench_variants.py)."""
    for kw in ({"n": 0}, {"n": 5, "rings": 0}):
        with pytest.raises(dqfabrik.DQFabrikError, match="need n >= 1 and rings >= 1"):
            bench.scara_database(**kw)
