"""The simulator and the study from Python equal `egolab run` and `egolab study`."""

from __future__ import annotations

import json

import pytest

import egolab
from conftest import ROOT, egolab_cli


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    # Scenario paths are given as the CLI is given them (the provenance records them).
    monkeypatch.chdir(ROOT)


def test_run_scenario_equals_egolab_run(tmp_path):
    out = egolab.run_scenario("scenarios/crossing.toml", episodes=2, seed=5)
    egolab_cli("run", "scenarios/crossing.toml", "--episodes", "2", "--seed", "5", "--out", str(tmp_path / "run"))
    assert out["metrics"] == json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert out["frames"].to_json() == (tmp_path / "run" / "frames.json").read_text()
    assert (out["name"], out["seed"], out["episodes"]) == ("crossing", 5, 2)


def test_study_equals_egolab_study(tmp_path):
    flags = dict(episodes=2, presets=["pvrcnn-like"], shapes=["box", "cvc"])
    out = egolab.study(["scenarios/crossing.toml"], **flags)
    egolab_cli("study", "scenarios/crossing.toml", "--episodes", "2", "--presets", "pvrcnn-like",
               "--shapes", "box,cvc", "--out", str(tmp_path / "study"), "--quiet")
    written = tmp_path / "study"
    for name, data in out["files"].items():
        assert data == (written / name).read_bytes(), name
    assert out["results"] == json.loads((written / "results.json").read_text())


def test_a_bad_scenario_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nseed = "three"\n')
    with pytest.raises(egolab.InputError, match=r"bad.toml.*seed"):
        egolab.run_scenario(bad)
    with pytest.raises(ValueError, match="not a shape"):
        egolab.study([bad], shapes=["circle"])
