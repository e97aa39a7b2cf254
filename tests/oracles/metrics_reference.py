"""An independent implementation of shared/spec/metrics.md, written from the spec alone, for
tests/metrics_oracle.rs: reads an egolab.frames/1 file, writes egolab.metrics/1.

It is deliberately naive (every vertex scanned, every shape moved point by point, shapely for
areas and intersection tests), so that it shares no code or shortcut with the Rust crates.
Usage: python metrics_reference.py FRAMES.json [SETTINGS_JSON] > METRICS.json, where the
optional settings are {"delta", "beta", "gate", "dmin", "iou_thr", "ego_scale", "iou_region",
"collision_truth", "interp"} (any subset; the defaults are metrics.md's).
"""
import json
import math
import sys

from shapely.geometry import MultiPoint, Point, Polygon

SETTINGS = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
DELTA = SETTINGS.get("delta", 0.2)
BETA = SETTINGS.get("beta", 3.0)
GATE = SETTINGS.get("gate", 3.0)
DMIN = SETTINGS.get("dmin", 1.0)
IOU_THR = SETTINGS.get("iou_thr", 0.7)
EGO_SCALE = SETTINGS.get("ego_scale", 0.8)
IOU_REGION = SETTINGS.get("iou_region", "boundary")
COLLISION_TRUTH = SETTINGS.get("collision_truth", "boundary")
INTERP = SETTINGS.get("interp", "all-point")
BUCKETS = [(0.0, 5.0), (5.0, 10.0), (10.0, 20.0), (20.0, 40.0)]


def corners(b, scale=0.0):
    c, s = math.cos(b["theta"]), math.sin(b["theta"])
    u, v = (c, s), (-s, c)
    hl = 0.5 * b["length"] * (1 + scale)
    hw = 0.5 * b["width"] * (1 + scale)
    return [(b["x"] + sx * hl * u[0] + sy * hw * v[0], b["y"] + sx * hl * u[1] + sy * hw * v[1])
            for sx, sy in [(1, 1), (-1, 1), (-1, -1), (1, -1)]]


def shape_points(obj):
    """Rule 1: the boundary (polygon vertices or points), else the box corners."""
    b = obj.get("boundary")
    if b is not None:
        return [tuple(p) for p in (b.get("polygon") or b.get("points"))], "points" not in b
    return corners(obj["box"]), True


def region(obj, is_gt):
    """Rule 2: polygon else box; a detection with only points has none. Rule 16: with
    iou_region = box, boxes wherever there is one."""
    if IOU_REGION == "box" and "box" in obj:
        return MultiPoint(corners(obj["box"])).convex_hull
    b = obj.get("boundary")
    if b is not None and "polygon" in b:
        return Polygon(b["polygon"])
    if "box" in obj:
        return MultiPoint(corners(obj["box"])).convex_hull
    return None


def iou(a, b):
    if a is None or b is None:
        return None
    inter = a.intersection(b).area
    union = a.area + b.area - inter
    return inter / union if union > 0 else None


def motion(p0, pt):
    """R_t; None for the identity (rule 3)."""
    if p0 is pt:
        return None
    d = pt["theta"] - p0["theta"]
    c, s = math.cos(d), math.sin(d)

    def move(p):
        qx, qy = p[0] - p0["x"], p[1] - p0["y"]
        return (c * qx - s * qy + pt["x"], s * qx + c * qy + pt["y"])
    return move


def apply(m, pts):
    return pts if m is None else [m(p) for p in pts]


def sd(pts, e):
    u = (math.cos(e["theta"]), math.sin(e["theta"]))
    v = (-u[1], u[0])
    out = []
    for d in (v, u):  # lat, lon
        vals = [(p[0] - e["x"]) * d[0] + (p[1] - e["y"]) * d[1] for p in pts]
        lo, hi = min(vals), max(vals)
        out.append(0.0 if lo <= 0 <= hi else min(abs(lo), abs(hi)))
    return out


def sde(gt_pts, pred_pts, e):
    g, p = sd(gt_pts, e), sd(pred_pts, e)
    lat, lon = g[0] - p[0], g[1] - p[1]
    return lat, lon, max(abs(lat), abs(lon))


def collides(pts, solid, ego_box):
    box = MultiPoint(ego_box).convex_hull
    if solid:
        shape = Polygon(pts) if len(set(pts)) >= 3 and Polygon(pts).area > 0 else MultiPoint(pts).convex_hull
        return shape.intersects(box)
    return any(box.intersects(Point(p)) for p in pts)


def center_gt(g):
    return (g["box"]["x"], g["box"]["y"])


def center_det(d):
    if "box" in d:
        return (d["box"]["x"], d["box"]["y"])
    b = d["boundary"]
    if "polygon" in b:
        c = Polygon(b["polygon"]).centroid
        return (c.x, c.y)
    pts = b["points"]
    return (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))


def dist(a, b):
    dx, dy = a[0] - b[0], a[1] - b[1]
    return math.sqrt(dx * dx + dy * dy)


def weight(c, e, beta):
    u = (math.cos(e["theta"]), math.sin(e["theta"]))
    v = (-u[1], u[0])
    lon = (c[0] - e["x"]) * u[0] + (c[1] - e["y"]) * u[1]
    lat = (c[0] - e["x"]) * v[0] + (c[1] - e["y"]) * v[1]
    return 1.0 / max(abs(lon) + abs(lat), DMIN) ** beta


def ap_of(entries, gt_weights, beta):
    """entries: (score, frame_index, det_index, tp, weight_beta); gt_weights: weights at beta."""
    if not gt_weights:
        return None
    entries = sorted(entries, key=lambda x: (-x[0], x[1], x[2]))
    idg = sum(gt_weights)
    tp = fp = 0.0
    curve = []
    for e in entries:
        if e[3]:
            tp += e[4]
        else:
            fp += e[4]
        curve.append((tp / idg, tp / (tp + fp)))
    best = 0.0
    env = []
    for r, p in reversed(curve):
        best = max(best, p)
        env.append((r, best))
    env.reverse()
    if INTERP == "101":
        total = 0.0
        for i in range(101):
            r = i / 100
            total += max([p for rr, p in curve if rr >= r], default=0.0)
        return total / 101
    area, prev = 0.0, 0.0
    for r, p in env:
        area += (r - prev) * p
        prev = r
    return area


class Acc:
    def __init__(self):
        self.entries0, self.entriesb, self.g0, self.gb = [], [], [], []

    def result(self):
        return ap_of(self.entries0, self.g0, 0), ap_of(self.entriesb, self.gb, BETA)


def match(dets, gts, key, passes, gate_center_det, gate_center_gt):
    """dets in score order; returns [(det, gt or None)]."""
    taken = set()
    out = []
    for d in dets:
        best = None
        for g in gts:
            if g in taken or not dist(gate_center_det(d), gate_center_gt(g)) <= GATE:
                continue
            k = key(d, g)
            if best is None or k < best[1]:
                best = (g, k)
        if best is not None and passes(d, best[0], best[1]):
            taken.add(best[0])
            out.append((d, best[0]))
        else:
            out.append((d, None))
    return out


def main():
    data = json.load(open(sys.argv[1]))
    frames = data["frames"]
    times = sorted({p["t"] for f in frames for p in f["ego"]["poses"]})
    sde_acc = {t: Acc() for t in times}
    iou_acc, buckets = Acc(), [(Acc(), Acc()) for _ in BUCKETS]
    classes, has_class = {}, False
    col = {t: {"tp": 0, "fp": 0, "fn": 0, "cases": []} for t in times}
    pairs_out = []
    for fi, f in enumerate(frames):
        gts = f.get("ground_truth", [])
        dets = f.get("detections", [])
        ego = f["ego"]
        order = sorted(range(len(dets)), key=lambda i: (-dets[i]["score"], i))
        gt_pts = [shape_points(g) for g in gts]
        det_pts = [shape_points(d) for d in dets]
        gt_reg = [region(g, True) for g in gts]
        det_reg = [region(d, False) for d in dets]
        ious = {}

        def iou_of(d, g):
            if (d, g) not in ious:
                ious[(d, g)] = iou(det_reg[d], gt_reg[g])
            return ious[(d, g)]

        def alive(g, k):
            ps = gts[g].get("poses")
            return k == 0 if not ps else k < len(ps)

        def mot(g, k):
            ps = gts[g].get("poses")
            return None if (not ps or k == 0) else motion(ps[0], ps[k])

        anchor = {}
        for d in range(len(dets)):
            best = None
            for g in range(len(gts)):
                dd = dist(center_det(dets[d]), center_gt(gts[g]))
                if dd <= GATE and (best is None or dd < best[1]):
                    best = (g, dd)
            anchor[d] = best[0] if best else None
        for k, e in enumerate(ego["poses"]):
            t = e["t"]
            ego_box = corners({"x": e["x"], "y": e["y"], "theta": e["theta"], "length": ego["length"], "width": ego["width"]}, EGO_SCALE)
            live = [g for g in range(len(gts)) if alive(g, k)]
            gmot = {g: mot(g, k) for g in live}
            gcen = {g: apply(gmot[g], [center_gt(gts[g])])[0] for g in live}

            def dmot(d):
                a = anchor[d]
                return gmot[a] if a is not None and a in gmot else None
            dcen = {d: apply(dmot(d), [center_det(dets[d])])[0] for d in range(len(dets))}

            def key_sde(d, g):
                return sde(apply(gmot[g], gt_pts[g][0]), apply(dmot(d), det_pts[d][0]), e)[2]
            def record(a, res, live_g):
                for g in live_g:
                    a.g0.append(1.0)
                    a.gb.append(weight(gcen[g], e, BETA))
                for d, g in res:
                    w = weight(gcen[g], e, BETA) if g is not None else weight(dcen[d], e, BETA)
                    a.entries0.append((dets[d]["score"], fi, d, g is not None, 1.0))
                    a.entriesb.append((dets[d]["score"], fi, d, g is not None, w))

            record(sde_acc[t], match(order, live, key_sde, lambda d, g, s: s < DELTA, lambda d: dcen[d], lambda g: gcen[g]), live)
            if k == 0:
                def both(a_sde, a_iou, ds, gs):
                    record(a_sde, match(ds, gs, key_sde, lambda d, g, s: s < DELTA, lambda d: dcen[d], lambda g: gcen[g]), gs)
                    record(a_iou, match(ds, gs, lambda d, g: dist(dcen[d], gcen[g]),
                                        lambda d, g, _: (iou_of(d, g) is not None and iou_of(d, g) >= IOU_THR),
                                        lambda d: dcen[d], lambda g: gcen[g]), gs)
                record(iou_acc, match(order, live, lambda d, g: dist(dcen[d], gcen[g]),
                                      lambda d, g, _: (iou_of(d, g) is not None and iou_of(d, g) >= IOU_THR),
                                      lambda d: dcen[d], lambda g: gcen[g]), live)
                ep = (e["x"], e["y"])
                for (lo, hi), (a_s, a_i) in zip(BUCKETS, buckets):
                    gs = [g for g in live if lo <= dist(center_gt(gts[g]), ep) < hi]
                    ds = [d for d in order if lo <= dist(center_det(dets[d]), ep) < hi]
                    both(a_s, a_i, ds, gs)
                names = {gts[g].get("class", "(none)") for g in live} | {dets[d].get("class", "(none)") for d in order}
                has_class |= any("class" in gts[g] for g in live) or any("class" in dets[d] for d in order)
                for name in sorted(names):
                    gs = [g for g in live if gts[g].get("class", "(none)") == name]
                    ds = [d for d in order if dets[d].get("class", "(none)") == name]
                    a = classes.setdefault(name, (Acc(), Acc()))
                    both(a[0], a[1], ds, gs)
        # pairs and collisions
        for d, det in enumerate(dets):
            if "object_id" not in det:
                continue
            g = [i for i, x in enumerate(gts) if x["id"] == det["object_id"]][0]
            v = iou_of(d, g)
            by_t = []
            for k, e in enumerate(ego["poses"]):
                if not alive(g, k):
                    continue
                m = mot(g, k)
                gp, pp = apply(m, gt_pts[g][0]), apply(m, det_pts[d][0])
                lat, lon, s = sde(gp, pp, e)
                ego_box = corners({"x": e["x"], "y": e["y"], "theta": e["theta"], "length": ego["length"], "width": ego["width"]}, EGO_SCALE)
                if COLLISION_TRUTH == "box":
                    # Rule 17: the ground truth's box corners, moved like its shape.
                    gc = collides(apply(m, corners(gts[g]["box"])), True, ego_box)
                else:
                    gc = collides(gp, gt_pts[g][1], ego_box)
                pc = collides(pp, det_pts[d][1], ego_box)
                by_t.append({"t": e["t"], "sde": s, "sde_lat": lat, "sde_lon": lon, "gt_collision": gc, "pred_collision": pc})
                c = col[e["t"]]
                kind = "tp" if gc and pc else "fp" if pc else "fn" if gc else None
                if kind:
                    c[kind] += 1
                    c["cases"].append((kind == "tp", v, s))
            pairs_out.append({"frame": f["id"], "gt": gts[g]["id"], "detection": d, "iou": v, "by_t": by_t})

    def mean(xs):
        return sum(xs) / len(xs) if xs else None

    def median(xs):
        if not xs:
            return None
        xs = sorted(xs)
        n = len(xs)
        return xs[n // 2] if n % 2 else (xs[n // 2 - 1] + xs[n // 2]) / 2

    def stats(cases):
        ious = [c[1] for c in cases if c[1] is not None]
        sdes = [c[2] for c in cases]
        return {"iou_mean": mean(ious), "iou_median": median(ious), "sde_mean": mean(sdes), "sde_median": median(sdes)}

    zero = sde_acc[0.0].result() if 0.0 in sde_acc else (None, None)
    iou_r = iou_acc.result()
    pooled = [c for t in times for c in col[t]["cases"]]
    out = {
        "format": "egolab.metrics/1",
        "config": dict({"delta": DELTA, "beta": BETA, "gate": GATE, "dmin": DMIN, "iou_thr": IOU_THR, "ego_scale": EGO_SCALE},
                       **({"iou_region": "box"} if IOU_REGION == "box" else {}),
                       **({"collision_truth": "box"} if COLLISION_TRUTH == "box" else {}), **({"interp": "101"} if INTERP == "101" else {})),
        "pairs": pairs_out,
        "ap": {
            "sde_ap": zero[0], "sde_apd": zero[1], "iou_ap": iou_r[0], "iou_apd": iou_r[1],
            "by_t": [{"t": t, "sde_ap": sde_acc[t].result()[0], "sde_apd": sde_acc[t].result()[1]} for t in times],
            "buckets": [{"min": lo, "max": hi, "sde_ap": a.result()[0], "iou_ap": b.result()[0]} for (lo, hi), (a, b) in zip(BUCKETS, buckets)],
        },
        "collision": {
            "by_t": [{"t": t, "tp": col[t]["tp"], "fp": col[t]["fp"], "fn": col[t]["fn"],
                      "cda": (col[t]["tp"] / (col[t]["tp"] + col[t]["fp"] + col[t]["fn"])) if col[t]["cases"] else None,
                      "miou": mean([c[1] for c in col[t]["cases"] if c[1] is not None]),
                      "msde": mean([c[2] for c in col[t]["cases"]])} for t in times],
            "table1": {"tp": stats([c for c in pooled if c[0]]), "fpfn": stats([c for c in pooled if not c[0]])},
        },
    }
    if has_class:
        out["by_class"] = {name: {"sde_ap": a.result()[0], "sde_apd": a.result()[1], "iou_ap": b.result()[0], "iou_apd": b.result()[1]}
                           for name, (a, b) in sorted(classes.items())}
    json.dump(out, sys.stdout)


main()
