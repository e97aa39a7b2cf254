"""egolab.frames/1 documents as the arguments of `Evaluator.update` (the tests' converter,
also used by crates/python/benches/python.py)."""

from __future__ import annotations

import numpy as np


def _box(b: dict) -> list[float]:
    return [b["x"], b["y"], b["length"], b["width"], b["theta"]]


def _polygon(shape: dict | None):
    if shape is None:
        return None
    assert "polygon" in shape, "the arrays hold polygons only"
    return np.asarray(shape["polygon"], dtype=np.float64)


def frames_as_arrays(document: dict) -> dict:
    """An egolab.frames/1 document as the arguments of Evaluator.update (one frame an item).
    Every frame has the same times (the simulator's)."""
    frames = document["frames"]
    times = np.array([p["t"] for p in frames[0]["ego"]["poses"]])
    args = dict(
        frame_ids=[f["id"] for f in frames],
        ego_poses=np.array([[[p["x"], p["y"], p["theta"]] for p in f["ego"]["poses"]] for f in frames]),
        gt_boxes=[np.array([_box(g["box"]) for g in f["ground_truth"]]).reshape(-1, 5) for f in frames],
        gt_ids=[[g["id"] for g in f["ground_truth"]] for f in frames],
        gt_classes=[[g["class"] for g in f["ground_truth"]] if all("class" in g for g in f["ground_truth"]) else None for f in frames],
        det_boxes=[np.array([_box(d["box"]) for d in f["detections"]]).reshape(-1, 5) for f in frames],
        det_scores=[np.array([d["score"] for d in f["detections"]]) for f in frames],
        det_classes=[[d["class"] for d in f["detections"]] if all("class" in d for d in f["detections"]) else None for f in frames],
        times=times,
        ego_sizes=np.array([[f["ego"]["length"], f["ego"]["width"]] for f in frames]),
        gt_poses=[_poses(f, len(times)) for f in frames],
        gt_polygons=[[_polygon(g.get("boundary")) for g in f["ground_truth"]] for f in frames],
        det_polygons=[[_polygon(d.get("boundary")) for d in f["detections"]] for f in frames],
        det_objects=[_objects(f) for f in frames],
    )
    for f in frames:
        assert all("box" in d for d in f["detections"]), "every simulated detection has a box"
        assert [p["t"] for p in f["ego"]["poses"]] == list(times)
    return args


def _objects(frame: dict) -> np.ndarray:
    index = {g["id"]: i for i, g in enumerate(frame["ground_truth"])}
    return np.array([index[d["object_id"]] if "object_id" in d else -1 for d in frame["detections"]], dtype=np.int64)


def _poses(frame: dict, n_times: int) -> np.ndarray:
    out = np.full((len(frame["ground_truth"]), n_times, 3), np.nan)
    for i, g in enumerate(frame["ground_truth"]):
        for k, p in enumerate(g.get("poses", [])):
            out[i, k] = [p["x"], p["y"], p["theta"]]
    return out


def select(args: dict, rows: slice) -> dict:
    """The arguments of some frames only."""
    return {k: (v[rows] if k != "times" else v) for k, v in args.items()}
