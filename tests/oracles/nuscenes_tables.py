"""The nuScenes v1.0 table layout, written by the synthetic data sets of nuscenes_synth.py and
nuscenes_eval.py: the tables, tokens, rotations, prev/next chains, the sensors, log and map."""

import json
import os

from pyquaternion import Quaternion

VERSION = "v1.0-mini"
tables = {name: [] for name in [
    "attribute", "calibrated_sensor", "category", "ego_pose", "instance", "log", "map",
    "sample", "sample_annotation", "sample_data", "scene", "sensor", "visibility"]}
counter = [0]


def token(kind):
    counter[0] += 1
    return f"{kind}{counter[0]:04d}"


def quat(yaw, pitch=0.0, roll=0.0):
    q = (Quaternion(axis=[0, 0, 1], angle=yaw) * Quaternion(axis=[0, 1, 0], angle=pitch)
         * Quaternion(axis=[1, 0, 0], angle=roll))
    return [q.w, q.x, q.y, q.z]


def add(table, record, chain):
    """Appends `record`, linking it to the previous one of `chain` (prev/next)."""
    if chain:
        chain[-1]["next"] = record["token"]
        record["prev"] = chain[-1]["token"]
    else:
        record["prev"] = ""
    record["next"] = ""
    chain.append(record)
    tables[table].append(record)


def common(categories):
    """The categories' rows, then a LIDAR_TOP and a CAM_FRONT sensor, a log and a map; returns
    (category token by name, calibrated sensor token by channel)."""
    category_token = {}
    for name in categories:
        t = token("cat")
        category_token[name] = t
        tables["category"].append({"token": t, "name": name, "description": name})
    sensors = {}
    for channel, modality in [("LIDAR_TOP", "lidar"), ("CAM_FRONT", "camera")]:
        s, c = token("sensor"), token("calib")
        sensors[channel] = c
        tables["sensor"].append({"token": s, "channel": channel, "modality": modality})
        tables["calibrated_sensor"].append({"token": c, "sensor_token": s, "translation": [0.9, 0.0, 1.8],
                                            "rotation": [1.0, 0.0, 0.0, 0.0], "camera_intrinsic": []})
    log = token("log")
    tables["log"].append({"token": log, "logfile": "synthetic", "vehicle": "n000", "date_captured": "2026-12-22",
                          "location": "singapore-onenorth"})
    tables["map"].append({"token": token("map"), "category": "semantic_prior", "filename": "", "log_tokens": [log]})
    return category_token, sensors, log


def sweeps(sample, pose_at, sensors, lidar_chain, cam_chain):
    """The sample's sensor data: LIDAR_TOP at 20 Hz, the key frame then 9 sweeps before the next
    sample (the last sample's after it too, as a scene's recording runs on), each with its ego
    pose `pose_at(timestamp) -> (translation, rotation)`; and a camera frame whose pose must be
    ignored."""
    t_us = sample["timestamp"]
    for j in range(10):
        ts = t_us + j * 50_000
        translation, rotation = pose_at(ts)
        pose = {"token": token("pose"), "timestamp": ts, "translation": translation, "rotation": rotation}
        tables["ego_pose"].append(pose)
        add("sample_data", {"token": token("sd"), "sample_token": sample["token"], "ego_pose_token": pose["token"],
                            "calibrated_sensor_token": sensors["LIDAR_TOP"], "timestamp": ts,
                            "fileformat": "pcd", "is_key_frame": j == 0, "height": 0, "width": 0,
                            "filename": f"samples/LIDAR_TOP/{ts}.pcd.bin"}, lidar_chain)
    cam_pose = {"token": token("pose"), "timestamp": t_us + 10_000, "translation": [0.0, 0.0, 0.0],
                "rotation": [1.0, 0.0, 0.0, 0.0]}
    tables["ego_pose"].append(cam_pose)
    add("sample_data", {"token": token("sd"), "sample_token": sample["token"], "ego_pose_token": cam_pose["token"],
                        "calibrated_sensor_token": sensors["CAM_FRONT"], "timestamp": t_us + 10_000,
                        "fileformat": "jpg", "is_key_frame": True, "height": 900, "width": 1600,
                        "filename": f"samples/CAM_FRONT/{t_us}.jpg"}, cam_chain)


def finish_instances(instances):
    """Fills each instance's annotation count and ends from its `_chain`, drops the `_` keys."""
    for inst in instances:
        chain = inst.pop("_chain")
        inst["nbr_annotations"] = len(chain)
        inst["first_annotation_token"] = chain[0]["token"]
        inst["last_annotation_token"] = chain[-1]["token"]
        for key in [k for k in inst if k.startswith("_")]:
            inst.pop(key)
        tables["instance"].append(inst)


def write(dataroot, results):
    """The tables under DATAROOT/v1.0-mini/ and the results file DATAROOT/results.json."""
    os.makedirs(os.path.join(dataroot, VERSION), exist_ok=True)
    for name, rows in tables.items():
        with open(os.path.join(dataroot, VERSION, name + ".json"), "w") as f:
            json.dump(rows, f, indent=0)
    with open(os.path.join(dataroot, "results.json"), "w") as f:
        json.dump({"meta": {"use_lidar": True, "use_camera": False, "use_radar": False, "use_map": False,
                            "use_external": False}, "results": results}, f)
