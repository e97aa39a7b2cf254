"""IoU of polygon pairs by shapely (GEOS): the reference for tests/iou_oracle.rs.

Reads JSON [{"a": [[x, y], ...], "b": [[x, y], ...]}, ...] on stdin and writes one JSON list
of {"inter": area, "iou": value or null} on stdout. IoU is area(A n B) / (area(A) + area(B) -
area(A n B)), metrics.md exact rule 2.
"""
import json
import sys

import shapely
from shapely.geometry import Polygon

cases = json.load(sys.stdin)
out = []
for case in cases:
    a, b = Polygon(case["a"]), Polygon(case["b"])
    assert a.is_valid and b.is_valid, shapely.is_valid_reason([a, b])
    inter = a.intersection(b).area
    union = a.area + b.area - inter
    out.append({"inter": inter, "iou": inter / union if union > 0 else None})
json.dump({"shapely": shapely.__version__, "geos": shapely.geos_version_string, "results": out}, sys.stdout)
