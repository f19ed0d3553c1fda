"""The ``dqfabrik-app`` console script: starts the visualiser wherever it is installed.

A wheel carries the visualiser as ``dqfabrik._app``; a checkout (and an editable install of it)
has it as the top-level ``app`` package next to ``dqfabrik``. Nothing here imports viser until
the script runs.
"""

from __future__ import annotations

import importlib

__all__ = ["main"]


def main() -> None:
    """Run the visualiser's command line (``python -m app`` in a checkout)."""
    try:
        module = importlib.import_module("dqfabrik._app.__main__")
    except ModuleNotFoundError as exc:
        if exc.name not in ("dqfabrik._app", "dqfabrik._app.__main__"):
            raise
        module = importlib.import_module("app.__main__")
    module.main()
