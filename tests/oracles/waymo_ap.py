"""The Waymo Open Dataset's official detection metrics op on two `Objects` files.

Usage: waymo_ap.py GT.bin PRED.bin  ->  JSON on stdout:
  {"objects": {...counts...},
   "official": {"vehicle": {"LEVEL_1": ap, "LEVEL_2": ap}, ...},
   "score_first": {...}}

"official" is the configuration of Waymo's own tools (`wod_detection_evaluator`'s default:
Hungarian matching, score cutoffs 0, 0.01, ..., 0.99, 1) with bird's-eye boxes
(`box_type: TYPE_2D`, the 5-vector center_x, center_y, length, width, heading) and the
per-type IoU thresholds 0.7 (vehicle), 0.5 (pedestrian, sign, cyclist). "score_first" is the
op with egolab's own choices where the op offers them: score-first matching (each
prediction, by score, takes its best unmatched ground truth) and a score cutoff at every
prediction's score, so the PR curve has every point egolab's has.

A ground truth's difficulty is what egolab gives it (crates/datasets/src/waymo.rs):
`detection_difficulty_level` (UNKNOWN as LEVEL_1), LEVEL_2 when `num_lidar_points_in_box`
is set and at most 5.
"""

import json
import os
import sys

os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")

import numpy as np  # noqa: E402
import tensorflow as tf  # noqa: E402
from waymo_open_dataset import label_pb2  # noqa: E402
from waymo_open_dataset.metrics.ops import py_metrics_ops  # noqa: E402
from waymo_open_dataset.metrics.python import config_util_py  # noqa: E402
from waymo_open_dataset.protos import breakdown_pb2, metrics_pb2  # noqa: E402

TYPES = {1: "vehicle", 2: "pedestrian", 3: "sign", 4: "cyclist"}


def read(path):
    objects = metrics_pb2.Objects()
    with open(path, "rb") as f:
        objects.ParseFromString(f.read())
    return objects.objects


def arrays(objects, frame_ids, ground_truth):
    boxes, types, scores, frames, levels, nlz = [], [], [], [], [], []
    for o in objects:
        b = o.object.box
        boxes.append([b.center_x, b.center_y, b.length, b.width, b.heading])
        types.append(o.object.type)
        scores.append(o.score)
        key = (o.context_name, o.frame_timestamp_micros)
        frames.append(frame_ids.setdefault(key, len(frame_ids)))
        level = o.object.detection_difficulty_level or 1
        if o.object.HasField("num_lidar_points_in_box") and o.object.num_lidar_points_in_box <= 5:
            level = 2
        levels.append(level)
        nlz.append(o.overlap_with_nlz)
    return {
        "bbox": tf.constant(np.array(boxes, dtype=np.float32).reshape(-1, 5)),
        "type": tf.constant(np.array(types, dtype=np.uint8)),
        "score": tf.constant(np.array(scores, dtype=np.float32)),
        "frame": tf.constant(np.array(frames, dtype=np.int64)),
        "level": tf.constant(np.array(levels, dtype=np.uint8)),
        "nlz": tf.constant(np.array(nlz, dtype=bool)),
        "count": len(boxes),
        "nlz_count": int(sum(nlz)),
    }


def config(matcher, cutoffs):
    """The op's config, as a message (the op takes it serialized)."""
    c = metrics_pb2.Config()
    c.breakdown_generator_ids.append(breakdown_pb2.Breakdown.OBJECT_TYPE)
    d = c.difficulties.add()
    d.levels.append(label_pb2.Label.LEVEL_1)
    d.levels.append(label_pb2.Label.LEVEL_2)
    c.matcher_type = matcher
    for thr in [0.0, 0.7, 0.5, 0.5, 0.5]:
        c.iou_thresholds.append(thr)
    c.box_type = label_pb2.Label.Box.TYPE_2D
    for s in cutoffs:
        c.score_cutoffs.append(s)
    return c


def run(gt, pr, cfg):
    out = py_metrics_ops.detection_metrics(
        prediction_bbox=pr["bbox"],
        prediction_type=pr["type"],
        prediction_score=pr["score"],
        prediction_frame_id=pr["frame"],
        prediction_overlap_nlz=pr["nlz"],
        ground_truth_bbox=gt["bbox"],
        ground_truth_type=gt["type"],
        ground_truth_frame_id=gt["frame"],
        ground_truth_difficulty=gt["level"],
        config=cfg.SerializeToString(),
    )
    result = {}
    names = config_util_py.get_breakdown_names_from_config(cfg)
    for value, name in zip(out[0].numpy(), names):
        for number, type_name in TYPES.items():
            prefix = "OBJECT_TYPE_" + label_pb2.Label.Type.Name(number) + "_"
            if name.startswith(prefix):
                result.setdefault(type_name, {})[name[len(prefix):]] = float(value)
    return result


def main():
    frame_ids = {}
    gt = arrays(read(sys.argv[1]), frame_ids, True)
    pr = arrays(read(sys.argv[2]), frame_ids, False)
    scores = sorted({float(s) for s in pr["score"].numpy()})
    official = config(metrics_pb2.MatcherProto.TYPE_HUNGARIAN, [i * 0.01 for i in range(100)] + [1.0])
    score_first = config(metrics_pb2.MatcherProto.TYPE_SCORE_FIRST, scores)
    json.dump(
        {
            "objects": {"ground_truths": gt["count"], "predictions": pr["count"], "predictions_in_nlz": pr["nlz_count"], "frames": len(frame_ids)},
            "official": run(gt, pr, official),
            "score_first": run(gt, pr, score_first),
        },
        sys.stdout,
        indent=1,
        sort_keys=True,
    )


main()
