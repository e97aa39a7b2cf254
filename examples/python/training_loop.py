"""SDE-APD per validation epoch, torchmetrics-style: `update` per batch, `compute` at the end.

The "detector" here is the ground truth with noise that shrinks as training goes on; put your
model's outputs in its place. Run from the repository's root after `pip install .`:
python examples/python/training_loop.py
"""

import numpy as np

import egolab

rng = np.random.default_rng(0)


def validation_batches(n_batches=5, batch_size=8):
    """Batches of frames: each with a few cars ahead of an ego at the origin."""
    for b in range(n_batches):
        ids, gts = [], []
        for i in range(batch_size):
            n = rng.integers(1, 6)
            gt = np.column_stack([rng.uniform(5, 40, n), rng.uniform(-8, 8, n),
                                  rng.uniform(3.8, 5.2, n), rng.uniform(1.7, 2.1, n), rng.uniform(-0.2, 0.2, n)])
            ids.append(f"val/{b:03d}/{i:02d}")
            gts.append(gt)
        yield ids, gts


def detect(gt_boxes, noise):
    """A stand-in detector: every object found, its box off by `noise` metres."""
    dets = [g + rng.normal(0, noise, g.shape) * [1, 1, 0.3, 0.3, 0.05] for g in gt_boxes]
    return dets, [rng.uniform(0.3, 1.0, len(d)) for d in dets]


for epoch, noise in enumerate([0.6, 0.3, 0.1]):
    evaluator = egolab.Evaluator(ego_size=(4.8, 2.0), pairs=False)
    for frame_ids, gt_boxes in validation_batches():
        det_boxes, det_scores = detect(gt_boxes, noise)
        evaluator.update(frame_ids, np.zeros((len(frame_ids), 3)), gt_boxes,
                         det_boxes=det_boxes, det_scores=det_scores)
    ap = evaluator.compute()["ap"]
    print(f"epoch {epoch}: SDE-APD {ap['sde_apd']:.3f}  IoU-AP {ap['iou_ap']:.3f}  ({len(evaluator)} frames)")
