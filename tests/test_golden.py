"""The solver against the golden snapshot of the numpy reference it replaced (issue 14).

``tests/golden/snapshot.npz`` holds, for 84 cases (every shipped robot; FABRIK and CCD;
position and full pose; the paper's method and the default; CCD's base-first and classic
variants), 12 FK targets each and the old reference's answers. The reference was deleted
when the solver became one implementation; this test keeps its answers.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dqfabrik

SNAPSHOT = Path(__file__).resolve().parent / "golden" / "snapshot.npz"
_DATA = np.load(SNAPSHOT)
CASES = json.loads(str(_DATA["cases"]))


# Targets where a half turn is an exact tie, decided by the sign of a 1e-16 rounding residue:
# iiwa7 straight up (its start), base-first CCD; a wrist joint asked to turn by pi (line
# vectors antiparallel to rounding: c = -0.029, s = 1e-17) goes to +120 degrees (its limit)
# here and to -120 in the reference, with the same error; the solves then part ways. The old
# compiled kernel had no base-first CCD, so the snapshot could not mark them.
TIES = {("iiwa7-position-ccd-base-first-least-squares-paper", 7),
        ("iiwa7-position-ccd-base-first-least-squares-paper", 10)}  # fmt: skip


def _case_id(case: dict) -> str:
    variant = "" if case["method"] == "fabrik" else f"-{case['ccd_order']}-{case['ccd_aim']}"
    return f"{case['robot']}-{case['kind']}-{case['method']}{variant}-{case['settings']}"


@pytest.mark.parametrize("c", range(len(CASES)), ids=[_case_id(c) for c in CASES])
def test_matches_the_reference(c: int) -> None:
    """Iterations, attempts and convergence equal the reference's on every target it solved
    well-conditioned, and final errors agree to rounding."""
    case = CASES[c]
    chain = dqfabrik.robots.load(case["robot"])
    opts = {k: case[k] for k in ("method", "refine", "fold_orientation", "ccd_order", "ccd_aim")}
    got = dqfabrik.solve_batch(chain, _DATA[f"c{c}_targets"], **opts)
    keep = _DATA[f"c{c}_well_conditioned"].copy()
    for name, i in TIES:
        if name == _case_id(case):
            keep[i] = False
    np.testing.assert_array_equal(got.iterations[keep], _DATA[f"c{c}_iterations"][keep])
    np.testing.assert_array_equal(got.attempts[keep], _DATA[f"c{c}_attempts"][keep])
    np.testing.assert_array_equal(got.converged[keep], _DATA[f"c{c}_converged"][keep])
    np.testing.assert_allclose(
        got.position_error[keep], _DATA[f"c{c}_position_error"][keep], rtol=1e-6, atol=1e-9
    )
    np.testing.assert_allclose(
        got.orientation_error[keep], _DATA[f"c{c}_orientation_error"][keep], rtol=1e-6, atol=1e-9
    )


def test_table1_means_are_the_readmes():
    """Table 1 on the seeded 7,200-target SCARA database (tolerance 0.01 m, the paper's
    method, q0 = zeros, target i solved with seed i as ``bench table1`` does) keeps the means
    the README reports: FABRIK 5.00, CCD 3.92 (the paper's 6.95 and 11.66 did not
    reproduce; the README explains why)."""
    from dqfabrik.bench import scara_database

    db = scara_database(7200, seed=0)
    chain = dqfabrik.robots.load("scara")
    means = {}
    for method in ("fabrik", "ccd"):
        opt = dqfabrik.PAPER.replace(method=method, tol=0.01)
        # Compiled (waiting for the compile if need be): 14,400 solves as plain Python would
        # take minutes, and both runs give the same answers (tests/test_kernel.py).
        res = [
            dqfabrik.solve(chain, t, opt, seed=i, compiled=True) for i, t in enumerate(db.positions)
        ]
        assert all(r.converged for r in res)
        means[method] = float(np.mean([r.iterations for r in res]))
    assert means["fabrik"] == pytest.approx(5.00, abs=0.005)
    assert means["ccd"] == pytest.approx(3.92, abs=0.005)
