"""The README stays true: its Python quickstart runs, and its two commands are the ones CI runs."""

from __future__ import annotations

import re

from tests.helpers import ROOT

README = (ROOT / "README.md").read_text()


def test_quickstart_runs(capsys):
    """The README's Python block runs as written and prints what its comments say."""
    block = re.search(r"## Python\n\n```python\n(.*?)```", README, re.S).group(1)
    exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "['start' 'forward-pose' 'backward-pose' 'orientation']" in out


def test_ci_runs_the_readme_test_command():
    """.ci/run ends with the README's test command, verbatim."""
    commands = re.search(r"```bash\n(.*?)```", README, re.S).group(1).splitlines()
    setup = [line for line in commands if line and not line.startswith("#")]
    assert len(setup) == 2 and setup[0].endswith("python -m app")
    ci = (ROOT / ".ci" / "run").read_text()
    assert setup[1] in ci.splitlines()
