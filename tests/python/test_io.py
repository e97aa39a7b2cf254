"""Readers: data sets' own files and OpenPCDet's pickles give what `egolab eval` gives."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import egolab
from conftest import ROOT, egolab_cli


def kitti_files(root):
    """Two KITTI frames: a car and a DontCare region with a car detected; a pedestrian with no
    result file (the CLI's own test data, tests/cli_datasets.rs)."""
    (root / "label_2").mkdir()
    (root / "results").mkdir()
    (root / "label_2/000000.txt").write_text(
        "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n"
        "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n"
    )
    (root / "results/000000.txt").write_text(
        "Car -1 -1 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.43 2.39 58.49 1.57 0.93\n"
    )
    (root / "label_2/000001.txt").write_text(
        "Pedestrian 0.00 0 -0.20 712.40 143.00 810.73 307.92 1.89 0.48 1.20 1.84 1.47 8.41 0.01\n"
    )


def test_kitti_equals_the_cli(tmp_path):
    kitti_files(tmp_path)
    frames = egolab.io.load_kitti(tmp_path / "label_2", tmp_path / "results")
    assert frames.ids() == ["000000", "000001"]
    cli = egolab_cli("eval", "--format", "kitti", "--labels", str(tmp_path / "label_2"),
                     "--results", str(tmp_path / "results"), "--json", "--metrics", "all")
    assert egolab.evaluate(frames, metrics="all") == json.loads(cli.stdout)


def test_a_missing_folder_is_an_input_error(tmp_path):
    with pytest.raises(egolab.InputError, match="nowhere"):
        egolab.io.load_kitti(tmp_path / "nowhere", tmp_path / "results")


def test_openpcdet_results_against_their_infos(tmp_path):
    # KITTI-style infos: the names end with DontCare, which has no box; boxes_lidar are x, y,
    # z, dx, dy, dz, heading. Frame 000001 has no result: no detections.
    infos = [
        {"point_cloud": {"lidar_idx": "000000"},
         "annos": {"name": np.array(["Car", "Pedestrian", "DontCare"]),
                   "gt_boxes_lidar": np.array([[10.0, 1.0, -1.0, 4.0, 1.8, 1.5, 0.1],
                                               [6.0, -3.0, -1.0, 0.6, 0.6, 1.7, 0.0]], dtype=np.float32)}},
        {"point_cloud": {"lidar_idx": "000001"},
         "annos": {"name": np.array(["Car"]),
                   "gt_boxes_lidar": np.array([[20.0, 0.0, -1.0, 4.5, 1.9, 1.5, 3.0]])}},
    ]
    results = [{"frame_id": "000000", "name": np.array(["Car", "Car"]),
                "score": np.array([0.8, 0.3], dtype=np.float32),
                "boxes_lidar": np.array([[10.2, 1.0, -1.0, 4.2, 1.9, 1.5, 0.1],
                                         [30.0, 5.0, -1.0, 4.0, 1.8, 1.5, 0.0]], dtype=np.float32)}]
    (tmp_path / "infos.pkl").write_bytes(pickle.dumps(infos))
    (tmp_path / "result.pkl").write_bytes(pickle.dumps(results))
    frames = egolab.io.from_openpcdet(tmp_path / "result.pkl", tmp_path / "infos.pkl",
                                      ego_size=(4.5, 1.8), ego_ahead=1.0)

    # The same frames written by hand in egolab.frames/1 (float32 values as OpenPCDet holds them).
    def box(b):
        b = [float(np.float32(v)) for v in b]
        return {"x": b[0], "y": b[1], "length": b[3], "width": b[4], "theta": b[6]}

    ego = {"length": 4.5, "width": 1.8, "poses": [{"t": 0, "x": 1.0, "y": 0, "theta": 0}]}
    document = {"format": "egolab.frames/1", "frames": [
        {"id": "000000", "ego": ego,
         "ground_truth": [{"id": "0", "class": "Car", "box": box(infos[0]["annos"]["gt_boxes_lidar"][0])},
                          {"id": "1", "class": "Pedestrian", "box": box(infos[0]["annos"]["gt_boxes_lidar"][1])}],
         "detections": [{"score": float(np.float32(0.8)), "class": "Car", "box": box(results[0]["boxes_lidar"][0])},
                        {"score": float(np.float32(0.3)), "class": "Car", "box": box(results[0]["boxes_lidar"][1])}]},
        {"id": "000001", "ego": ego,
         "ground_truth": [{"id": "0", "class": "Car", "box": box(infos[1]["annos"]["gt_boxes_lidar"][0])}],
         "detections": []},
    ]}
    path = tmp_path / "frames.json"
    path.write_text(json.dumps(document))
    assert egolab.evaluate(frames) == json.loads(egolab_cli("eval", str(path), "--json").stdout)
    only_cars = egolab.io.from_openpcdet(results, infos, ego_size=(4.5, 1.8), classes=["Car"])
    assert egolab.evaluate(only_cars)["by_class"].keys() == {"Car"}


def test_openpcdet_refuses_results_of_unknown_frames():
    infos = [{"frame_id": "a", "annos": {"name": np.array([]), "gt_boxes_lidar": np.zeros((0, 7))}}]
    results = [{"frame_id": "b", "name": np.array([]), "score": np.zeros(0), "boxes_lidar": np.zeros((0, 7))}]
    with pytest.raises(ValueError, match=r"results name frames the infos do not have: \['b'\]"):
        egolab.io.from_openpcdet(results, infos, ego_size=(4.5, 1.8))


PEER = ROOT.parent / "shared" / "peer-data"


def test_waymo_objects_equal_the_cli():
    # The Waymo Open Dataset's own metric test files (shared/peer-data/PROVENANCE.md).
    gt, pred = PEER / "waymo" / "fake_ground_truths.bin", PEER / "waymo" / "fake_predictions.bin"
    frames = egolab.io.load_waymo(gt, [pred])
    cli = egolab_cli("eval", "--format", "waymo", "--gt", str(gt), "--pred", str(pred), "--json", "--metrics", "all")
    assert egolab.evaluate(frames, metrics="all") == json.loads(cli.stdout)
    level1 = egolab.io.load_waymo(gt, [pred], difficulty="LEVEL_1")
    cli = egolab_cli("eval", "--format", "waymo", "--gt", str(gt), "--pred", str(pred), "--difficulty", "level-1", "--json")
    assert egolab.evaluate(level1) == json.loads(cli.stdout)
    with pytest.raises(ValueError, match="difficulty"):
        egolab.io.load_waymo(gt, [pred], difficulty="LEVEL_3")


def test_argoverse_2_feather_equals_the_cli():
    # Argoverse 2's own evaluation fixtures (shared/peer-data/PROVENANCE.md).
    annotations, detections = PEER / "av2" / "labels.feather", PEER / "av2" / "detections.feather"
    frames = egolab.io.load_av2(annotations, detections)
    cli = egolab_cli("eval", "--format", "av2", "--annotations", str(annotations), "--detections", str(detections), "--json")
    assert egolab.evaluate(frames) == json.loads(cli.stdout)
    assert len(frames) > 0
