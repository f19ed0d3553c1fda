"""The ``dqfabrik-app`` console script: starts the visualiser wherever it is installed.

A wheel carries the visualiser as ``dqfabrik._app``; a checkout (and an editable install of it)
has it as the top-level ``app`` package next to ``dqfabrik``. Nothing here imports viser until
the script runs.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["main"]


def _app_module(name: str):
    """``dqfabrik._app.NAME`` (a wheel), else ``app.NAME`` (a checkout)."""
    try:
        return importlib.import_module(f"dqfabrik._app.{name}")
    except ModuleNotFoundError as exc:
        if exc.name not in ("dqfabrik._app", f"dqfabrik._app.{name}"):
            raise
        return importlib.import_module(f"app.{name}")


def main() -> None:
    """Run the visualiser's command line (``python -m app`` in a checkout)."""
    _app_module("options").parse(sys.argv[1:])  # bad arguments fail before the heavy imports
    _app_module("__main__").main()
