"""egolab: egocentric metrics of 3D object detection (Deng et al., NeurIPS 2021) in Python.

Arrays in, the numbers ``egolab eval`` computes out::

    import egolab
    ev = egolab.Evaluator(ego_size=(4.8, 2.0))
    ev.update(frame_ids, ego_poses, gt_boxes, gt_ids, gt_classes, det_boxes, det_scores, det_classes)
    metrics = ev.compute()          # the egolab.metrics/1 document, as a dict
    metrics["ap"]["sde_apd"]

Boxes are ``[N, 5]`` arrays of x, y, length, width, heading (metres, radians), in one frame of
reference with the ego's poses (x, y, heading). ``egolab.io`` reads data sets' own files and
OpenPCDet's ``result.pkl``; ``iou``, ``sde`` and ``collides`` work row by row on arrays;
``study_shard`` and ``merge_study`` split a study across machines (``egolab.ray`` on Ray).
"""

from ._egolab import (
    Evaluator,
    Frames,
    InputError,
    __version__,
    collides,
    evaluate,
    frames_from_arrays,
    iou,
    load_frames,
    merge_study,
    run_scenario,
    sde,
    study,
    study_shard,
)
from . import io

__all__ = [
    "Evaluator",
    "Frames",
    "InputError",
    "__version__",
    "collides",
    "evaluate",
    "frames_from_arrays",
    "io",
    "iou",
    "load_frames",
    "merge_study",
    "run_scenario",
    "sde",
    "study",
    "study_shard",
]
