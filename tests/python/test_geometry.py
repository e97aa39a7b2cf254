"""Geometry on arrays: IoU against shapely on seeded polygons, SDE and collisions by hand."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import egolab


def star(rng: np.random.Generator, centre, n: int) -> np.ndarray:
    """A random polygon star-shaped about `centre` (so simple): every angular gap below pi."""
    angles = (np.arange(n) + rng.uniform(0, 0.8, n)) * 2 * np.pi / n
    radii = rng.uniform(0.5, 3.0, n)
    return np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])


def test_iou_equals_shapely_on_seeded_polygons():
    rng = np.random.default_rng(20261222)
    a, b = [], []
    for _ in range(300):
        c = rng.uniform(-2, 2, 2)
        a.append(star(rng, (0.0, 0.0), int(rng.integers(3, 40))))
        b.append(star(rng, c, int(rng.integers(3, 40))))
    ours = egolab.iou(a, b)
    for p, q, got in zip(a, b, ours):
        p, q = shapely.Polygon(p), shapely.Polygon(q)
        want = p.intersection(q).area / p.union(q).area
        assert got == pytest.approx(want, abs=1e-9)
    assert (ours > 0).sum() > 100, "most pairs overlap"


def test_iou_of_boxes_equals_shapely():
    rng = np.random.default_rng(7)
    n = 500
    a = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(1, 5, (n, 2)), rng.uniform(-3, 3, n)])
    b = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(1, 5, (n, 2)), rng.uniform(-3, 3, n)])

    def polygon(x, y, l, w, h):
        c, s = np.cos(h), np.sin(h)
        corners = [(l / 2, w / 2), (-l / 2, w / 2), (-l / 2, -w / 2), (l / 2, -w / 2)]
        return shapely.Polygon([(x + c * u - s * v, y + s * u + c * v) for u, v in corners])

    ours = egolab.iou(a, b)
    for p, q, got in zip(a, b, ours):
        p, q = polygon(*p), polygon(*q)
        assert got == pytest.approx(p.intersection(q).area / p.union(q).area, abs=1e-9)


def test_iou_of_nothing_is_nan():
    assert np.isnan(egolab.iou(np.zeros((1, 5)), np.zeros((1, 5)))[0])


def test_sde_by_hand():
    # The truth 4 x 2 at x = 10; the detection at x = 10.5 and y = 1.5 (4 x 2): along the
    # heading the truth's nearest point is 8 m away, the detection's 8.5 m (SDE_lon = -0.5);
    # laterally the truth spans y = 0 (0), the detection's nearest edge is y = 0.5 (SDE_lat =
    # -0.5). Seen from an ego at (0, 0) heading +x.
    gt = np.array([[10.0, 0, 4, 2, 0]])
    det = np.array([[10.5, 1.5, 4, 2, 0]])
    out = egolab.sde(gt, det)
    assert out.shape == (1, 3)
    assert out[0] == pytest.approx([0.5, -0.5, -0.5], abs=1e-12)
    # From an ego at (10, -10) facing +y, lon runs along y: the truth's nearest point is 9 m
    # away, the detection's 10.5 m (SDE_lon = -1.5); both span x = 10 (SDE_lat = 0).
    out = egolab.sde(gt, det, (10.0, -10.0, np.pi / 2))
    assert out[0] == pytest.approx([1.5, 0.0, -1.5], abs=1e-9)


def test_collides_closed_sets():
    ego = np.array([[0.0, 0, 4, 2, 0]] * 3)
    others = np.array([[4.0, 0, 4, 2, 0], [4.01, 0, 4, 2, 0], [0.0, 0, 1, 1, 0]])
    # Touching at x = 2 collides; 1 cm apart does not; inside collides.
    assert egolab.collides(ego, others).tolist() == [True, False, True]
