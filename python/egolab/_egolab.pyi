"""Type stubs of egolab's native module (crates/python)."""

from __future__ import annotations

import os
from typing import Any, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

Array = npt.ArrayLike
PathLike = Union[str, "os.PathLike[str]"]
Metrics = Union[str, Sequence[str], None]

class InputError(ValueError):
    """A bad input file or scenario; the message names the file, where in it, and what was expected."""

class Frames:
    """Frames held natively (from a file, a data set, arrays, a simulation)."""
    def __len__(self) -> int: ...
    def ids(self) -> list[str]:
        """The frames' ids, in order."""
    def to_json(self) -> str:
        """The frames as an egolab.frames/1 document."""

class Evaluator:
    """Scores detections against ground truth frame by frame, as ``egolab eval`` does.

    ``config``: any of the keys of the output's ``config`` (delta, beta, gate, dmin, iou_thr,
    iou_thr_by_class, ego_scale, iou_region, collision_truth, interp, buckets), metrics.md's
    defaults for the rest. ``metrics``: ``"egocentric"`` (always computed), ``"waymo"``,
    ``"nuscenes"``, ``"all"``, or a list. ``pairs``: list each known pair in the output.
    ``ego_size``: (length, width) of the ego, metres, for batches that do not give ``ego_sizes``.
    """
    def __init__(
        self,
        config: Mapping[str, Any] | None = None,
        *,
        metrics: Metrics = None,
        pairs: bool = True,
        ego_size: tuple[float, float] | None = None,
    ) -> None: ...
    def update(
        self,
        frame_ids: Sequence[str],
        ego_poses: Array,
        gt_boxes: Sequence[Array],
        gt_ids: Sequence[Sequence[str] | None] | None = None,
        gt_classes: Sequence[Sequence[str] | None] | None = None,
        det_boxes: Sequence[Array | None] | None = None,
        det_scores: Sequence[Array] | None = None,
        det_classes: Sequence[Sequence[str] | None] | None = None,
        *,
        times: Array | None = None,
        ego_sizes: Array | tuple[float, float] | None = None,
        gt_poses: Sequence[Array | None] | None = None,
        gt_polygons: Sequence[Sequence[Array | None] | None] | None = None,
        det_polygons: Sequence[Sequence[Array | None] | None] | None = None,
        det_objects: Sequence[Array | None] | None = None,
        gt_levels: Sequence[Array] | None = None,
    ) -> None:
        """Adds a batch of frames; the arguments are those of ``frames_from_arrays``."""
    def update_frames(self, frames: Frames) -> None:
        """Adds frames read by ``egolab.io`` or ``egolab.load_frames``."""
    def merge(self, other: Evaluator) -> None:
        """Appends ``other``'s frames after this one's: the result equals one Evaluator that
        saw this one's frames and then ``other``'s, bit for bit. Settings must be equal."""
    def compute(self) -> dict[str, Any]:
        """The metrics of every frame so far: the egolab.metrics/1 document as a dict."""
    def reset(self) -> None:
        """Forgets every frame; the settings stay."""
    def __getstate__(self) -> bytes:
        """Pickled exactly: evaluators sent between processes merge as in one."""
    def __setstate__(self, state: bytes) -> None: ...
    def __len__(self) -> int:
        """Frames added."""

def frames_from_arrays(
    frame_ids: Sequence[str],
    ego_poses: Array,
    gt_boxes: Sequence[Array],
    gt_ids: Sequence[Sequence[str] | None] | None = None,
    gt_classes: Sequence[Sequence[str] | None] | None = None,
    det_boxes: Sequence[Array | None] | None = None,
    det_scores: Sequence[Array] | None = None,
    det_classes: Sequence[Sequence[str] | None] | None = None,
    *,
    times: Array | None = None,
    ego_sizes: Array | tuple[float, float] | None = None,
    gt_poses: Sequence[Array | None] | None = None,
    gt_polygons: Sequence[Sequence[Array | None] | None] | None = None,
    det_polygons: Sequence[Sequence[Array | None] | None] | None = None,
    det_objects: Sequence[Array | None] | None = None,
    gt_levels: Sequence[Array] | None = None,
) -> Frames:
    """Frames from arrays, B frames a batch; each per-frame argument has one item per frame.

    - ``ego_poses``: ``[B, 3]`` (x, y, heading) at t = 0, or ``[B, T, 3]`` at ``times`` (``[T]``
      seconds, strictly increasing from 0) for SDE@t and collisions ahead.
    - ``ego_sizes``: (length, width) for all frames or ``[B, 2]``.
    - ``gt_boxes[b]``: ``[N, 5]`` x, y, length, width, heading; ``gt_ids[b]`` N unique strings
      (default "0", "1", ...); ``gt_classes[b]`` N strings or None.
    - ``gt_poses[b]``: ``[N, T, 3]`` object poses at ``times``; rows of NaN once a track ends.
    - ``gt_polygons[b]`` / ``det_polygons[b]``: per row None or a ``[K, 2]`` simple polygon (the
      true shape; a detection's reported contour).
    - ``det_boxes[b]``: ``[M, 5]`` or None (polygons only); ``det_scores[b]``: ``[M]`` in [0, 1];
      ``det_objects[b]``: ``[M]`` ground-truth index or -1 (never used for matching).
    - ``gt_levels[b]``: ``[N]`` Waymo difficulty levels (1 or 2), for ``metrics="waymo"``.

    Any dtype is converted to float64 once; float64 arrays are read in place. A bad value is a
    ValueError naming the argument, frame, row and field.
    """

def evaluate(
    source: PathLike | bytes | Frames,
    config: Mapping[str, Any] | None = None,
    *,
    metrics: Metrics = None,
    pairs: bool = True,
) -> dict[str, Any]:
    """Scores a frames file, document (bytes) or Frames: what ``egolab eval --json`` writes."""

def load_frames(source: PathLike | bytes) -> Frames:
    """Reads an egolab.frames/1 file or document; a bad one raises InputError, located."""

def iou(a: Array | Sequence[Array], b: Array | Sequence[Array]) -> np.ndarray:
    """IoU of each row's two shapes (``[N, 5]`` boxes or N ``[K, 2]`` polygons); NaN where the
    union has no area."""

def sde(
    gt: Array | Sequence[Array],
    det: Array | Sequence[Array],
    ego_pose: Array | tuple[float, float, float] | None = None,
) -> np.ndarray:
    """``[N, 3]``: SDE, SDE_lat, SDE_lon of each row's detection against its ground truth, seen
    from the ego pose (one for all rows, ``[N, 3]``, or the origin)."""

def collides(ego_boxes: Array, shapes: Array | Sequence[Array]) -> np.ndarray:
    """Whether each row's shape meets its ego box (closed sets; the boxes as given)."""

def load_waymo(
    gt: PathLike,
    pred: Sequence[PathLike],
    *,
    poses: PathLike | None = None,
    difficulty: str = "LEVEL_2",
    dt: float | None = None,
    horizon: float | None = None,
    ego_length: float | None = None,
    ego_width: float | None = None,
    ego_ahead: float | None = None,
) -> Frames: ...
def load_nuscenes(
    dataroot: PathLike,
    results: PathLike,
    *,
    version: str = "v1.0-trainval",
    split: str = "results",
    filters: str | None = None,
    dt: float | None = None,
    horizon: float | None = None,
    ego_length: float | None = None,
    ego_width: float | None = None,
    ego_ahead: float | None = None,
) -> Frames: ...
def load_av2(
    annotations: PathLike,
    detections: PathLike,
    *,
    dt: float | None = None,
    horizon: float | None = None,
    ego_length: float | None = None,
    ego_width: float | None = None,
    ego_ahead: float | None = None,
) -> Frames: ...
def load_kitti(
    labels: PathLike,
    results: PathLike,
    *,
    ego_length: float | None = None,
    ego_width: float | None = None,
    ego_ahead: float | None = None,
) -> Frames: ...
def run_scenario(path: PathLike, *, episodes: int | None = None, seed: int | None = None) -> dict[str, Any]:
    """Simulates a scenario file (TOML): name, seed, episodes, frames (Frames), metrics
    (egolab.metrics/1 dict), collisions."""

def study(
    scenarios: Sequence[PathLike],
    *,
    episodes: int | None = None,
    seed: int | None = None,
    presets: Sequence[str] | None = None,
    shapes: Sequence[str] | None = None,
    closed_loop: bool = False,
) -> dict[str, Any]:
    """The collision correlation study: ``results`` (results.json as a dict) and ``files``
    (every report file by name, bytes)."""

def study_shard(
    scenarios: Sequence[PathLike],
    shard: tuple[int, int],
    *,
    episodes: int | None = None,
    seed: int | None = None,
    presets: Sequence[str] | None = None,
    shapes: Sequence[str] | None = None,
    closed_loop: bool = False,
) -> bytes:
    """Shard ``(K, N)`` of the study: the partial ``egolab study --shard K/N`` writes."""

def merge_study(partials: Sequence[bytes]) -> dict[str, Any]:
    """Partials of one study in any order: what ``study`` returns. A missing, duplicated or
    foreign shard raises InputError naming it."""
