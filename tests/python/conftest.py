"""Shared helpers: the egolab CLI the module is compared with, the simulated frames file."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from frames_arrays import frames_as_arrays, select  # noqa: F401  (for the tests)

ROOT = Path(__file__).resolve().parents[2]


def egolab_cli(*args: str) -> subprocess.CompletedProcess:
    """Runs the CLI built from this checkout (tests/python/run sets EGOLAB_BIN)."""
    binary = os.environ.get("EGOLAB_BIN", str(ROOT / "target" / "debug" / "egolab"))
    return subprocess.run([binary, *args], cwd=ROOT, capture_output=True, text=True, check=True)


@pytest.fixture(scope="session")
def simulated(tmp_path_factory) -> Path:
    """A simulated frames file: 3 episodes of the crossing scenario seen by a noisy detector
    that reports boxes and StarPoly polygons; the ground truth has outlines and future poses."""
    folder = tmp_path_factory.mktemp("run")
    scenario = folder / "crossing.toml"
    text = (ROOT / "scenarios" / "crossing.toml").read_text()
    scenario.write_text(text + '\n[perception]\nmodel.detector = { preset = "pvrcnn-like", shape = "starpoly-oracle" }\n')
    egolab_cli("run", str(scenario), "--episodes", "3", "--out", str(folder / "run"))
    return folder / "run" / "frames.json"


def cli_metrics(frames_file: Path, *flags: str) -> dict:
    return json.loads(egolab_cli("eval", str(frames_file), "--json", *flags).stdout)
