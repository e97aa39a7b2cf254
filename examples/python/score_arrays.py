"""Score detections held as numpy arrays with egolab, then look at the geometry row by row.

Run from the repository's root after `pip install .`:  python examples/python/score_arrays.py
"""

import numpy as np

import egolab

# Two frames seen from an ego at the origin heading +x (x, y, heading). Boxes are x, y,
# length, width, heading, in metres and radians, in the same frame as the ego's pose.
frame_ids = ["scene-1/000", "scene-1/001"]
ego_poses = np.zeros((2, 3))
gt_boxes = [
    np.array([[12.0, 3.5, 4.6, 1.9, 0.0], [30.0, -3.5, 4.4, 1.8, 3.14]]),
    np.array([[11.0, 3.5, 4.6, 1.9, 0.0]]),
]
gt_classes = [["vehicle", "vehicle"], ["vehicle"]]  # Waymo's class names, for its AP too
det_boxes = [
    np.array([[12.3, 3.4, 4.9, 2.0, 0.02], [55.0, 0.0, 4.0, 1.8, 0.0]]),
    np.array([[11.1, 3.6, 4.5, 1.9, 0.01]]),
]
det_scores = [np.array([0.92, 0.31]), np.array([0.88])]
det_classes = [["vehicle", "vehicle"], ["vehicle"]]

evaluator = egolab.Evaluator(ego_size=(4.8, 2.0), metrics=["egocentric", "waymo"])
evaluator.update(frame_ids, ego_poses, gt_boxes, None, gt_classes, det_boxes, det_scores, det_classes)
metrics = evaluator.compute()  # the egolab.metrics/1 document, as a dict
print(f"SDE-AP {metrics['ap']['sde_ap']:.3f}  SDE-APD {metrics['ap']['sde_apd']:.3f}  "
      f"IoU-AP {metrics['ap']['iou_ap']:.3f}")
print("Waymo AP/APH, vehicle, LEVEL_2:", metrics["waymo"]["by_class"]["vehicle"]["LEVEL_2"])

# Row by row: the first ground truth of frame 0 against its detection.
sde = egolab.sde(gt_boxes[0][:1], det_boxes[0][:1])  # columns SDE, SDE_lat, SDE_lon
iou = egolab.iou(gt_boxes[0][:1], det_boxes[0][:1])
print(f"SDE {sde[0, 0]:.3f} m (lat {sde[0, 1]:+.3f}, lon {sde[0, 2]:+.3f}), IoU {iou[0]:.3f}")
