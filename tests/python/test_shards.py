"""Distributed evaluation and studies: pickled evaluators, study shards, Ray."""

from __future__ import annotations

import json
import pickle
import random

import pytest

import egolab
from conftest import ROOT
from frames_arrays import frames_as_arrays, select


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def test_a_pickled_evaluator_merges_as_in_one_process(simulated):
    # torch.distributed's all_gather_object and Ray pickle what they send.
    args = frames_as_arrays(json.loads(simulated.read_text()))
    n = len(args["frame_ids"])
    whole = egolab.Evaluator(metrics="all")
    whole.update(**args)
    halves = []
    for part in (slice(0, n // 3), slice(n // 3, n)):
        ev = egolab.Evaluator(metrics="all")
        ev.update(**select(args, part))
        halves.append(pickle.loads(pickle.dumps(ev)))
    halves[0].merge(halves[1])
    assert halves[0].compute() == whole.compute()
    with pytest.raises(ValueError, match="unpickling an Evaluator"):
        egolab.Evaluator().__setstate__(b"\x01\x02")


STUDY = dict(episodes=4, presets=["pvrcnn-like"], shapes=["box", "cvc"])
SCENARIOS = ["scenarios/crossing.toml", "scenarios/cut-in.toml"]


def test_study_shards_merged_in_any_order_are_the_study():
    whole = egolab.study(SCENARIOS, **STUDY)
    partials = [egolab.study_shard(SCENARIOS, (k, 5), **STUDY) for k in range(5)]
    random.Random(3).shuffle(partials)
    merged = egolab.merge_study(partials)
    assert merged["files"] == whole["files"]
    without = [egolab.study_shard(SCENARIOS, (k, 5), **STUDY) for k in (0, 2, 4)]
    with pytest.raises(egolab.InputError, match=r"shards 1, 3 of 5 are missing"):
        egolab.merge_study(without)
    with pytest.raises(egolab.InputError, match=r"partials\[1\]: shard .* twice"):
        egolab.merge_study([partials[0], partials[0]])
    with pytest.raises(ValueError, match=r"shard: \(5, 5\)"):
        egolab.study_shard(SCENARIOS, (5, 5), **STUDY)


def test_ray_tasks_on_a_local_instance_give_the_study():
    import ray

    import egolab.ray

    # A local instance on the loopback interface only, no dashboard.
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False, configure_logging=False)
    try:
        out = egolab.ray.study(SCENARIOS, shards=3, **STUDY)
    finally:
        ray.shutdown()
    assert out["files"] == egolab.study(SCENARIOS, **STUDY)["files"]
