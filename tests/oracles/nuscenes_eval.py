"""A synthetic nuScenes data set with detections, evaluated by the devkit's DetectionEval.

Usage: nuscenes_eval.py DATAROOT SEED  ->  writes DATAROOT/v1.0-mini/*.json and
DATAROOT/results.json, runs `DetectionEval` (`detection_cvpr_2019`, split `mini_val`) and
prints its `metrics_summary` as JSON (NaN as null).

The two scenes of `mini_val`, 12 key frames 0.5 s apart each; ego poses turning, pitched and
rolled (the devkit measures in the global frame); objects of all ten detection classes and
of unmapped categories, moving, with attributes (some without), some unseen for a while (the
velocity's time limits), some without points or beyond their range; a bicycle rack with a
bicycle in it. Detections: most objects found, with position, size, yaw (sometimes turned
round), velocity and attribute errors, sometimes the wrong class; false positives; scores
that follow the errors loosely.
"""

import json
import math
import os
import random
import sys
import tempfile

from nuscenes_tables import VERSION, add, common, finish_instances, quat, sweeps, tables, token, write

DATAROOT, SEED = sys.argv[1], int(sys.argv[2])
rng = random.Random(SEED)

CLASSES = {  # category: (detection class, typical size w, l, h, speed m/s, attributes)
    "vehicle.car": ("car", (1.9, 4.6, 1.7), 8.0, ["vehicle.moving", "vehicle.parked", "vehicle.stopped"]),
    "vehicle.truck": ("truck", (2.5, 7.0, 3.0), 6.0, ["vehicle.moving", "vehicle.parked"]),
    "vehicle.bus.rigid": ("bus", (2.9, 11.0, 3.5), 6.0, ["vehicle.moving", "vehicle.stopped"]),
    "vehicle.trailer": ("trailer", (2.5, 10.0, 3.8), 3.0, ["vehicle.parked"]),
    "vehicle.construction": ("construction_vehicle", (2.8, 6.5, 3.2), 1.0, ["vehicle.parked"]),
    "human.pedestrian.adult": ("pedestrian", (0.7, 0.7, 1.8), 1.4,
                               ["pedestrian.moving", "pedestrian.standing", "pedestrian.sitting_lying_down"]),
    "human.pedestrian.child": ("pedestrian", (0.5, 0.5, 1.2), 1.0, ["pedestrian.moving"]),
    "vehicle.motorcycle": ("motorcycle", (0.8, 2.1, 1.5), 6.0, ["cycle.with_rider", "cycle.without_rider"]),
    "vehicle.bicycle": ("bicycle", (0.6, 1.8, 1.3), 4.0, ["cycle.with_rider", "cycle.without_rider"]),
    "movable_object.trafficcone": ("traffic_cone", (0.4, 0.4, 1.0), 0.0, []),
    "movable_object.barrier": ("barrier", (2.5, 0.5, 1.0), 0.0, []),
    "animal": (None, (0.5, 1.0, 0.8), 2.0, []),
    "static_object.bicycle_rack": (None, (1.5, 4.0, 1.2), 0.0, []),
}
ATTRIBUTES = ["pedestrian.moving", "pedestrian.sitting_lying_down", "pedestrian.standing", "cycle.with_rider",
              "cycle.without_rider", "vehicle.moving", "vehicle.parked", "vehicle.stopped"]
category_token, sensors, log = common(list(CLASSES))
attribute_token = {}
for name in ATTRIBUTES:
    attribute_token[name] = token("attr")
    tables["attribute"].append({"token": attribute_token[name], "name": name, "description": name})
KEY_FRAMES = 12


def ego_at(scene, time_s):
    """A turning, pitched and rolled drive."""
    yaw = 0.4 + 1.3 * scene + 0.05 * time_s
    x = 300.0 + 200.0 * scene + 30.0 * math.sin(0.2 * time_s)
    y = 900.0 + 3.0 * time_s
    return [x, y, 0.2 * math.sin(time_s)], quat(yaw, 0.03 * math.sin(time_s), 0.02 * math.cos(0.7 * time_s))


T0 = 1_533_151_603_000_000
velocity_of = {}
for scene, name in enumerate(["scene-0103", "scene-0916"]):
    scene_token = token("scene")
    samples = []
    instances = []
    categories = [c for c in CLASSES for _ in range(3 if CLASSES[c][0] in ("car", "pedestrian") else 2)]
    for category in categories:
        _, size, speed, attributes = CLASSES[category]
        heading = rng.uniform(-math.pi, math.pi)
        v = speed * rng.uniform(0.0, 1.2)
        instances.append({"token": token("inst"), "category_token": category_token[category],
                          "nbr_annotations": 0, "first_annotation_token": "", "last_annotation_token": "",
                          "_chain": [], "_category": category,
                          "_start": [rng.uniform(-45, 45), rng.uniform(-45, 45), rng.uniform(-1.0, 1.0)],
                          "_v": [v * math.cos(heading), v * math.sin(heading)], "_yaw": heading,
                          "_size": [s * rng.uniform(0.85, 1.15) for s in size],
                          "_attributes": attributes,
                          # Unseen from this key frame for `_gap` key frames (0: always seen).
                          "_hole": rng.randrange(2, KEY_FRAMES - 3), "_gap": rng.choice([0, 0, 1, 2, 4])})
    # A bicycle rack with a bicycle parked in it, and a detection of that bicycle.
    rack = next(i for i in instances if i["_category"] == "static_object.bicycle_rack")
    rack["_v"], rack["_gap"] = [0.0, 0.0], 0
    parked = next(i for i in instances if i["_category"] == "vehicle.bicycle")
    parked.update({"_v": [0.0, 0.0], "_gap": 0, "_yaw": rack["_yaw"],
                   "_start": [rack["_start"][0] + 0.5 * math.cos(rack["_yaw"]),
                              rack["_start"][1] + 0.5 * math.sin(rack["_yaw"]), rack["_start"][2]]})
    lidar_chain, cam_chain = [], []
    for i in range(KEY_FRAMES):
        t_us = T0 + scene * 100_000_000 + i * 500_000
        sample = {"token": token("sample"), "timestamp": t_us, "scene_token": scene_token}
        add("sample", sample, samples)
        sweeps(sample, lambda ts: ego_at(scene, (ts - T0) / 1e6), sensors, lidar_chain, cam_chain)
        # Objects move about where the ego is mid-scene (their own velocities are global).
        origin, _ = ego_at(scene, (T0 + scene * 100_000_000 + KEY_FRAMES * 250_000 - T0) / 1e6)
        for inst in instances:
            if inst["_hole"] <= i < inst["_hole"] + inst["_gap"]:
                continue
            t = 0.5 * i
            attributes = inst["_attributes"]
            attribute = [] if not attributes or rng.random() < 0.1 else [attribute_token[rng.choice(attributes)]]
            ann = {"token": token("ann"), "sample_token": sample["token"], "instance_token": inst["token"],
                   "visibility_token": "", "attribute_tokens": attribute,
                   "translation": [origin[0] + inst["_start"][0] + inst["_v"][0] * t,
                                   origin[1] + inst["_start"][1] + inst["_v"][1] * t, inst["_start"][2]],
                   "size": inst["_size"],
                   "rotation": quat(inst["_yaw"] + rng.uniform(-0.02, 0.02), rng.uniform(-0.03, 0.03)),
                   "num_lidar_pts": 0 if rng.random() < 0.05 else rng.randint(1, 300),
                   "num_radar_pts": 0 if rng.random() < 0.5 else rng.randint(1, 5)}
            add("sample_annotation", ann, inst["_chain"])
    velocity_of.update({inst["token"]: inst["_v"] for inst in instances})
    finish_instances(instances)
    tables["scene"].append({"token": scene_token, "log_token": log, "nbr_samples": len(samples),
                            "first_sample_token": samples[0]["token"], "last_sample_token": samples[-1]["token"],
                            "name": name, "description": "synthetic"})

DETECTION_NAMES = ["car", "truck", "bus", "trailer", "construction_vehicle", "pedestrian", "motorcycle", "bicycle",
                   "traffic_cone", "barrier"]
instance_category = {i["token"]: next(n for n, t in category_token.items() if t == i["category_token"])
                     for i in tables["instance"]}
attribute_name = {t: n for n, t in attribute_token.items()}
results = {}
for sample in tables["sample"]:
    boxes = []
    ego_t = ego_at(0 if sample["scene_token"] == tables["scene"][0]["token"] else 1,
                   (sample["timestamp"] - T0) / 1e6)[0]
    for ann in [a for a in tables["sample_annotation"] if a["sample_token"] == sample["token"]]:
        name, _, speed, attributes = CLASSES[instance_category[ann["instance_token"]]]
        if name is None or rng.random() < 0.15:
            continue  # unmapped, or missed
        quality = rng.random()
        sigma = 0.1 + 1.2 * quality
        chain_v = [v + rng.gauss(0, 0.3 + speed * 0.1) for v in velocity_of[ann["instance_token"]]]
        yaw = math.atan2(2 * (ann["rotation"][0] * ann["rotation"][3]), 1 - 2 * ann["rotation"][3] ** 2)
        if rng.random() < 0.1:
            yaw += math.pi  # turned round
        given = attribute_name.get(ann["attribute_tokens"][0]) if ann["attribute_tokens"] else None
        boxes.append({"sample_token": sample["token"],
                      "translation": [ann["translation"][0] + rng.gauss(0, sigma),
                                      ann["translation"][1] + rng.gauss(0, sigma),
                                      ann["translation"][2] + rng.gauss(0, 0.2)],
                      "size": [s * rng.uniform(0.8, 1.25) for s in ann["size"]],
                      "rotation": quat(yaw + rng.gauss(0, 0.15), rng.uniform(-0.02, 0.02)),
                      "velocity": chain_v,
                      "detection_name": name if rng.random() < 0.9 else rng.choice(DETECTION_NAMES),
                      "detection_score": round(min(0.999, max(0.01, 1.0 - 0.6 * quality + rng.gauss(0, 0.15))), 12),
                      "attribute_name": (given if given and rng.random() < 0.7
                                         else rng.choice(attributes) if attributes else "")})
    for _ in range(rng.randint(2, 6)):  # false positives
        name = rng.choice(DETECTION_NAMES)
        boxes.append({"sample_token": sample["token"],
                      "translation": [ego_t[0] + rng.uniform(-40, 40), ego_t[1] + rng.uniform(-40, 40), 0.0],
                      "size": [rng.uniform(0.4, 3.0), rng.uniform(0.4, 8.0), rng.uniform(0.8, 3.0)],
                      "rotation": quat(rng.uniform(-math.pi, math.pi)), "velocity": [rng.gauss(0, 3), 0.0],
                      "detection_name": name, "detection_score": round(rng.uniform(0.01, 0.6), 12),
                      "attribute_name": ""})
    results[sample["token"]] = boxes
write(DATAROOT, results)

# The devkit's evaluation.
from nuscenes.eval.common.config import config_factory  # noqa: E402
from nuscenes.eval.detection.evaluate import DetectionEval  # noqa: E402
from nuscenes.nuscenes import NuScenes  # noqa: E402

nusc = NuScenes(version=VERSION, dataroot=DATAROOT, verbose=False)
evaluation = DetectionEval(nusc, config_factory("detection_cvpr_2019"), os.path.join(DATAROOT, "results.json"),
                           eval_set="mini_val", output_dir=tempfile.mkdtemp(), verbose=False)
metrics, _ = evaluation.evaluate()
summary = metrics.serialize()
summary.pop("eval_time")
summary.pop("cfg")


def no_nan(value):
    if isinstance(value, dict):
        return {k: no_nan(v) for k, v in value.items()}
    return None if isinstance(value, float) and math.isnan(value) else value


json.dump(no_nan(summary), sys.stdout)
