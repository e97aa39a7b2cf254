"""A study's shards as Ray tasks, merged in the driver.

    import ray, egolab.ray
    ray.init()
    out = egolab.ray.study(["scenarios/paper-study.toml"], shards=64)
    out["results"]            # results.json of the whole study, as one `egolab study` gives it

Each task runs ``egolab.study_shard`` (shard K of N: the study's (scenario, episode) list
dealt round-robin, each episode's randomness keyed by the episode), returns its partial as
bytes, and the driver merges them with ``egolab.merge_study``: the result equals one run's
bit for bit, whatever the cluster did. Scenario paths are read by the workers: give paths
that hold on every node (a shared file system), relative ones are taken from the driver's
working folder.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

from . import _egolab

__all__ = ["study"]


def _shard(cwd: str, scenarios: list, shard: tuple, options: dict) -> bytes:
    os.chdir(cwd)
    return _egolab.study_shard(scenarios, shard, **options)


def study(
    scenarios: Sequence[Any],
    *,
    shards: int,
    episodes: int | None = None,
    seed: int | None = None,
    presets: Sequence[str] | None = None,
    shapes: Sequence[str] | None = None,
    closed_loop: bool = False,
    num_cpus: float = 1,
) -> dict:
    """The study of ``scenarios`` as ``shards`` Ray tasks of ``num_cpus`` each (Ray must be
    initialised); returns what ``egolab.study`` returns: ``results`` and ``files``."""
    import ray

    if shards < 1:
        raise ValueError(f"shards: {shards} (expected at least 1)")
    options = dict(episodes=episodes, seed=seed, presets=presets, shapes=shapes, closed_loop=closed_loop)
    paths = [os.fspath(p) for p in scenarios]
    task = ray.remote(num_cpus=num_cpus)(_shard)
    cwd = os.getcwd()
    partials = ray.get([task.remote(cwd, paths, (k, shards), options) for k in range(shards)])
    return _egolab.merge_study(partials)
