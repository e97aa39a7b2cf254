"""Argoverse 2 cuboids as the `av2` package reads them.

Usage: av2_boxes.py FILE.feather [FILE.feather ...]  ->  JSON on stdout:
  {FILE: [[log_id or null, timestamp_ns, track_uuid or null, x, y, length, width, yaw], ...]}

Rows in file order. `read_feather` is av2.utils.io's; the yaw is the one av2's detection
evaluation uses, `mat_to_xyz(quat_to_mat(q))[..., 2]`.
"""

import json
import sys

from av2.geometry.geometry import mat_to_xyz, quat_to_mat
from av2.utils.io import read_feather
from pathlib import Path


def boxes(path):
    frame = read_feather(Path(path))
    quats = frame[["qw", "qx", "qy", "qz"]].to_numpy()
    yaws = mat_to_xyz(quat_to_mat(quats))[..., 2]
    logs = frame["log_id"].tolist() if "log_id" in frame else [None] * len(frame)
    tracks = frame["track_uuid"].tolist() if "track_uuid" in frame else [None] * len(frame)
    rows = []
    for i in range(len(frame)):
        rows.append(
            [
                logs[i],
                int(frame["timestamp_ns"].iloc[i]),
                tracks[i],
                float(frame["tx_m"].iloc[i]),
                float(frame["ty_m"].iloc[i]),
                float(frame["length_m"].iloc[i]),
                float(frame["width_m"].iloc[i]),
                float(yaws[i]),
            ]
        )
    return rows


json.dump({path: boxes(path) for path in sys.argv[1:]}, sys.stdout)
