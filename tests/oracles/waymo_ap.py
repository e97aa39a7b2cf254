"""The Waymo Open Dataset's official detection metrics op on two `Objects` files.

Usage: waymo_ap.py GT.bin PRED.bin  ->  JSON on stdout:
  {"objects": {...counts...},
   "official": {"vehicle": {"LEVEL_1": {"ap": .., "aph": ..}, "LEVEL_2": {..}}, ...,
                "range": {"vehicle": {"[0, 30)": {"LEVEL_1": {..}, ..}, ..}, ..}},
   "score_first": {...}}
       waymo_ap.py --generate SEED GT.bin PRED.bin  writes a generated pair (below).
       waymo_ap.py --official-only|--let-only GT.bin PRED.bin  one configuration alone.

"let" is Waymo's LET tool's configuration (LET-AP, LET-APH, LET-APL as ap, aph, apl).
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
import math
import os
import sys
import time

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


def config(matcher, cutoffs, let=False):
    """The op's config, as a message (the op takes it serialized); `let`: the LET tool's
    (compute_detection_let_metrics_main: thresholds 0.5 and 0.3, range-aligned, 10% of the
    range but at least 0.5 m, the cameras' mean location as the sensor)."""
    c = metrics_pb2.Config()
    for generator in [breakdown_pb2.Breakdown.OBJECT_TYPE, breakdown_pb2.Breakdown.RANGE]:
        c.breakdown_generator_ids.append(generator)
        d = c.difficulties.add()
        d.levels.append(label_pb2.Label.LEVEL_1)
        d.levels.append(label_pb2.Label.LEVEL_2)
    c.matcher_type = matcher
    for thr in [0.0, 0.5, 0.3, 0.3, 0.3] if let else [0.0, 0.7, 0.5, 0.5, 0.5]:
        c.iou_thresholds.append(thr)
    if let:
        lc = c.let_metric_config
        lc.enabled = True
        lc.align_type = metrics_pb2.Config.LongitudinalErrorTolerantConfig.TYPE_RANGE_ALIGNED
        lc.longitudinal_tolerance_percentage = 0.1
        lc.min_longitudinal_tolerance_meter = 0.5
        lc.sensor_location.x, lc.sensor_location.y, lc.sensor_location.z = 1.43, 0.0, 2.18
    c.box_type = label_pb2.Label.Box.TYPE_2D
    for s in cutoffs:
        c.score_cutoffs.append(s)
    return c


def run(gt, pr, cfg):
    start = time.perf_counter()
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
    print("the op: %.2f s" % (time.perf_counter() - start), file=sys.stderr)
    result = {"range": {}}
    names = config_util_py.get_breakdown_names_from_config(cfg)
    for ap, aph, apl, name in zip(out[0].numpy(), out[1].numpy(), out[2].numpy(), names):
        values = {"ap": float(ap), "aph": float(aph), "apl": float(apl)}
        for number, type_name in TYPES.items():
            type_label = label_pb2.Label.Type.Name(number)
            if name.startswith("OBJECT_TYPE_" + type_label + "_"):
                level = name[len("OBJECT_TYPE_" + type_label + "_"):]
                result.setdefault(type_name, {})[level] = values
            if name.startswith("RANGE_" + type_label + "_"):
                rest = name[len("RANGE_" + type_label + "_"):]
                shard, level = rest.rsplit("_LEVEL_", 1)
                result["range"].setdefault(type_name, {}).setdefault(shard, {})["LEVEL_" + level] = values
    return result


def generate(seed, gt_path, pred_path):
    """Frames of vehicles, pedestrians, signs and cyclists at 0 to 70 m, some of LEVEL_2
    (by the level or by few points), detected with jittered boxes, headings (some flipped)
    and scores, duplicates, misses and false positives; objects close together so that
    matching has choices."""
    import random

    rng = random.Random(seed)
    gts, pds = metrics_pb2.Objects(), metrics_pb2.Objects()
    for f in range(30):
        context, micros = "ctx-%d" % (f // 10), 1000000 + f * 100000
        for k in range(rng.randint(5, 25)):
            label_type = rng.choice([1, 1, 1, 2, 2, 3, 4])
            size = {1: (4.5, 1.9), 2: (0.8, 0.8), 3: (0.6, 0.3), 4: (1.8, 0.7)}[label_type]
            x, y = rng.uniform(-70, 70), rng.uniform(-40, 40)
            if k > 0 and rng.random() < 0.3:  # next to the previous object
                x, y = last[0] + rng.uniform(-2, 2), last[1] + rng.uniform(-2, 2)
            last = (x, y)
            heading = rng.uniform(-math.pi, math.pi)
            o = gts.objects.add()
            o.context_name, o.frame_timestamp_micros = context, micros
            b = o.object.box
            b.center_x, b.center_y, b.center_z = x, y, 1.0
            b.length, b.width, b.height = size[0] * rng.uniform(0.8, 1.2), size[1] * rng.uniform(0.8, 1.2), 1.5
            b.heading = heading
            o.object.type = label_type
            o.object.id = "%s-%d-%d" % (context, f, k)
            o.object.detection_difficulty_level = rng.choice([0, 1, 1, 2])
            o.object.num_lidar_points_in_box = rng.choice([2, 50, 300, 1000])
            for _ in range(rng.choice([0, 1, 1, 1, 2])):
                p = pds.objects.add()
                p.context_name, p.frame_timestamp_micros = context, micros
                q = p.object.box
                q.center_x, q.center_y, q.center_z = x + rng.gauss(0, 0.12), y + rng.gauss(0, 0.12), 1.0
                q.length, q.width, q.height = b.length * rng.uniform(0.85, 1.15), b.width * rng.uniform(0.85, 1.15), 1.5
                q.heading = heading + rng.gauss(0, 0.2) + (math.pi if rng.random() < 0.1 else 0.0)
                p.object.type = label_type if rng.random() < 0.95 else rng.choice([1, 2, 3, 4])
                p.score = rng.random()
        for _ in range(rng.randint(0, 5)):
            p = pds.objects.add()
            p.context_name, p.frame_timestamp_micros = context, micros
            q = p.object.box
            q.center_x, q.center_y, q.center_z = rng.uniform(-70, 70), rng.uniform(-40, 40), 1.0
            q.length, q.width, q.height, q.heading = 4.0, 1.8, 1.5, rng.uniform(-math.pi, math.pi)
            p.object.type = rng.choice([1, 2, 3, 4])
            p.score = rng.random() * 0.5
    with open(gt_path, "wb") as f:
        f.write(gts.SerializeToString())
    with open(pred_path, "wb") as f:
        f.write(pds.SerializeToString())


def main():
    if sys.argv[1] == "--generate":
        generate(int(sys.argv[2]), sys.argv[3], sys.argv[4])
        return
    official_only = sys.argv[1] == "--official-only"  # for timing the op alone
    let_only = sys.argv[1] == "--let-only"
    files = sys.argv[2:] if official_only or let_only else sys.argv[1:]
    frame_ids = {}
    gt = arrays(read(files[0]), frame_ids, True)
    pr = arrays(read(files[1]), frame_ids, False)
    scores = sorted({float(s) for s in pr["score"].numpy()})
    official_cutoffs = [i * 0.01 for i in range(100)] + [1.0]
    official = config(metrics_pb2.MatcherProto.TYPE_HUNGARIAN, official_cutoffs)
    score_first = config(metrics_pb2.MatcherProto.TYPE_SCORE_FIRST, scores)
    json.dump(
        {
            "objects": {"ground_truths": gt["count"], "predictions": pr["count"], "predictions_in_nlz": pr["nlz_count"], "frames": len(frame_ids)},
            "official": None if let_only else run(gt, pr, official),
            "score_first": None if official_only or let_only else run(gt, pr, score_first),
            "let": None if official_only else run(gt, pr, config(metrics_pb2.MatcherProto.TYPE_HUNGARIAN, official_cutoffs, let=True)),
        },
        sys.stdout,
        indent=1,
        sort_keys=True,
    )


main()
