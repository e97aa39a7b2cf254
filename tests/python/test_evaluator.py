"""The module's metrics equal `egolab eval`'s to the last bit, whichever way frames come in."""

from __future__ import annotations

import json

import numpy as np
import pytest

import egolab
from conftest import cli_metrics
from frames_arrays import frames_as_arrays, select


@pytest.fixture(scope="module")
def document(simulated):
    return json.loads(simulated.read_text())


def test_evaluate_a_file_equals_the_cli(simulated):
    # Dict equality compares every float exactly (json reads shortest round-trip text back
    # to the same double).
    assert egolab.evaluate(simulated) == cli_metrics(simulated)
    assert egolab.evaluate(str(simulated), metrics="all") == cli_metrics(simulated, "--metrics", "all")


def test_arrays_equal_the_cli(simulated, document):
    args = frames_as_arrays(document)
    assert any(p is not None for frame in args["det_polygons"] for p in frame), "StarPoly shapes"
    assert any(np.isfinite(p[:, 1:]).any() for p in args["gt_poses"]), "future poses"
    ev = egolab.Evaluator(metrics="all")
    ev.update(**args)
    assert len(ev) == len(document["frames"])
    assert ev.compute() == cli_metrics(simulated, "--metrics", "all")


def test_batches_and_merged_halves_equal_the_whole(simulated, document):
    args = frames_as_arrays(document)
    n = len(args["frame_ids"])
    whole = egolab.Evaluator(metrics="all")
    whole.update(**args)
    batched = egolab.Evaluator(metrics="all")
    for start in range(0, n, 7):
        batched.update(**select(args, slice(start, start + 7)))
    first, second = egolab.Evaluator(metrics="all"), egolab.Evaluator(metrics="all")
    first.update(**select(args, slice(0, n // 2)))
    second.update(**select(args, slice(n // 2, n)))
    first.merge(second)
    assert batched.compute() == whole.compute()
    assert first.compute() == whole.compute()
    assert len(first) == n


def test_settings_reach_the_output(simulated, document):
    config = {"delta": 0.5, "beta": 2.0, "iou_region": "box", "buckets": [[0, 10], [10, 40]]}
    ev = egolab.Evaluator(config)
    ev.update(**frames_as_arrays(document))
    cli = cli_metrics(simulated, "--delta", "0.5", "--beta", "2", "--iou-region", "box", "--buckets", "0,10,40")
    assert ev.compute() == cli
    assert cli["config"]["delta"] == 0.5


def test_merge_refuses_other_settings_and_itself():
    a, b = egolab.Evaluator(), egolab.Evaluator({"delta": 0.3})
    with pytest.raises(ValueError, match="different settings"):
        a.merge(b)
    with pytest.raises(ValueError, match="itself"):
        a.merge(a)


def test_a_hand_worked_frame():
    # Ground truth 4 x 2 m at x = 10 ahead of the ego; the detection 0.5 m further: its nearest
    # point along the ego's heading is 8.5 m away, the truth's 8 m, so SDE_lon = -0.5 and
    # SDE = 0.5 (laterally both span y = 0: 0). 0.5 > delta 0.2: no SDE TP, SDE-AP 0. IoU =
    # 3.5 * 2 / (2 * 8 - 3.5 * 2) = 7 / 9 >= 0.7: an IoU TP, IoU-AP 1.
    ev = egolab.Evaluator(ego_size=(4.8, 2.0))
    ev.update(["f0"], np.zeros((1, 3)), [np.array([[10.0, 0, 4, 2, 0]])], None, None,
              [np.array([[10.5, 0, 4, 2, 0]])], [np.array([0.9])], det_objects=[np.array([0])])
    out = ev.compute()
    pair = out["pairs"][0]
    assert (pair["frame"], pair["gt"]) == ("f0", "0")
    assert pair["by_t"][0]["sde"] == pytest.approx(0.5, abs=1e-12)
    assert pair["iou"] == pytest.approx(7 / 9, abs=1e-12)
    assert out["ap"]["sde_ap"] == 0.0
    assert out["ap"]["iou_ap"] == 1.0


def test_frames_from_a_document_and_back(simulated):
    frames = egolab.load_frames(simulated)
    assert egolab.evaluate(frames) == cli_metrics(simulated)
    again = egolab.load_frames(frames.to_json().encode())
    assert again.ids() == frames.ids()
    assert egolab.evaluate(again) == egolab.evaluate(frames)
