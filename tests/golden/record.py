"""How the golden snapshot of the solver's answers was recorded (``snapshot.npz``).

It was recorded once from the numpy reference solver (``dqfabrik/fabrik.py``, ``ccd.py``,
``refine.py``: deleted after this snapshot when the solver became one implementation, see
issue 14) and, beside it, from the compiled kernel of the same commit. ``tests/test_golden.py``
checks today's solver against it. A target on which the two old paths already disagreed
(rounding in the last bits changed the iteration count) is *ill-conditioned*: the snapshot
marks it, and the test allows today's solver to differ there.

What is recorded, per case (robot, method, position or pose, paper or default settings, and the
CCD variants): the targets (FK of seeded random joint vectors inside the limits), the start,
and per target the iterations, attempts, convergence and final errors.

It imports the deleted reference, so it runs only at the commit that recorded it:
``git worktree add /tmp/ref d25cd91 && cd /tmp/ref && python -m tests.golden.record``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

SNAPSHOT = Path(__file__).resolve().parent / "snapshot.npz"
N_TARGETS = 12
PAPER = dict(refine=False, fold_orientation=False)
DEFAULT = dict(refine=True, fold_orientation=True)


def cases() -> list[dict]:
    """Every case the snapshot holds, as keyword arguments plus the robot and target kind."""
    import dqfabrik

    out = []
    for robot in dqfabrik.robots.names():
        for kind in ("position", "pose"):
            for method in ("fabrik", "ccd"):
                for name, settings in (("paper", PAPER), ("default", DEFAULT)):
                    out.append(
                        dict(
                            robot=robot,
                            kind=kind,
                            method=method,
                            settings=name,
                            ccd_order="tip-first",
                            ccd_aim="least-squares",
                            **settings,
                        )
                    )
            for order, aim in (("base-first", "least-squares"), ("tip-first", "classic")):
                out.append(
                    dict(
                        robot=robot,
                        kind=kind,
                        method="ccd",
                        settings="paper",
                        ccd_order=order,
                        ccd_aim=aim,
                        **PAPER,
                    )
                )
    return out  # fmt: skip


def targets_of(chain, kind: str, seed: int) -> np.ndarray:
    """``N_TARGETS`` FK targets of the chain: ``(N, 3)`` positions or ``(N, 4, 4)`` poses."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    poses = chain.fk(rng.uniform(lo, hi, size=(N_TARGETS, chain.dof)))
    return poses[:, :3, 3].copy() if kind == "position" else poses


def main() -> None:
    import dqfabrik
    from dqfabrik import _fast
    from dqfabrik.solver import _solve

    dqfabrik.warmup()
    arrays: dict[str, np.ndarray] = {}
    meta = []
    for c, case in enumerate(cases()):
        chain = dqfabrik.robots.load(case["robot"])
        tg = targets_of(chain, case["kind"], seed=c)
        kw = {k: v for k, v in case.items() if k not in ("robot", "kind", "settings")}
        common = dict(q0=None, trace=False, seed=0, orientation=True, limits=True, tol=1e-3,
                      orientation_tol=1e-3, max_iter=None, batch=True)  # fmt: skip
        with _fast.numpy_only():
            ref, _ = _solve(chain, tg, jit=False, **common, **kw)
        if case["ccd_order"] == "tip-first" and case["ccd_aim"] == "least-squares":
            old, _ = _solve(chain, tg, jit=True, **common, **kw)
            assert _fast.last_path == "compiled"
        else:
            old = ref  # the old kernel did not have the CCD variants
        agree = (old.iterations == ref.iterations) & (old.converged == ref.converged)
        arrays[f"c{c}_targets"] = tg
        arrays[f"c{c}_iterations"] = ref.iterations
        arrays[f"c{c}_attempts"] = ref.attempts
        arrays[f"c{c}_converged"] = ref.converged
        arrays[f"c{c}_position_error"] = ref.position_error
        arrays[f"c{c}_orientation_error"] = ref.orientation_error
        arrays[f"c{c}_q"] = ref.q
        arrays[f"c{c}_well_conditioned"] = agree
        meta.append(case)
        print(
            f"{c:3d} {case['robot']:10s} {case['kind']:8s} {case['method']:6s} "
            f"{case['settings']:7s} {case['ccd_order']:10s} {case['ccd_aim']:13s} "
            f"conv {ref.converged.mean():4.2f} it {ref.iterations.mean():6.1f} "
            f"ill {int((~agree).sum())}",
            flush=True,
        )
    import json

    arrays["cases"] = np.array(json.dumps(meta))
    np.savez_compressed(SNAPSHOT, **arrays)
    print(f"wrote {SNAPSHOT} ({SNAPSHOT.stat().st_size / 1e3:.0f} kB)", file=sys.stderr)


if __name__ == "__main__":
    main()
