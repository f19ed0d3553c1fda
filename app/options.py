"""The visualiser's command line: its options, and every check that needs no heavy import.

Standard library only, so that ``python -m app`` and ``dqfabrik-app`` can refuse a bad
``--port``, ``--host`` or ``--package-dir`` in one line (exit code 2) before importing viser,
trimesh and the solver, which take about a second.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from . import listen

__all__ = ["Parser", "package_dirs", "parse", "parser"]


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2)."""

    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {message}\n")


def _port(text: str) -> int:
    try:
        return listen.port_number(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--port ")) from None


DEFAULT_MAX_TABS = 40
"""Tabs one server process serves at once unless told otherwise (a class of 30 and its
lecturer, with room to reload)."""


def _tabs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= value <= 10_000:
        raise argparse.ArgumentTypeError(f"must be 1-10000, got {value}")
    return value


def parser(description: str = "dqfabrik visualiser") -> Parser:
    """The command line of ``python -m app`` / ``dqfabrik-app``."""
    prog = "dqfabrik-app" if Path(sys.argv[0]).name == "dqfabrik-app" else "python -m app"
    p = Parser(prog=prog, description=description)
    p.add_argument(
        "--robot", default=None, help="a shipped robot name or a URDF file (default: puma560)"
    )
    p.add_argument("--tip-link", default=None, help="end-effector link (default: automatic)")
    p.add_argument(
        "--base-link", default=None, help="the chain's base link (default: the URDF's root)"
    )
    p.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="folder of ROS package NAME, for meshes named package://NAME/... (repeatable; "
        "ROS_PACKAGE_PATH is used too). Meshes are read only there and in the URDF's folder",
    )
    p.add_argument("--port", type=_port, default=8080, help="0-65535; 0: any free port")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0: every "
        "network this machine is on)",
    )
    p.add_argument(
        "--max-tabs",
        type=_tabs,
        default=DEFAULT_MAX_TABS,
        help=f"browser tabs served at once (default {DEFAULT_MAX_TABS}); the next one is shown "
        "a page saying the class is full",
    )
    p.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="another host name the page is opened by (e.g. behind a reverse proxy)",
    )
    return p


def package_dirs(values: Sequence[str]) -> tuple[tuple[str, Path], ...]:
    """``--package-dir NAME=PATH`` values as ``(name, folder)`` pairs; ``ValueError`` on a
    malformed value or a folder that does not exist."""
    out: dict[str, Path] = {}
    for value in values:
        name, sep, folder = value.partition("=")
        if not sep or not name or not folder or "/" in name:
            raise ValueError(
                f"--package-dir {value!r}: expected NAME=PATH (for meshes named package://NAME/...)"
            )
        path = Path(folder).expanduser()
        if not path.is_dir():
            raise ValueError(f"--package-dir {value!r}: {folder} is not a folder")
        out[name] = path.resolve()
    return tuple(out.items())


def parse(argv: Sequence[str] | None, description: str = "dqfabrik visualiser"):
    """Parsed options (``packages`` holds the checked ``--package-dir`` pairs) once ``--host``
    and ``--port`` can be listened on; otherwise one line on stderr and exit code 2."""
    p = parser(description)
    args = p.parse_args(argv)
    try:
        listen.check_listen(args.host, args.port)
        args.packages = package_dirs(args.package_dir)
    except ValueError as exc:  # ListenError is one
        p.error(str(exc))
    return args
