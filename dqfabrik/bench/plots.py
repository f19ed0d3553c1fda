"""PNG plots of the benchmarks (matplotlib, an optional extra, imported only here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import dq

__all__ = [
    "matplotlib_missing",
    "plot_ccd_variants",
    "plot_circle",
    "plot_experiment",
    "plot_figure4",
    "plot_models",
    "plot_motion",
    "plot_table1",
]

COLORS = {"fabrik": "tab:blue", "ccd": "tab:orange"}
LABELS = {"fabrik": "DQ FABRIK", "ccd": "DQ CCD"}


def matplotlib_missing() -> str | None:
    """``None`` if matplotlib imports, else a message saying how to install it."""
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        return (
            f"matplotlib is not installed ({exc}), so no plots are written; install the bench "
            "extra: pip install -e '.[bench]'"
        )
    return None


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    _plt().close(fig)
    return path


def _footer(fig, machine: dict) -> None:
    fig.text(
        0.01,
        -0.01,
        f"{machine['cpu']}, {machine['cores']} cores; Python {machine['python']}, numpy "
        f"{machine['numpy']}, dqfabrik {machine['dqfabrik']}; {machine['date'][:10]}",
        fontsize=7,
        color="0.4",
        va="top",
    )


def plot_table1(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Iterations against distance from the base and from the start tip (the near-base plot)."""
    plt = _plt()
    db = raw["database"]
    runs = raw["runs"]
    rng = np.random.default_rng(0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True, layout="constrained")
    for ax, values, key, xlabel in (
        (
            axes[0],
            db.distance_from_base,
            "by_distance_from_base",
            "distance of target from base axis (m)",
        ),
        (
            axes[1],
            db.distance_from_start,
            "by_distance_from_start",
            "distance of target from start tip (m)",
        ),
    ):
        bins = data["near_base"][key]
        edges = np.array(bins["edges_m"])
        mids = 0.5 * (edges[1:] + edges[:-1])
        for method in ("fabrik", "ccd"):
            it = runs[method].iterations
            jitter = rng.uniform(-0.25, 0.25, len(it))
            ax.scatter(values, it + jitter, s=2, alpha=0.12, color=COLORS[method], rasterized=True)
            means = np.array(
                [np.nan if m is None else m for m in bins[f"{method}_mean_iterations"]]
            )
            overall = data[method]["mean_iterations"]
            ax.plot(
                mids,
                means,
                "o-",
                color=COLORS[method],
                lw=2,
                label=f"{LABELS[method]}: mean per bin (overall {overall:.2f})",
            )
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("iterations (log; dots: every target)")
    axes[0].legend(loc="upper right", fontsize=8)
    n = data["database"]["n"]
    fig.suptitle(
        f"Table 1 database ({n} SCARA targets, tol 0.01 m, the paper's method, q0 = zeros): "
        "iterations against distance",
        fontsize=10,
    )
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "table1_near_base.png")]


def _arm_xy(frames: np.ndarray) -> np.ndarray:
    """``(dof + 2, 2)`` planar points of a SCARA trace row: base axis, joints, tip."""
    pts = dq.translation(frames)[:, :2]
    return np.concatenate([np.zeros((1, 2)), pts], axis=0)


def plot_figure4(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Figure 4 (error per iteration, log scale) with Figure 5 (the poses of each iteration)."""
    plt = _plt()
    fig, axes = plt.subplots(
        1, 3, figsize=(14, 4.6), gridspec_kw={"width_ratios": [1.3, 1, 1]}, layout="constrained"
    )
    ax = axes[0]
    for method in ("fabrik", "ccd"):
        r = data[method]
        reached = r["iterations_to_table1_tolerance"]
        ax.semilogy(
            r["iteration"],
            r["position_error_m"],
            "o-",
            ms=3,
            color=COLORS[method],
            label=f"{LABELS[method]} ({reached} it. to 0.01 m)",
        )
    ax.axhline(data["table1_tolerance_m"], color="0.3", ls="--", lw=1)
    ax.text(0.5, data["table1_tolerance_m"] * 1.15, "Table 1 tolerance 0.01 m", fontsize=8)
    ax.set_xlabel("iteration")
    ax.set_ylabel("position error (m, log)")
    ax.set_title("Figure 4: error against iteration", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    target = raw["target"]
    for ax, method in zip(axes[1:], ("fabrik", "ccd")):
        tr = raw["traces"][method]
        rows = np.flatnonzero(~np.isnan(tr.q).any(axis=1))
        last_it = data[method]["iterations_to_table1_tolerance"] or int(tr.iteration.max())
        rows = rows[tr.iteration[rows] <= last_it]
        for k, i in enumerate(rows):
            xy = _arm_xy(tr.frames[i])
            shade = 0.25 + 0.75 * k / max(len(rows) - 1, 1)
            ax.plot(xy[:, 0], xy[:, 1], "-o", ms=3, lw=1.4, color=COLORS[method], alpha=shade)
            ax.annotate(str(tr.iteration[i]), xy[-1], fontsize=7, color="0.25")
        ax.plot(*target[:2], "kx", ms=9, mew=2, label="target")
        ax.plot(0, 0, "ks", ms=6)
        ax.set_aspect("equal")
        ax.set_xlim(-0.75, 0.75)
        ax.set_ylim(-0.45, 0.75)
        ax.grid(True, alpha=0.3)
        ax.set_title(f"Figure 5: {LABELS[method]} pose per iteration (to 0.01 m)", fontsize=10)
        ax.set_xlabel("x (m)")
    axes[1].set_ylabel("y (m)")
    axes[1].legend(fontsize=8, loc="lower left")
    t = data["target_m"]
    fig.suptitle(
        f"SCARA, target ({t[0]:.3f}, {t[1]:.3f}) m in the arm plane, paper, q0 = zeros",
        fontsize=10,
    )
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "figure4_error_per_iteration.png")]


def plot_circle(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Figure 6: the tip's trajectory over every iteration while following the circle."""
    plt = _plt()
    steps = list(raw["steps"])
    fig, axes = plt.subplots(len(steps), 2, figsize=(10, 3.6 * len(steps)), layout="constrained")
    axes = np.atleast_2d(axes)
    center, radius = raw["center"], raw["radius"]
    circle = center[:2] + radius * np.stack(
        [np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200))], axis=1
    )
    letters = iter("abcd")
    for row, step in enumerate(steps):
        pts = raw["steps"][step]["points"]
        block = data["steps"][str(step)]["paper"]
        for col, method in enumerate(("fabrik", "ccd")):
            ax = axes[row, col]
            path = raw["steps"][step][("paper", method)]["path"]
            ax.plot(circle[:, 0], circle[:, 1], color="0.7", ls="--", lw=1)
            ax.plot(
                path[:, 0], path[:, 1], "-", color=COLORS[method], lw=1.2, label="tip trajectory"
            )
            ax.plot(path[:, 0], path[:, 1], ".", color=COLORS[method], ms=3)
            ax.plot(pts[:, 0], pts[:, 1], "kx", ms=6, label="targets")
            ax.plot(0, 0, "ks", ms=6)
            r = block[method]
            ax.set_title(
                f"({next(letters)}) {LABELS[method]}, points {step} deg apart\n"
                f"tip path / target path {r['tip_path_over_target_path']:.2f}, "
                f"mean {r['mean_iterations']:.1f} it., max {r['max_iterations']}",
                fontsize=9,
            )
            ax.set_aspect("equal")
            ax.grid(True, alpha=0.3)
            ax.set_xlim(-0.3, 0.8)
            ax.set_ylim(-0.35, 0.35)
            if row == 0 and col == 0:
                ax.legend(fontsize=8, loc="upper left")
    fig.suptitle(
        "Figure 6: following a circle, SCARA, tol 0.01 m, the paper's method, q0 = previous q",
        fontsize=10,
    )
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "figure6_circle.png")]


def plot_models(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Figure 7: position and orientation error per iteration on the three arms."""
    plt = _plt()
    names = list(data["robots"])
    fig, axes = plt.subplots(
        2, len(names), figsize=(4.8 * len(names), 7.5), squeeze=False, layout="constrained"
    )
    for col, name in enumerate(names):
        for row, setting in enumerate(("paper", "default")):
            ax = axes[row, col]
            for method, style in (("fabrik", "-"), ("ccd", ":")):
                r = data["robots"][name][setting][method]
                its = r["trace_iteration"]
                pos = np.maximum(r["trace_position_error_m"], 1e-9)
                ori = np.maximum(r["trace_orientation_error_rad"], 1e-9)
                lw = 1.6 if method == "fabrik" else 1.0
                ax.semilogy(
                    its, pos, style, color="tab:blue", lw=lw, label=f"{LABELS[method]} position (m)"
                )
                ax.semilogy(
                    its,
                    ori,
                    style,
                    color="tab:red",
                    lw=lw,
                    label=f"{LABELS[method]} orientation (rad)",
                )
            ax.axhline(1e-3, color="0.3", ls="--", lw=0.8)
            f = data["robots"][name][setting]["fabrik"]
            c = data["robots"][name][setting]["ccd"]
            ax.set_title(
                f"{name}, {setting}\nFABRIK {f['iterations']} it. "
                f"({'ok' if f['success'] else 'FAILED'}), CCD {c['iterations']} it. "
                f"({'ok' if c['success'] else 'FAILED'})",
                fontsize=9,
            )
            ax.grid(True, which="both", alpha=0.3)
            ax.set_xlabel("iteration")
            if col == 0:
                ax.set_ylabel("error (log)")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(
        "Figure 7: target = start tip frame turned 90 deg about z, moved (0, +0.15, -0.15) m; "
        "tolerance 1 mm / 1 mrad (dashed); a trace shows the attempt that holds the answer",
        fontsize=10,
    )
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "figure7_models.png")]


def plot_motion(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """The motion claim: mean joint travel per iteration (the paper's "excessive movement at
    the beginning") and the spread of the tip's path over the straight line, per row."""
    plt = _plt()
    keys = list(data["rows"])
    fig, axes = plt.subplots(1, 2, figsize=(14, 0.9 + 0.32 * len(keys) + 3), layout="constrained")
    ax = axes[0]
    shown = [k for k in keys if k.endswith("paper") and "/pose/" not in k] + [
        k for k in keys if "/pose/" in k and k.endswith("paper")
    ]
    shown = shown[:6]
    cmap = plt.get_cmap("tab10")
    for c, key in enumerate(shown):
        for method, style in (("fabrik", "-o"), ("ccd", ":s")):
            prof = data["rows"][key][method].get("profile_mean_travel_rad") or []
            its = [i + 1 for i, v in enumerate(prof) if v is not None]
            vals = [v for v in prof if v is not None]
            label = f"{key.replace('/paper', '')} {LABELS[method]}"
            ax.semilogy(its, vals, style, color=cmap(c), ms=3, lw=1.3, label=label)
    ax.set_xlabel("iteration")
    ax.set_ylabel("mean joint travel in the iteration (rad, log)")
    ax.set_title(
        "Joint travel per iteration, the paper's method (solid FABRIK, dotted CCD)", fontsize=10
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6.5, ncol=2)

    ax = axes[1]
    pos = np.arange(len(keys))
    for off, method in ((-0.18, "fabrik"), (0.18, "ccd")):
        series = []
        for key in keys:
            ratios = np.array([m.tip_path_ratio for m in raw["motions"][key][method]])
            series.append(ratios[np.isfinite(ratios)])
        ax.boxplot(
            series,
            positions=pos + off,
            widths=0.3,
            orientation="horizontal",
            showfliers=False,
            patch_artist=True,
            boxprops={"facecolor": COLORS[method], "alpha": 0.6},
            medianprops={"color": "k"},
        )
    ax.set_yticks(pos, keys, fontsize=7)
    ax.axvline(1.0, color="0.3", ls="--", lw=0.8)
    ax.set_xlabel("tip path over the iterations / straight line to the target (1 = straight)")
    ax.set_title(
        "Tip path over straight line (boxes 25-75 %, whiskers 1.5 IQR): blue FABRIK, orange CCD",
        fontsize=10,
    )
    ax.grid(True, which="both", axis="x", alpha=0.3)
    ax.invert_yaxis()
    fig.suptitle("The paper's smoother-motion claim, measured (dqfabrik bench motion)", fontsize=11)
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "motion.png")]


def plot_experiment(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Iteration histograms of both methods, one panel per robot and settings."""
    plt = _plt()
    keys = list(data["runs"])
    cols = 2
    rows = max(1, (len(keys) + cols - 1) // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(11, 3.2 * rows), squeeze=False, layout="constrained"
    )
    for ax, key in zip(axes.flat, keys):
        h = data["runs"][key]["histograms"]
        edges = np.array(h["edges"])
        width = np.diff(edges)
        for method in ("fabrik", "ccd"):
            s = data["runs"][key]["summary"][method]
            ax.stairs(
                np.array(h[method]) / width,  # per iteration count: the bins widen past 40
                edges,
                color=COLORS[method],
                lw=1.6,
                label=f"{LABELS[method]} (mean {s['mean_iterations']:.2f})",
            )
        ax.set_xscale("symlog", linthresh=40)
        ax.set_title(f"{key}: {data['runs'][key]['n_targets']} targets", fontsize=9)
        ax.set_xlabel("iterations")
        ax.set_ylabel("targets per iteration count")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(keys) :]:
        ax.set_visible(False)
    fig.suptitle("Experiment: iterations per target, both methods (dqfabrik bench experiment)")
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "experiment_histograms.png")]


def plot_ccd_variants(data: dict, raw: dict, outdir: Path) -> list[Path]:
    """Mean iterations against distance from the base for FABRIK and each CCD variant on the
    Table 1 database, with the paper's overall means as reference lines."""
    plt = _plt()
    db = raw["database"]
    r = db.distance_from_base
    edges = np.linspace(db.r_min, db.r_max, 13)
    mids = 0.5 * (edges[1:] + edges[:-1])
    idx = np.clip(np.digitize(r, edges) - 1, 0, len(edges) - 2)
    fig, ax = plt.subplots(figsize=(8.5, 4.6), layout="constrained")
    labels = {"fabrik": "DQ FABRIK"} | {k: v["label"] for k, v in data["variants"].items()}
    styles = {
        "fabrik": ("tab:blue", "-o"),
        "ccd": ("tab:orange", "-s"),
        "ccd-base-first": ("tab:red", "-^"),
        "ccd-classic": ("tab:orange", ":"),
        "ccd-classic-base-first": ("tab:red", ":"),
    }
    for key, its in raw["iterations"].items():
        means = [its[idx == b].mean() if np.any(idx == b) else np.nan for b in range(len(mids))]
        color, style = styles.get(key, ("0.5", "-"))
        overall = data["scara"][key]["mean_iterations"]
        ax.plot(
            mids, means, style, color=color, ms=4, lw=1.5, label=f"{labels[key]} ({overall:.2f})"
        )
    for key, color in (("fabrik", "tab:blue"), ("ccd", "tab:orange")):
        value = data["paper"][f"{key}_mean_iterations"]
        ax.axhline(value, color=color, ls="--", lw=0.9, alpha=0.7)
        ax.text(db.r_min, value * 1.03, f"paper {LABELS[key]} {value:.2f}", fontsize=7, color=color)
    ax.set_xlabel("distance of target from the base axis (m)")
    ax.set_ylabel("mean iterations")
    ax.set_title(
        f"CCD variants on the Table 1 database ({len(r)} SCARA targets, 0.01 m, the paper's "
        "method); "
        "classic = least squares here",
        fontsize=9,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    _footer(fig, data["machine"])
    return [_save(fig, outdir / "ccd_variants.png")]
