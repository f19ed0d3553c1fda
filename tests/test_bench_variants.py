"""``dqfabrik bench ccd-variants``: CCD readings of Table 1 beside the paper's figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dqfabrik
from dqfabrik import cli
from dqfabrik.bench import joint_updates, plots, scara_database
from dqfabrik.bench.runner import SETTINGS, run_each
from dqfabrik.bench.variants import CCD_VARIANTS, format_ccd_variants

N = 24
HAS_MATPLOTLIB = plots.matplotlib_missing() is None


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    out = tmp_path_factory.mktemp("variants")
    path = out / "v.json"
    args = ["bench", "ccd-variants", "--targets", str(N), "--arm-targets", "2", "--quiet"]
    plots = ["--plots", str(out)] if HAS_MATPLOTLIB else ["--no-plots"]
    assert cli.main([*args, "--json", str(path), *plots]) == 0
    if HAS_MATPLOTLIB:
        assert (out / "ccd_variants.png").read_bytes()[:4] == b"\x89PNG"
    return json.loads(path.read_text())


def test_variants_json_has_every_variant_beside_the_paper(variants):
    """Every variant and FABRIK has iterations, joint updates, success and time; the paper's
    figures are there to compare with."""
    assert variants["paper"] == {"fabrik_mean_iterations": 6.9485, "ccd_mean_iterations": 11.66467}
    assert set(variants["scara"]) == {"fabrik", *(k for k, _, _ in CCD_VARIANTS)}
    for row in variants["scara"].values():
        assert row["success_rate"] == 1.0
        assert row["mean_joint_updates"] >= row["mean_iterations"] > 0
        assert row["ms_per_iteration"] > 0
    assert set(variants["arms"]) == {"puma560", "iiwa7"}
    text = format_ccd_variants(variants)
    assert "11.66" in text and "CCD base-first" in text and "machine:" in text


def test_variants_ccd_row_is_table1s(variants):
    """The tip-first CCD row is Table 1's CCD run (same targets, seeds and settings)."""
    chain = dqfabrik.robots.load("scara")
    db = scara_database(N, 0, chain=chain)
    run = run_each(chain, db.positions, method="ccd", tol=0.01, **SETTINGS["paper"])
    mean = variants["scara"]["ccd"]["mean_iterations"]
    assert mean == pytest.approx(run.iterations.mean(), abs=1e-4)


def test_classic_aim_changes_nothing_on_table1(variants):
    """Position targets: the classic aim is the least-squares aim with one point."""
    s = variants["scara"]
    for key in ("mean_iterations", "mean_joint_updates", "success_rate"):
        assert s["ccd-classic"][key] == s["ccd"][key]
        assert s["ccd-classic-base-first"][key] == s["ccd-base-first"][key]


def test_joint_updates_count_single_turns_to_tolerance():
    """A 2-joint CCD sweep is two updates: a solve that converges in k sweeps without restart
    needs 2k - 1 or 2k updates; a target reached at the start needs none."""
    chain = dqfabrik.robots.load("scara")
    db = scara_database(12, 3, chain=chain)
    for target in db.positions:
        res = dqfabrik.solve(chain, target, method="ccd", tol=0.01, refine=False, trace="joint")
        if res.attempts == 1 and res.converged:
            assert 2 * res.iterations - 1 <= joint_updates(res.trace, 0.01) <= 2 * res.iterations
    tip = chain.fk(chain.default_q())[:3, 3]
    res = dqfabrik.solve(chain, tip, method="ccd", tol=0.01, trace="joint")
    assert joint_updates(res.trace, 0.01) == 0
    assert np.all(res.trace.joint == -1)


def test_small_scara_database_spreads_over_the_rings():
    """Fewer targets than rings: one target in each of rings spread from the base outward
    (the experiment runner asks for small databases too)."""
    db = scara_database(5, 0)
    assert len(db) == 5 and db.ring.tolist() == [0, 6, 12, 17, 23]
    assert db.distance_from_base.min() < 0.15 and db.distance_from_base.max() > 0.65
