"""The README's Python example and the example scripts run."""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import ROOT


def test_the_readme_example_runs():
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip(), "it prints the metrics"


def test_the_example_scripts_run():
    for script in sorted((ROOT / "examples" / "python").glob("*.py")):
        done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=ROOT)
        assert done.returncode == 0, f"{script.name}: {done.stderr}"
        assert "SDE-APD" in done.stdout, script.name
