"""Reporting helpers for the benchmarks: machine info, a progress bar, and text tables."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

__all__ = ["Progress", "format_table", "machine_info", "machine_line"]


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    if sys.platform == "darwin":
        try:
            out = subprocess.run(
                ["sysctl", "-n", "machdep.cpu.brand_string"],
                capture_output=True,
                text=True,
                timeout=5,
            )
            if out.returncode == 0 and out.stdout.strip():
                return out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return platform.processor() or platform.machine() or "unknown"


def _version(module: str) -> str | None:
    try:
        from importlib.metadata import version

        return version(module)
    except Exception:  # not installed, or installed without metadata
        try:
            mod = __import__(module)
        except Exception:
            return None
        return getattr(mod, "__version__", None)


def _git_commit() -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    commit = out.stdout.strip()
    dirty = subprocess.run(
        ["git", "-C", str(here), "status", "--porcelain", "--", str(here.parent)],
        capture_output=True,
        text=True,
        timeout=5,
    )
    return commit + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def machine_info() -> dict:
    """CPU model, cores, OS, Python, numpy, dqfabrik (and git commit), peers, and the date."""
    import numpy

    from .. import __version__

    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "os": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "dqfabrik": __version__,
        "dqfabrik_commit": _git_commit(),
        "yourdfpy": _version("yourdfpy"),
        "matplotlib": _version("matplotlib"),
        "ikpy": _version("ikpy"),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }


def machine_line(info: dict) -> str:
    """One line naming the machine and versions, printed under every timed table."""
    commit = f" ({info['dqfabrik_commit']})" if info.get("dqfabrik_commit") else ""
    return (
        f"machine: {info['cpu']}, {info['cores']} cores, {info['os']}; Python {info['python']}, "
        f"numpy {info['numpy']}, dqfabrik {info['dqfabrik']}{commit}; {info['date']}"
    )


def format_table(header: Sequence[str], rows: Sequence[Sequence[object]], title: str = "") -> str:
    """A plain-text table: first column left-aligned, the others right-aligned."""
    cells = [[str(c) for c in header]] + [[_cell(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]

    def line(r: list[str]) -> str:
        first = r[0].ljust(widths[0])
        rest = [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
        return "  ".join([first, *rest]).rstrip()

    out = [title] if title else []
    out.append(line(cells[0]))
    out.append("  ".join("-" * w for w in widths))
    out.extend(line(r) for r in cells[1:])
    return "\n".join(out)


def _cell(value: object) -> str:
    if value is None:
        return "-"
    return str(value)


class Progress:
    """A progress bar on ``stream`` (stderr) while a long loop runs.

    On a terminal it redraws one line at most ten times a second; elsewhere (a pipe, a log, a
    test) it prints only the final line, ``label: done/total in X s``.
    """

    def __init__(
        self, total: int, label: str, stream: TextIO | None = None, enabled: bool | None = None
    ) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        tty = getattr(self.stream, "isatty", lambda: False)()
        self.live = tty if enabled is None else enabled
        self.done = 0
        self.start = time.perf_counter()
        self._last = 0.0

    def update(self, n: int = 1) -> None:
        self.done += n
        if not self.live:
            return
        now = time.perf_counter()
        if now - self._last < 0.1 and self.done < self.total:
            return
        self._last = now
        frac = min(self.done / self.total, 1.0)
        width = 28
        bar = "#" * int(round(frac * width))
        elapsed = now - self.start
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        self.stream.write(
            f"\r{self.label}: [{bar:<{width}}] {self.done}/{self.total} "
            f"{elapsed:5.1f} s, ~{eta:4.0f} s left "
        )
        self.stream.flush()

    def close(self) -> float:
        elapsed = time.perf_counter() - self.start
        end = "\r" if self.live else ""
        self.stream.write(
            f"{end}{self.label}: {self.done}/{self.total} in {elapsed:.1f} s" + " " * 20 + "\n"
        )
        self.stream.flush()
        return elapsed
