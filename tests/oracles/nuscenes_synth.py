"""A small synthetic nuScenes data set in the v1.0 table layout, and the devkit's own reading.

Usage: nuscenes_synth.py DATAROOT SEED  ->  writes DATAROOT/v1.0-mini/*.json and
DATAROOT/results.json, loads them with `nuscenes.nuscenes.NuScenes` (so the layout is the
one the devkit reads), and prints JSON:

  {"ground_truth": {SAMPLE: [[instance, x, y, length, width, yaw, category], ...]},
   "detections": {SAMPLE: [[x, y, length, width, yaw, detection_name, score], ...]},
   "kept_ground_truth": {SAMPLE: [[instance, detection_name], ...]},
   "kept_detections": {SAMPLE: count},
   "ego": {SAMPLE: [x, y, yaw]}}

Boxes in the ego frame of the sample's LIDAR_TOP key frame, moved as the devkit moves them
(`Box.translate(-ego.translation)`, `Box.rotate(ego.rotation.inverse)`), the yaw its
`quaternion_yaw`. "kept_*" are what the devkit's evaluation keeps: `category_to_detection_name`,
then `add_center_dist` and `filter_eval_boxes` with the `detection_cvpr_2019` ranges.
Two scenes of 4 key frames 0.5 s apart, LIDAR_TOP at 20 Hz between them, a camera whose
sample_data must be ignored; ego poses turning, pitched and rolled a little; objects of
mapped and unmapped categories, some without points, some beyond their class's range.
"""

import json
import math
import os
import random
import sys

import numpy as np
from pyquaternion import Quaternion

from nuscenes_tables import VERSION, add, common, finish_instances, quat, sweeps, tables, token, write

DATAROOT, SEED = sys.argv[1], int(sys.argv[2])
rng = random.Random(SEED)

CATEGORIES = ["vehicle.car", "human.pedestrian.adult", "animal", "movable_object.trafficcone",
              "vehicle.bus.rigid", "vehicle.emergency.police", "human.pedestrian.police_officer",
              "vehicle.bicycle"]
category_token, sensors, log = common(CATEGORIES)


def ego_at(scene, time_s):
    """A turning, slightly pitched and rolled drive, different per scene."""
    yaw0 = 0.7 * scene + 0.3
    yaw = yaw0 + 0.08 * time_s
    x = 600.0 + 100.0 * scene + 8.0 * time_s * math.cos(yaw0)
    y = 1700.0 - 50.0 * scene + 8.0 * time_s * math.sin(yaw0)
    return [x, y, 0.1 * time_s], quat(yaw, 0.02 * math.sin(time_s), 0.01 * math.cos(time_s))


T0 = 1_533_151_603_000_000
for scene in range(2):
    scene_token = token("scene")
    samples = []
    instances = []
    for k in range(8):
        category = CATEGORIES[k]
        instances.append({"token": token("inst"), "category_token": category_token[category],
                          "nbr_annotations": 0, "first_annotation_token": "", "last_annotation_token": "",
                          "_chain": [], "_category": category,
                          "_start": [rng.uniform(-40, 40), rng.uniform(-40, 40)],
                          "_v": [rng.uniform(-5, 5), rng.uniform(-5, 5)],
                          "_yaw": rng.uniform(-math.pi, math.pi),
                          "_size": [rng.uniform(0.5, 3.0), rng.uniform(0.5, 12.0), rng.uniform(1, 4)]})
    lidar_chain, cam_chain = [], []
    for i in range(4):
        t_us = T0 + scene * 100_000_000 + i * 500_000
        sample = {"token": token("sample"), "timestamp": t_us, "scene_token": scene_token, "data": None}
        sample.pop("data")
        add("sample", sample, samples)
        sweeps(sample, lambda ts: ego_at(scene, (ts - T0) / 1e6), sensors, lidar_chain, cam_chain)
        ego_t, _ = ego_at(scene, (t_us - T0) / 1e6)
        for n, inst in enumerate(instances):
            if n == 7 and i == 2:
                continue  # the bicycle is unseen at one sample: its track has a hole
            x = ego_t[0] + inst["_start"][0] + inst["_v"][0] * 0.5 * i
            y = ego_t[1] + inst["_start"][1] + inst["_v"][1] * 0.5 * i
            ann = {"token": token("ann"), "sample_token": sample["token"], "instance_token": inst["token"],
                   "visibility_token": "", "attribute_tokens": [],
                   "translation": [x, y, rng.uniform(-1, 2)], "size": inst["_size"],
                   "rotation": quat(inst["_yaw"] + 0.1 * i, rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)),
                   "num_lidar_pts": 0 if (n == 1 and i == 1) else rng.randint(1, 200),
                   "num_radar_pts": rng.randint(0, 3) if n != 1 else 0}
            add("sample_annotation", ann, inst["_chain"])
    finish_instances(instances)
    tables["scene"].append({"token": scene_token, "log_token": log, "nbr_samples": len(samples),
                            "first_sample_token": samples[0]["token"], "last_sample_token": samples[-1]["token"],
                            "name": f"scene-{scene + 1:04d}", "description": "synthetic"})

DETECTION_NAMES = ["car", "pedestrian", "traffic_cone", "bus", "bicycle", "truck"]
results = {}
for sample in tables["sample"]:
    boxes = []
    for ann in [a for a in tables["sample_annotation"] if a["sample_token"] == sample["token"]]:
        boxes.append({"sample_token": sample["token"],
                      "translation": [c + rng.uniform(-0.3, 0.3) for c in ann["translation"]],
                      "size": [s * rng.uniform(0.9, 1.1) for s in ann["size"]],
                      "rotation": quat(rng.uniform(-math.pi, math.pi), rng.uniform(-0.05, 0.05)),
                      "velocity": [0.0, 0.0], "detection_name": rng.choice(DETECTION_NAMES),
                      "detection_score": rng.uniform(0.05, 1.0), "attribute_name": ""})
    results[sample["token"]] = boxes
write(DATAROOT, results)

# The devkit's reading.
from nuscenes.eval.common.config import config_factory  # noqa: E402
from nuscenes.eval.common.loaders import add_center_dist, filter_eval_boxes, load_prediction  # noqa: E402
from nuscenes.eval.common.data_classes import EvalBoxes  # noqa: E402
from nuscenes.eval.detection.data_classes import DetectionBox  # noqa: E402
from nuscenes.eval.detection.utils import category_to_detection_name  # noqa: E402
from nuscenes.nuscenes import NuScenes  # noqa: E402
from nuscenes.utils.data_classes import Box  # noqa: E402
from nuscenes.eval.common.utils import quaternion_yaw  # noqa: E402

nusc = NuScenes(version=VERSION, dataroot=DATAROOT, verbose=False)


def ego_pose(sample_token):
    sd = nusc.get("sample_data", nusc.get("sample", sample_token)["data"]["LIDAR_TOP"])
    return nusc.get("ego_pose", sd["ego_pose_token"])


def in_ego(box, pose):
    box.translate(-np.array(pose["translation"]))
    box.rotate(Quaternion(pose["rotation"]).inverse)
    return [float(box.center[0]), float(box.center[1]), float(box.wlh[1]), float(box.wlh[0]),
            float(quaternion_yaw(box.orientation))]


out = {"ground_truth": {}, "detections": {}, "kept_ground_truth": {}, "kept_detections": {}, "ego": {}}
gt_boxes = EvalBoxes()
for sample in nusc.sample:
    pose = ego_pose(sample["token"])
    out["ego"][sample["token"]] = [pose["translation"][0], pose["translation"][1],
                                   float(quaternion_yaw(Quaternion(pose["rotation"])))]
    rows, kept = [], []
    for ann_token in sample["anns"]:
        ann = nusc.get("sample_annotation", ann_token)
        rows.append([ann["instance_token"]] + in_ego(nusc.get_box(ann_token), pose) + [ann["category_name"]])
        name = category_to_detection_name(ann["category_name"])
        if name is not None:
            kept.append(DetectionBox(sample_token=sample["token"], translation=ann["translation"], size=ann["size"],
                                     rotation=ann["rotation"], num_pts=ann["num_lidar_pts"] + ann["num_radar_pts"],
                                     detection_name=name, attribute_name=""))
            kept[-1].instance = ann["instance_token"]
    out["ground_truth"][sample["token"]] = rows
    gt_boxes.add_boxes(sample["token"], kept)
pred_boxes, _ = load_prediction(os.path.join(DATAROOT, "results.json"), 500, DetectionBox, verbose=False)
for sample_token in pred_boxes.sample_tokens:
    pose = ego_pose(sample_token)
    out["detections"][sample_token] = [
        in_ego(Box(b.translation, b.size, Quaternion(b.rotation)), pose) + [b.detection_name, b.detection_score]
        for b in pred_boxes[sample_token]]
cfg = config_factory("detection_cvpr_2019")
gt_boxes = filter_eval_boxes(nusc, add_center_dist(nusc, gt_boxes), cfg.class_range, verbose=False)
pred_boxes = filter_eval_boxes(nusc, add_center_dist(nusc, pred_boxes), cfg.class_range, verbose=False)
for sample_token in gt_boxes.sample_tokens:
    out["kept_ground_truth"][sample_token] = [[b.instance, b.detection_name] for b in gt_boxes[sample_token]]
for sample_token in pred_boxes.sample_tokens:
    out["kept_detections"][sample_token] = len(pred_boxes[sample_token])
json.dump(out, sys.stdout)
