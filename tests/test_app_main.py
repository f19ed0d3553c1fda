"""The command line: ``python -m app``."""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import pytest

from app.__main__ import main
from app.listen import ListenError, check_listen, port_number


def test_unknown_robot_is_a_usage_error(capsys):
    """A name that is neither shipped nor a file exits with the list of shipped robots."""
    with pytest.raises(SystemExit) as exc:
        main(["--robot", "no_such_robot", "--port", "0"])
    assert exc.value.code == 2
    assert "puma560" in capsys.readouterr().err


def test_unknown_tip_link_is_a_usage_error(capsys):
    """A tip link that the URDF lacks exits with the loader's message naming the links."""
    with pytest.raises(SystemExit):
        main(["--tip-link", "nope", "--port", "0"])
    assert "tip link 'nope' does not exist" in capsys.readouterr().err


# --------------------------------------------------------------------------------------
# bad --host / --port / --package-dir / --base-link: one line on stderr, exit code 2, promptly
# --------------------------------------------------------------------------------------

ROOT = Path(__file__).resolve().parent.parent
EXIT_SECONDS = 30
"""A hang detector, not a speed test: a good run exits in about a second (mostly imports)."""


@pytest.fixture
def busy_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield sock.getsockname()[1]


def run_app(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "app", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=EXIT_SECONDS,
    )


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--port", "70000"], "outside 0-65535"),
        (["--port", "-1"], "outside 0-65535"),
        (["--host", "nosuchhost.invalid"], "not a known host"),
        (["--host", "999.1.1.1"], "not a known host"),
        (["--host", "192.0.2.1"], "not an address of this machine"),  # TEST-NET-1: never local
    ],
)
def test_bad_host_or_port_exits_with_one_line(args, words):
    """A port outside 0-65535, an unknown host or another machine's address: exit 2, one line."""
    result = run_app(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], result.stderr


def test_busy_port_is_an_error_not_a_move(busy_port):
    """A port another server listens on is an error (viser alone would move to the next)."""
    result = run_app("--port", str(busy_port))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"python -m app: error: port {busy_port} on 127.0.0.1 is busy (another server?): "
        "choose another --port, or --port 0 for a free one"
    ]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--port", "abc"], "not a whole number"),
        (["--package-dir", "nonsense"], "NAME=PATH"),
        (["--package-dir", "pkg=/no/such/folder"], "not a folder"),
        (["--base-link", "nope"], "base link 'nope' does not exist"),
        (["--max-tabs", "0"], "must be 1-10000"),
        (["--max-tabs", "many"], "expected a whole number"),
    ],
)
def test_bad_arguments_are_one_line_errors(capsys, args, words):
    """Bad values of the other options exit 2 with one line naming the problem."""
    with pytest.raises(SystemExit) as exc:
        main([*args, "--port", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err


def test_unforeseen_loader_failure_is_one_line(capsys, monkeypatch):
    """Any other exception while loading the robot is one line too, not a traceback."""
    import app.__main__ as app_main

    def broken(spec):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(app_main, "load_robot", broken)
    with pytest.raises(SystemExit) as exc:
        main(["--port", "0"])
    assert exc.value.code == 2
    assert capsys.readouterr().err.strip() == (
        "python -m app: error: cannot load the robot: RuntimeError: disk on fire"
    )


def test_port_zero_skips_the_busy_check_and_listen_accepts_free_ports(busy_port):
    """--port 0 is always fine; check_listen passes on a free port and fails on the busy one."""
    check_listen("127.0.0.1", 0)
    with pytest.raises(ListenError, match="busy"):
        check_listen("127.0.0.1", busy_port)
    with pytest.raises(ValueError, match="outside"):
        port_number("65536")
    assert port_number("0") == 0 and port_number("65535") == 65535
