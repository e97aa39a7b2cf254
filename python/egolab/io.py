"""Frames from files: egolab's own format, data sets' own files, OpenPCDet's results.

Each function returns ``egolab.Frames``, which ``egolab.evaluate`` and
``Evaluator.update_frames`` take; ``Frames.to_json()`` writes them as ``egolab.frames/1``.
The data-set readers are the ones ``egolab eval --format`` runs (docs/formats.md says what
each reads and every transform); their keyword arguments are its flags.
"""

from __future__ import annotations

import os
import pickle
from typing import Any, Mapping, Sequence, Union

import numpy as np

from ._egolab import Frames, frames_from_arrays, load_av2, load_frames, load_kitti, load_nuscenes, load_waymo

__all__ = ["from_openpcdet", "load_av2", "load_frames", "load_kitti", "load_nuscenes", "load_waymo"]

PathLike = Union[str, "os.PathLike[str]"]

# OpenPCDet's boxes are x, y, z, dx, dy, dz, heading (dx along the heading): egolab's
# bird's-eye box is x, y, dx, dy, heading.
_BEV = [0, 1, 3, 4, 6]


def _load(source: Union[PathLike, Sequence[Mapping[str, Any]]]) -> Sequence[Mapping[str, Any]]:
    if isinstance(source, (str, os.PathLike)):
        # pickle runs code from the file: read only results and infos you made yourself.
        with open(source, "rb") as f:
            return pickle.load(f)
    return source


def _rows(boxes: Any) -> np.ndarray:
    """OpenPCDet's ``[N, 7]`` (or ``[N, 9]``, with velocities) boxes; an empty list as ``[0, 7]``."""
    boxes = np.asarray(boxes, dtype=np.float64)
    return boxes.reshape(0, 7) if boxes.size == 0 else boxes


def _frame_id(info: Mapping[str, Any]) -> str:
    """The id a result names its frame by: Waymo's ``frame_id``, nuScenes' ``token``, KITTI's
    ``point_cloud.lidar_idx``."""
    for key in ("frame_id", "token"):
        if key in info:
            return str(info[key])
    if "point_cloud" in info and "lidar_idx" in info["point_cloud"]:
        return str(info["point_cloud"]["lidar_idx"])
    raise ValueError(f"an info has none of frame_id, token, point_cloud.lidar_idx (keys: {sorted(info)})")


def _ground_truth(info: Mapping[str, Any]):
    """Boxes, names and ids of an info: ``annos`` (KITTI, Waymo; KITTI's names end with the
    DontCare regions, which have no box) or ``gt_boxes``/``gt_names`` (nuScenes)."""
    if "annos" in info:
        annos = info["annos"]
        boxes = _rows(annos["gt_boxes_lidar"])
        names = [str(n) for n in annos["name"][: len(boxes)]]
        ids = [str(i) for i in annos["obj_ids"][: len(boxes)]] if "obj_ids" in annos else None
    else:
        boxes = _rows(info["gt_boxes"])
        names = [str(n) for n in info["gt_names"]]
        ids = None
    return boxes, names, ids


def from_openpcdet(
    results: Union[PathLike, Sequence[Mapping[str, Any]]],
    infos: Union[PathLike, Sequence[Mapping[str, Any]]],
    *,
    ego_size: "tuple[float, float]",
    ego_ahead: float = 0.0,
    classes: "Sequence[str] | None" = None,
) -> Frames:
    """OpenPCDet's detections (``result.pkl``: per frame ``name``, ``score``, ``boxes_lidar``,
    ``frame_id``) against the ground truth of its data set's infos (``*_infos_*.pkl``), one
    frame each, in the infos' order; a frame without a result has no detections.

    Boxes stay in the lidar frame, so the ego sits at its origin facing +x: ``ego_ahead`` is
    how far the ego box's centre lies ahead of the lidar (m). Single frames: t = 0 only.
    ``classes``: keep only these class names (both sides). Both arguments may be paths or
    the lists already loaded (pickle runs code: load only files you trust).
    """
    results = _load(results)
    infos = _load(infos)
    by_frame = {}
    for r, result in enumerate(results):
        if "frame_id" not in result:
            raise ValueError(f"results[{r}]: no frame_id (keys: {sorted(result)})")
        by_frame[str(result["frame_id"])] = result
    keep = None if classes is None else set(classes)
    ids, gt_boxes, gt_ids, gt_classes = [], [], [], []
    det_boxes, det_scores, det_classes = [], [], []
    for info in infos:
        frame = _frame_id(info)
        boxes, names, object_ids = _ground_truth(info)
        mask = np.array([keep is None or n in keep for n in names], dtype=bool)
        ids.append(frame)
        gt_boxes.append(boxes[mask][:, _BEV])
        gt_classes.append([n for n, k in zip(names, mask) if k])
        gt_ids.append(None if object_ids is None else [i for i, k in zip(object_ids, mask) if k])
        result = by_frame.pop(frame, None)
        if result is None:
            det_boxes.append(np.zeros((0, 5)))
            det_scores.append(np.zeros(0))
            det_classes.append([])
            continue
        pred = _rows(result["boxes_lidar"])
        dmask = np.array([keep is None or str(n) in keep for n in result["name"]], dtype=bool)
        det_boxes.append(pred[dmask][:, _BEV])
        det_scores.append(np.asarray(result["score"], dtype=np.float64)[dmask])
        det_classes.append([str(n) for n, k in zip(result["name"], dmask) if k])
    if by_frame:
        raise ValueError(f"results name frames the infos do not have: {sorted(by_frame)[:5]}")
    if any(i is None for i in gt_ids):
        gt_ids = None
    poses = np.tile([ego_ahead, 0.0, 0.0], (len(ids), 1))
    return frames_from_arrays(
        ids, poses, gt_boxes, gt_ids, gt_classes, det_boxes, det_scores, det_classes, ego_sizes=ego_size
    )
