"""The robots dqfabrik ships, by name.

The URDF files live in ``robots/`` at the top of a checkout and inside the package
(``dqfabrik/_robots``) in an installed wheel; :func:`path` finds either.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from .chain import Chain
from .errors import DQFabrikError

__all__ = ["DEFAULT", "directory", "load", "names", "path"]

DEFAULT = "puma560"
"""The robot the visualiser shows when none is named."""


def directory() -> Path:
    """The folder holding the shipped ``*.urdf`` files."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "_robots", here.parent / "robots"):
        if candidate.is_dir() and any(candidate.glob("*.urdf")):
            return candidate
    raise DQFabrikError(f"shipped robots not found next to {here}; is the package installed?")


def names() -> list[str]:
    """Names of the shipped robots, sorted."""
    return sorted(p.stem for p in directory().glob("*.urdf"))


def path(name: str) -> Path:
    """Path of a shipped robot's URDF; ``DQFabrikError`` listing the names if unknown."""
    p = directory() / f"{name}.urdf"
    if not p.is_file():
        raise DQFabrikError(f"unknown robot '{name}'; shipped robots: {', '.join(names())}")
    return p


@cache
def load(name: str) -> Chain:
    """The shipped robot ``name`` as a :class:`Chain` from its root to its default tip."""
    return Chain.from_urdf(path(name))
