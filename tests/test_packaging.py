"""The wheel: the visualiser ships as dqfabrik._app (no top-level ``app`` package to collide
with other projects), and both entry points find it."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built from this checkout by pip (through hatchling, as a user's pip would)."""
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    (path,) = out.glob("dqfabrik-*.whl")
    return path


def test_wheel_has_no_top_level_app(wheel: Path):
    """Only dqfabrik/ and its dist-info at the top; the app inside as dqfabrik/_app."""
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/")[0] for name in names}
    assert tops == {"dqfabrik", "dqfabrik-0.1.0.dist-info"}, tops
    assert "dqfabrik/_app/__main__.py" in names and "dqfabrik/_app/guard.py" in names
    assert not any(name.endswith((".png", ".pyc")) for name in names)
    entry = zipfile.ZipFile(wheel).read("dqfabrik-0.1.0.dist-info/entry_points.txt").decode()
    assert re.search(r"^dqfabrik-app = dqfabrik\._app_entry:main$", entry, re.M), entry


def test_app_modules_import_each_other_relatively():
    """No app module imports ``app.`` by name (it is ``dqfabrik._app`` in a wheel)."""
    for path in (ROOT / "app").glob("*.py"):
        text = path.read_text()
        assert not re.search(r"^\s*(from app[. ]|import app\b)", text, re.M), path.name


def test_wheel_app_runs_as_a_subpackage(wheel: Path, tmp_path: Path):
    """Unpacked wheel first on sys.path, run from /: the console script's function starts the
    wheel's copy of the app (here with a bad --port: one line, exit code 2)."""
    zipfile.ZipFile(wheel).extractall(tmp_path)
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); sys.argv[1:] = ['--port', '70000'];"
        "import dqfabrik, dqfabrik._app_entry as e;"
        "assert dqfabrik.__file__.startswith(sys.path[0]), dqfabrik.__file__;"
        "e.main()"
    )
    result = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)],
        cwd="/",
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    assert "outside 0-65535" in result.stderr and "Traceback" not in result.stderr
    probe = (
        "import sys; sys.path.insert(0, sys.argv[1]); import dqfabrik._app.guard as g,"
        " dqfabrik._app.__main__; print(g.installed(), dqfabrik._app.__main__.__file__)"
    )
    result = subprocess.run(
        [sys.executable, "-c", probe, str(tmp_path)],
        cwd="/",
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.stdout.split()[0] == "True", result.stderr
    assert result.stdout.split()[1].startswith(str(tmp_path))


def test_checkout_entry_point_falls_back_to_app():
    """In a checkout (editable install) the console script's function runs the top-level app."""
    result = subprocess.run(
        [sys.executable, "-c", "from dqfabrik._app_entry import main; main()", "--port", "-1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and "outside 0-65535" in result.stderr, result.stderr
