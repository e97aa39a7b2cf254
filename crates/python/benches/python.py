"""The Python module against a numpy + shapely implementation and against the CLI.

    python crates/python/benches/python.py [--episodes N]

Needs the package installed optimised (`pip install .`), numpy and shapely, and the release
binary (`cargo build --release`). It simulates a frames file with `egolab run` (dense-urban,
N episodes), then times, each the median of several runs in this one process:

1. geometry: IoU of 100,000 box pairs, `egolab.iou` against shapely 2's vectorised
   `intersection`/`union` areas on the same boxes (corners computed with numpy);
2. the whole evaluation of the file: `egolab.Evaluator.update` on its arrays (converted from
   the JSON beforehand, outside the timing) and `compute`; `egolab.evaluate(path)`;
   `egolab eval PATH --json` (the CLI, same file); and the project's independent Python
   reference (tests/oracles/metrics_reference.py, shapely per shape) once, on a slice of the
   frames as well as they can be timed.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

import egolab

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from frames_arrays import frames_as_arrays  # noqa: E402  (the tests' own converter)

CLI = ROOT / "target" / "release" / "egolab"


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def box_polygons(boxes: np.ndarray) -> np.ndarray:
    """shapely polygons of [N, 5] boxes, the corners computed with numpy."""
    x, y, l, w, h = boxes.T
    c, s = np.cos(h), np.sin(h)
    corners = []
    for su, sv in [(1, 1), (-1, 1), (-1, -1), (1, -1)]:
        u, v = su * l / 2, sv * w / 2
        corners.append(np.column_stack([x + c * u - s * v, y + s * u + c * v]))
    return shapely.polygons(np.stack(corners, axis=1))


def geometry(n: int = 100_000) -> dict:
    rng = np.random.default_rng(1)
    a = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(1, 5, (n, 2)), rng.uniform(-3, 3, n)])
    b = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(1, 5, (n, 2)), rng.uniform(-3, 3, n)])

    def with_shapely():
        pa, pb = box_polygons(a), box_polygons(b)
        return shapely.area(shapely.intersection(pa, pb)) / shapely.area(shapely.union(pa, pb))

    ours = egolab.iou(a, b)
    assert np.allclose(ours, with_shapely(), atol=1e-9)
    t_ours = median_time(lambda: egolab.iou(a, b), 5)
    t_shapely = median_time(with_shapely, 3)
    return {"pairs": n, "egolab_s": t_ours, "shapely_s": t_shapely}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--reference-frames", type=int, default=40)
    args = parser.parse_args()
    out = {"geometry": geometry()}
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        subprocess.run([CLI, "run", "scenarios/dense-urban.toml", "--episodes", str(args.episodes),
                        "--out", run], cwd=ROOT, check=True, capture_output=True)
        path = run / "frames.json"
        document = json.loads(path.read_text())
        arrays = frames_as_arrays(document)
        n_frames = len(document["frames"])

        def update_compute():
            ev = egolab.Evaluator()
            ev.update(**arrays)
            return ev.compute()

        def update_only(pairs=True):
            ev = egolab.Evaluator(pairs=pairs)
            ev.update(**arrays)
            return ev

        filled = update_only()

        cli = lambda: subprocess.run([CLI, "eval", path, "--json"], check=True, capture_output=True).stdout
        assert update_compute() == json.loads(cli()), "the module and the CLI agree"
        out["file"] = {
            "frames": n_frames,
            "bytes": path.stat().st_size,
            "pairs": len(update_compute()["pairs"]),
            "update_compute_s": median_time(update_compute, 5),
            "update_s": median_time(update_only, 5),
            "compute_s": median_time(filled.compute, 5),
            "update_compute_without_pairs_s": median_time(lambda: update_only(False).compute(), 5),
            "evaluate_path_s": median_time(lambda: egolab.evaluate(path), 5),
            "cli_s": median_time(cli, 5),
        }
        # The reference on the first frames (it scans every vertex in Python).
        part = Path(tmp) / "part.json"
        part.write_text(json.dumps({"format": document["format"], "frames": document["frames"][: args.reference_frames]}))
        sliced = frames_as_arrays(json.loads(part.read_text()))

        def module_part():
            ev = egolab.Evaluator()
            ev.update(**sliced)
            return ev.compute()

        reference = [sys.executable, ROOT / "tests" / "oracles" / "metrics_reference.py", part]
        out["reference"] = {
            "frames": args.reference_frames,
            "reference_s": median_time(lambda: subprocess.run(reference, check=True, capture_output=True), 1),
            "update_compute_s": median_time(module_part, 5),
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
