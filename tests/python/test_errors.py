"""Bad arrays and files raise ValueError naming the argument, row and field."""

from __future__ import annotations

import numpy as np
import pytest

import egolab


def update(**changes):
    args = dict(
        frame_ids=["a", "b"],
        ego_poses=np.zeros((2, 3)),
        gt_boxes=[np.array([[10.0, 0, 4, 2, 0]]), np.array([[5.0, 1, 4, 2, 0], [20.0, 0, 4, 2, 0]])],
        det_boxes=[np.array([[10.0, 0, 4, 2, 0]]), np.zeros((0, 5))],
        det_scores=[np.array([0.5]), np.zeros(0)],
        ego_sizes=(4.8, 2.0),
    )
    args.update(changes)
    egolab.Evaluator().update(**args)


def test_a_good_batch_passes():
    update()


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(gt_boxes=[np.zeros((1, 4)), np.zeros((2, 5))]), r"gt_boxes\[0\]: expected shape \[N, 5\]"),
        (dict(gt_boxes=[np.array([[10.0, 0, 4, 2, 0]]), np.array([[5.0, 1, 4, 2, 0], [20.0, np.nan, 4, 2, 0]])]),
         r"gt_boxes\[1\] row 1: y is NaN"),
        (dict(det_boxes=[np.array([[10.0, 0, 4, -2, 0]]), np.zeros((0, 5))]), r"det_boxes\[0\] row 0: width is -2"),
        (dict(det_scores=[np.array([1.5]), np.zeros(0)]), r"det_scores\[0\] row 0: score is 1.5"),
        (dict(ego_poses=np.zeros((3, 3))), r"ego_poses: 3 rows for 2 frames"),
        (dict(ego_poses=np.array([[0.0, np.inf, 0], [0, 0, 0]])), r"ego_poses row 0: y is inf"),
        (dict(gt_boxes=[np.zeros((1, 5))]), r"gt_boxes: 1 items for 2 frames"),
        (dict(ego_sizes=None), r"ego's size is unknown"),
        (dict(gt_ids=[["x"], ["y", "y"]]), r"frame 1 \(\"b\"\).*duplicate|frame 1 \(\"b\"\).*y"),
        (dict(det_polygons=[[np.array([[0.0, 0], [1, 1], [2, 2]])], []]), r"det_polygons\[0\] row 0"),
    ],
)
def test_bad_arrays_are_located(changes, message):
    with pytest.raises(ValueError, match=message):
        update(**changes)


def test_bad_settings():
    with pytest.raises(ValueError, match=r"unknown key \"detla\""):
        egolab.Evaluator({"detla": 0.2})
    with pytest.raises(ValueError, match=r"config: .*delta"):
        egolab.Evaluator({"delta": -1.0})
    with pytest.raises(ValueError, match=r"metrics: \"coco\" is not a metric family"):
        egolab.Evaluator(metrics="coco")


def test_a_bad_file_is_located(tmp_path):
    bad = tmp_path / "frames.json"
    bad.write_text('{"format": "egolab.frames/1", "frames": [{"id": "f0", "ego": {"length": -1}}]}')
    with pytest.raises(egolab.InputError, match=r"frames.json") as err:
        egolab.evaluate(bad)
    assert isinstance(err.value, ValueError)
    with pytest.raises(egolab.InputError, match="opening frames file"):
        egolab.load_frames(tmp_path / "missing.json")
