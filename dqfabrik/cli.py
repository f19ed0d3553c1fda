"""The ``dqfabrik`` command line: ``dqfabrik bench SUBCOMMAND`` reproduces the paper's results.

Tables go to stdout, progress and file notes to stderr, JSON and PNG plots to files.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import textwrap
import time
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main"]

DEFAULT_OUT = Path("bench-out")
DEFAULT_TABLE1_TARGETS = 7200
DEFAULT_PEER_TARGETS = 100
MAX_TARGETS = 1_000_000
"""Ceiling on every target count: a million targets already take hours and gigabytes."""
BYTES_PER_TARGET = 3000
"""Peak memory per Table 1 target, measured (121 MB at 240 targets, 141 MB at 7,200)."""

_EXAMPLES = """\
examples:
  dqfabrik bench table1 --targets 720      # a 720-target Table 1 in well under a minute
  dqfabrik bench table1                    # the paper's 7,200 targets
  dqfabrik bench all --json results.json   # everything; plots in bench-out/
"""


def _wrap(text: str) -> str:
    return textwrap.fill(text, 79)


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="dqfabrik",
        description=_wrap(
            "Dual-quaternion FABRIK and CCD inverse kinematics for URDF serial arms. "
            "Use 'dqfabrik bench' to reproduce the paper's experiments (Table 1, Figures 4-7) "
            "and compare with ikpy."
        ),
        epilog=_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"dqfabrik {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench = commands.add_parser(
        "bench",
        help="reproduce the paper's experiments: tables on stdout, JSON and PNG plots on disk",
        description=_wrap(
            "Run a benchmark, print its table (with the machine it ran on), write its JSON and "
            "plots. Successes are checked with yourdfpy forward kinematics of the returned "
            "joints. Plots need matplotlib and 'peers' needs ikpy: pip install -e '.[bench]'."
        ),
        epilog=_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from .bench import BENCHMARKS

    lines = [
        textwrap.fill(b.help, 79, initial_indent=f"  {name:<8} ", subsequent_indent=" " * 11)
        for name, b in BENCHMARKS.items()
    ]
    lines.append("  all      every benchmark above, in that order")
    bench.description += "\n\nsubcommands:\n" + "\n".join(lines)
    bench.add_argument(
        "subcommand",
        choices=[*BENCHMARKS, "all"],
        metavar="SUBCOMMAND",
        help="which benchmark to run (listed above)",
    )
    bench.add_argument(
        "--targets",
        type=int,
        default=None,
        metavar="N",
        help=(
            f"table1: database size (default {DEFAULT_TABLE1_TARGETS}; the arm rows use N/10); "
            f"peers: targets per arm (default {DEFAULT_PEER_TARGETS}); "
            "all: the table1 size. figure4, circle and models have fixed targets"
        ),
    )
    bench.add_argument("--seed", type=int, default=0, metavar="S", help="target seed (default 0)")
    bench.add_argument(
        "--json",
        type=str,  # not Path: a trailing "/" (a folder) must be seen
        default=None,
        metavar="PATH",
        help="write the results as JSON here (default: bench-out/SUBCOMMAND.json)",
    )
    bench.add_argument(
        "--plots",
        type=Path,
        default=None,
        metavar="DIR",
        help="write PNG plots here (default: bench-out/; needs matplotlib)",
    )
    bench.add_argument("--no-plots", action="store_true", help="write no plots")
    bench.add_argument(
        "--arm-targets",
        type=int,
        default=None,
        metavar="N",
        help="table1: targets per arm for the puma560 and iiwa7 rows (default max(20, N/10))",
    )
    bench.add_argument(
        "--peer-targets",
        type=int,
        default=None,
        metavar="N",
        help=f"all: targets per arm for peers (default {DEFAULT_PEER_TARGETS})",
    )
    bench.add_argument("--quiet", action="store_true", help="no progress bars on stderr")
    return parser


def _kwargs(name: str, args: argparse.Namespace) -> dict:
    progress = not args.quiet
    if name == "table1":
        n = args.targets if args.targets is not None else DEFAULT_TABLE1_TARGETS
        return {"n": n, "seed": args.seed, "arm_targets_n": args.arm_targets, "progress": progress}
    if name == "peers":
        if args.subcommand == "all":
            n = args.peer_targets if args.peer_targets is not None else DEFAULT_PEER_TARGETS
        else:
            n = args.targets if args.targets is not None else DEFAULT_PEER_TARGETS
        return {"n": n, "seed": args.seed, "progress": progress}
    if name == "rates":
        n = args.targets if args.subcommand == "rates" and args.targets is not None else 300
        return {"n": n, "progress": progress}
    if name == "speed":
        n = args.targets if args.subcommand == "speed" and args.targets is not None else 300
        return {"n": n, "progress": progress}
    if name in ("ccd-variants", "motion", "experiment"):
        # --targets for the subcommand run alone (None: its own default); --arm-targets too
        n = args.targets if args.subcommand == name else None
        kw = {"n": n, "seed": args.seed, "arm_targets_n": args.arm_targets, "progress": progress}
        if name == "experiment":  # its CSVs go beside the JSON
            kw["csv_dir"] = Path(args.json).parent if args.json else DEFAULT_OUT
        return kw
    return {"progress": progress}


def _bench(args: argparse.Namespace) -> int:
    from .bench import BENCHMARKS

    names = list(BENCHMARKS) if args.subcommand == "all" else [args.subcommand]
    problem = _check_counts(args)
    if problem is not None:
        print(f"dqfabrik bench: {problem}", file=sys.stderr)
        return 2
    plot_dir = None
    if not args.no_plots:
        from .bench.plots import matplotlib_missing

        missing = matplotlib_missing()
        if missing and args.plots is not None:
            print(f"dqfabrik bench: --plots {args.plots}: {missing}", file=sys.stderr)
            return 2
        if missing:
            print(f"dqfabrik bench: note: {missing}", file=sys.stderr)
        else:
            plot_dir = args.plots if args.plots is not None else DEFAULT_OUT
    json_path = Path(args.json) if args.json else DEFAULT_OUT / f"{args.subcommand}.json"
    # Before the benchmark runs (it may take minutes): the outputs can be written.
    problem = _check_json(args.json, json_path)
    if problem is None and plot_dir is not None:
        problem = _check_folder(plot_dir, "--plots" if args.plots is not None else "plots folder")
    if problem is not None:
        print(f"dqfabrik bench: {problem}", file=sys.stderr)
        return 2

    results: dict[str, dict] = {}
    seconds: dict[str, float] = {}
    t_all = time.perf_counter()
    for name in names:
        bench = BENCHMARKS[name]
        t = time.perf_counter()
        data, raw = bench.run(**_kwargs(name, args))
        seconds[name] = round(time.perf_counter() - t, 2)
        data["seconds"] = seconds[name]
        results[name] = data
        print(bench.format(data))
        print(f"({name} took {seconds[name]:.1f} s)\n", flush=True)
        if plot_dir is not None and bench.plot is not None:
            from .bench import plots

            for path in getattr(plots, bench.plot)(data, raw, plot_dir):
                print(f"dqfabrik bench: wrote {path}", file=sys.stderr)
    total = round(time.perf_counter() - t_all, 2)
    if args.subcommand == "all":
        out = dict(results)
        out["seconds"] = seconds | {"total": total}
        print(f"(all took {total:.1f} s)")
    else:
        out = results[args.subcommand]
    try:
        json_path.write_text(json.dumps(out, indent=1, default=_json_default) + "\n")
    except OSError as exc:
        print(f"dqfabrik bench: cannot write {json_path}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"dqfabrik bench: wrote {json_path}", file=sys.stderr)
    return 0


def _check_counts(args: argparse.Namespace) -> str | None:
    """Why the seed or a target count cannot be used (None: they can)."""
    if args.seed < 0:
        return f"--seed {args.seed}: must be >= 0"
    for flag in ("targets", "arm_targets", "peer_targets"):
        value = getattr(args, flag)
        name = f"--{flag.replace('_', '-')}"
        if value is None:
            continue
        if value < 1:
            return f"{name} must be >= 1"
        if value > MAX_TARGETS:
            return (
                f"{name} {value:,} is above the ceiling of {MAX_TARGETS:,}: it would take about "
                f"{_size(value * BYTES_PER_TARGET)} of memory "
                f"({BYTES_PER_TARGET / 1000:.0f} kB per target, measured)"
            )
    return None


def _size(n_bytes: float) -> str:
    """``n_bytes`` in GiB, TiB or PiB, three significant digits."""
    for unit, scale in (("PiB", 2**50), ("TiB", 2**40)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes / 2**30:.3g} GiB"


def _check_folder(folder: Path, flag: str) -> str | None:
    """Why files cannot be written into ``folder`` (made if missing); None if they can."""
    if folder.exists() and not folder.is_dir():
        return f"{flag} {folder}: exists and is not a folder"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return f"{flag} {folder}: cannot write there ({exc.strerror or exc})"
    return None


def _check_json(given: str | None, path: Path) -> str | None:
    """Why the JSON cannot be written to ``path`` (``given``: what --json said); None if it can."""
    flag = "--json" if given is not None else "JSON"
    if path.is_dir() or str(given or "").endswith(("/", "\\")):
        return f"{flag} {path}: is a folder; name a file, e.g. {path / 'results.json'}"
    if path.exists() and not path.is_file():
        return f"{flag} {path}: is not a regular file"
    problem = _check_folder(path.parent, f"{flag} {path}: folder")
    if problem is None and path.exists() and not os.access(path, os.W_OK):
        problem = f"{flag} {path}: is not writable"
    return problem


def _json_default(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``dqfabrik`` console script; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    if args.command == "bench":
        return _bench(args)
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
