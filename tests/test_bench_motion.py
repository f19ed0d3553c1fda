"""``dqfabrik bench motion`` (issue 17): joint travel for every method the paper names, the
Jacobian methods once (in the default settings, where the paper's stages change nothing of
theirs), each row's success judged by yourdfpy's forward kinematics."""

from __future__ import annotations

from dqfabrik.bench.motion import format_motion, run_motion


def test_motion_measures_every_method():
    data, raw = run_motion(48, arm_targets_n=3, arms=("puma560",), progress=False)
    for key, block in data["rows"].items():
        setting = key.rsplit("/", 1)[1]
        want = ["fabrik", "ccd"] + (
            ["dls", "pseudo-inverse", "jacobian-transpose"] if setting == "default" else []
        )
        assert list(block) == want, key
        for method, row in block.items():
            assert 0.0 <= row["success_rate"] <= 1.0
            assert len(raw["motions"][key][method]) == (48 if key.startswith("scara") else 3)
    text = format_motion(data)
    for label in ("FABRIK", "CCD", "DLS", "Pseudo-inverse", "Jacobian transpose"):
        assert label in text
