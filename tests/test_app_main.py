"""The command line: ``python -m app``."""

from __future__ import annotations

import pytest

from app.__main__ import main


def test_unknown_robot_is_a_usage_error(capsys):
    """A name that is neither shipped nor a file exits with the list of shipped robots."""
    with pytest.raises(SystemExit) as exc:
        main(["--robot", "no_such_robot"])
    assert exc.value.code == 2
    assert "puma560" in capsys.readouterr().err


def test_unknown_tip_link_is_a_usage_error(capsys):
    """A tip link that the URDF lacks exits with the loader's message naming the links."""
    with pytest.raises(SystemExit):
        main(["--tip-link", "nope"])
    assert "tip link 'nope' does not exist" in capsys.readouterr().err
