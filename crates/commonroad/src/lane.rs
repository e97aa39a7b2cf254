//! Lanelets as egolab lanes: the centre line between the bounds, the width, the links, and the
//! projections a planned route is found with.

use crate::Lanelet;
use crate::values::{entries, table};
use egolab_geom::Vec2;
use toml::{Table, Value};

/// A lanelet as a lane: its centre line and mean width.
pub(crate) struct Lane {
    pub(crate) id: i64,
    pub(crate) centre: Vec<Vec2>,
    pub(crate) width: f64,
    pub(crate) successors: Vec<i64>,
    pub(crate) predecessors: Vec<i64>,
}

impl Lane {
    /// `None` when the centre line has fewer than two distinct points.
    pub(crate) fn of(l: &Lanelet) -> Option<Lane> {
        let n = l.left_bound.len().max(l.right_bound.len());
        if l.left_bound.is_empty() || l.right_bound.is_empty() {
            return None;
        }
        let (left, right) = if l.left_bound.len() == l.right_bound.len() {
            (l.left_bound.clone(), l.right_bound.clone())
        } else {
            (resample(&l.left_bound, n), resample(&l.right_bound, n))
        };
        let mut centre: Vec<Vec2> = Vec::with_capacity(n);
        for (a, b) in left.iter().zip(&right) {
            let mid = (*a + *b) * 0.5;
            if centre.last().is_none_or(|p| (*p - mid).length() > 1e-6) {
                centre.push(mid);
            }
        }
        let width =
            left.iter().zip(&right).map(|(a, b)| (*a - *b).length()).sum::<f64>() / n as f64;
        (centre.len() >= 2 && width > 0.0).then(|| Lane {
            id: l.id,
            centre,
            width,
            successors: l.successors.clone(),
            predecessors: l.predecessors.clone(),
        })
    }

    pub(crate) fn name(id: i64) -> Value {
        Value::String(format!("lanelet-{id}"))
    }

    pub(crate) fn toml(&self) -> Value {
        let (a, b) = (self.centre[0], self.centre[1]);
        let points: Vec<Value> = self.centre[1..]
            .iter()
            .map(|p| Value::Array(vec![Value::Float(p.x), Value::Float(p.y)]))
            .collect();
        table([
            ("id", Lane::name(self.id)),
            (
                "start",
                table([
                    ("x", Value::Float(a.x)),
                    ("y", Value::Float(a.y)),
                    ("heading", Value::Float((b.y - a.y).atan2(b.x - a.x))),
                ]),
            ),
            ("width", Value::Float(self.width)),
            ("segments", Value::Array(vec![table([("polyline", Value::Array(points))])])),
            ("successors", Value::Array(self.successors.iter().map(|&i| Lane::name(i)).collect())),
            (
                "predecessors",
                Value::Array(self.predecessors.iter().map(|&i| Lane::name(i)).collect()),
            ),
        ])
    }

    /// A straight lane `length` metres long on from this one's end, as wide (the run-off
    /// of a planned route: `lanelet-ID-beyond`).
    pub(crate) fn extension(&self, length: f64) -> (Value, Table) {
        let end = *self.centre.last().expect("a lane has points");
        let id = Value::String(format!("lanelet-{}-beyond", self.id));
        let lane = entries([
            ("id", id.clone()),
            (
                "start",
                table([
                    ("x", Value::Float(end.x)),
                    ("y", Value::Float(end.y)),
                    ("heading", Value::Float(self.heading_at_end())),
                ]),
            ),
            ("width", Value::Float(self.width)),
            ("segments", Value::Array(vec![table([("line", Value::Float(length.max(1.0)))])])),
            ("predecessors", Value::Array(vec![Lane::name(self.id)])),
        ]);
        (id, lane)
    }

    /// Arc length along the centre line to the point nearest `p`, and the distance to it.
    pub(crate) fn project(&self, p: Vec2) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        let mut s = 0.0;
        for w in self.centre.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b - a).length();
            let u = egolab_geom::nearest_on_segment(p, a, b);
            let d = (a + (b - a) * u - p).length();
            if d < best.1 {
                best = (s + u * len, d);
            }
            s += len;
        }
        best
    }

    pub(crate) fn heading_at_end(&self) -> f64 {
        let n = self.centre.len();
        let d = self.centre[n - 1] - self.centre[n - 2];
        d.y.atan2(d.x)
    }

    pub(crate) fn heading_at_start(&self) -> f64 {
        let d = self.centre[1] - self.centre[0];
        d.y.atan2(d.x)
    }
}

/// `n` points along `line` at equal arc-length fractions.
fn resample(line: &[Vec2], n: usize) -> Vec<Vec2> {
    let lengths: Vec<f64> = std::iter::once(0.0)
        .chain(line.windows(2).scan(0.0, |s, w| {
            *s += (w[1] - w[0]).length();
            Some(*s)
        }))
        .collect();
    let total = *lengths.last().expect("a bound has a point");
    (0..n)
        .map(|i| {
            let at = total * i as f64 / (n - 1).max(1) as f64;
            let k = lengths.partition_point(|&s| s < at).clamp(1, line.len().max(2) - 1);
            if line.len() == 1 {
                return line[0];
            }
            let (s0, s1) = (lengths[k - 1], lengths[k]);
            let w = if s1 > s0 { (at - s0) / (s1 - s0) } else { 0.0 };
            line[k - 1] + (line[k] - line[k - 1]) * w
        })
        .collect()
}
