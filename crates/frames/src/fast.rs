//! The fast path for the common case: a valid frame parsed straight into typed values, with
//! no JSON tree, no separate check and no conversion pass (together they were two thirds of
//! the time of `egolab eval` on large files).
//!
//! On anything out of the ordinary (an unknown or repeated key, a wrong type, an escape in a
//! string, a value out of range, a rule of `Frame::new` broken) it gives up, and the general
//! path (tree, check against the declaration in `spec.rs`, conversion) parses the frame again
//! and reports its problems. So this path decides nothing about validity: it accepts a subset
//! of the valid frames and builds them exactly as the general path does (tested).

use crate::json::scan_number;
use egolab_geom::{Box2, PointSet, Polygon, Pose2, Vec2};
use egolab_metrics::{Boundary, Detection, DetectionShape, Ego, Frame, GroundTruth, TimedPose};

/// Parses one frame's bytes, or `None` when the general path must look at them.
pub(crate) fn parse_frame(bytes: &[u8]) -> Option<Frame> {
    let text = std::str::from_utf8(bytes).ok()?;
    let mut c = Cursor { text, bytes, pos: 0 };
    let frame = frame(&mut c)?;
    c.ws();
    (c.pos == bytes.len()).then_some(frame)
}

struct Cursor<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes.get(self.pos) {
            self.pos += 1;
        }
    }

    fn eat(&mut self, byte: u8) -> Option<()> {
        self.ws();
        (self.bytes.get(self.pos) == Some(&byte)).then(|| self.pos += 1)
    }

    /// A string without escapes or control characters (anything else: the general path).
    fn plain_str(&mut self) -> Option<&'a str> {
        self.eat(b'"')?;
        let start = self.pos;
        loop {
            match *self.bytes.get(self.pos)? {
                b'"' => break,
                b'\\' => return None,
                b if b < 0x20 => return None,
                _ => self.pos += 1,
            }
        }
        self.pos += 1;
        Some(&self.text[start..self.pos - 1])
    }

    fn number(&mut self) -> Option<f64> {
        self.ws();
        let (value, end) = scan_number(self.text, self.pos).ok()?;
        self.pos = end;
        egolab_geom::in_range(value).then_some(value)
    }

    fn non_negative(&mut self) -> Option<f64> {
        self.number().filter(|x| *x >= 0.0)
    }

    /// Calls `field` with each key of an object; `field` reads the value.
    fn object(&mut self, mut field: impl FnMut(&mut Self, &'a str) -> Option<()>) -> Option<()> {
        self.eat(b'{')?;
        self.ws();
        if self.bytes.get(self.pos) == Some(&b'}') {
            self.pos += 1;
            return Some(());
        }
        loop {
            let key = self.plain_str()?;
            self.eat(b':')?;
            field(self, key)?;
            self.ws();
            match self.bytes.get(self.pos)? {
                b',' => self.pos += 1,
                b'}' => {
                    self.pos += 1;
                    return Some(());
                }
                _ => return None,
            }
        }
    }

    /// Calls `item` for each element of an array.
    fn array(&mut self, mut item: impl FnMut(&mut Self) -> Option<()>) -> Option<()> {
        self.eat(b'[')?;
        self.ws();
        if self.bytes.get(self.pos) == Some(&b']') {
            self.pos += 1;
            return Some(());
        }
        loop {
            item(self)?;
            self.ws();
            match self.bytes.get(self.pos)? {
                b',' => self.pos += 1,
                b']' => {
                    self.pos += 1;
                    return Some(());
                }
                _ => return None,
            }
        }
    }

    fn point(&mut self) -> Option<Vec2> {
        self.eat(b'[')?;
        let x = self.number()?;
        self.eat(b',')?;
        let y = self.number()?;
        self.eat(b']')?;
        Some(Vec2::new(x, y))
    }

    fn points(&mut self) -> Option<Vec<Vec2>> {
        let mut points = Vec::new();
        self.array(|c| {
            points.push(c.point()?);
            Some(())
        })?;
        Some(points)
    }
}

/// Calls `field` with the index in `keys` of each key of an object, which `field` reads the
/// value of; an unknown or repeated key gives up. Returns which keys were seen, as bits.
fn fields<'a>(
    c: &mut Cursor<'a>,
    keys: &[&str],
    mut field: impl FnMut(&mut Cursor<'a>, usize) -> Option<()>,
) -> Option<u32> {
    let mut seen = 0u32;
    c.object(|c, key| {
        let slot = keys.iter().position(|k| *k == key)?;
        if seen & (1 << slot) != 0 {
            return None;
        }
        seen |= 1 << slot;
        field(c, slot)
    })?;
    Some(seen)
}

/// An object of exactly the numeric fields `keys` (each once, any order); the `bool` says
/// whether the field must be >= 0. The values come back in the order of `keys`.
fn numbers<const N: usize>(c: &mut Cursor<'_>, keys: [(&str, bool); N]) -> Option<[f64; N]> {
    let names = keys.map(|(k, _)| k);
    let mut values = [0.0; N];
    let seen = fields(c, &names, |c, slot| {
        values[slot] = if keys[slot].1 { c.non_negative()? } else { c.number()? };
        Some(())
    })?;
    (seen == (1 << N) - 1).then_some(values)
}

fn pose(c: &mut Cursor<'_>) -> Option<TimedPose> {
    let [t, x, y, theta] = numbers(c, [("t", true), ("x", false), ("y", false), ("theta", false)])?;
    Some(TimedPose { t_s: t, pose: Pose2::new(x, y, theta) })
}

fn poses(c: &mut Cursor<'_>) -> Option<Vec<TimedPose>> {
    let mut poses = Vec::new();
    c.array(|c| {
        poses.push(pose(c)?);
        Some(())
    })?;
    // An empty list breaks the format (eval-format.md: the pose at t = 0 is required).
    (!poses.is_empty()).then_some(poses)
}

fn bbox(c: &mut Cursor<'_>) -> Option<Box2> {
    let keys = [("x", false), ("y", false), ("length", true), ("width", true), ("theta", false)];
    let [x, y, length, width, theta] = numbers(c, keys)?;
    Box2::new(Vec2::new(x, y), length, width, theta).ok()
}

fn boundary(c: &mut Cursor<'_>) -> Option<Boundary> {
    let mut found: Option<Boundary> = None;
    let seen = fields(c, &["polygon", "points"], |c, slot| {
        let points = c.points()?;
        found = Some(if slot == 0 {
            Boundary::Polygon(Polygon::new(&points).ok()?)
        } else {
            Boundary::Points(PointSet::new(points).ok()?)
        });
        Some(())
    })?;
    // Exactly one of the two.
    if seen.count_ones() == 1 { found } else { None }
}

fn ground_truth(c: &mut Cursor<'_>) -> Option<GroundTruth> {
    let (mut id, mut class, mut b, mut shape, mut gt_poses) = (None, None, None, None, Vec::new());
    fields(c, &["id", "box", "boundary", "poses", "class"], |c, slot| {
        match slot {
            0 => id = Some(c.plain_str()?.to_owned()),
            1 => b = Some(bbox(c)?),
            2 => shape = Some(boundary(c)?),
            3 => gt_poses = poses(c)?,
            _ => class = Some(c.plain_str()?.to_owned()),
        }
        Some(())
    })?;
    Some(GroundTruth { id: id?, class, bbox: b?, boundary: shape, poses: gt_poses })
}

/// A detection and the id of the ground truth it names, if any.
fn detection<'a>(c: &mut Cursor<'a>) -> Option<(Detection, Option<&'a str>)> {
    let (mut score, mut b, mut shape, mut object_id, mut class) = (None, None, None, None, None);
    fields(c, &["score", "box", "boundary", "object_id", "class"], |c, slot| {
        match slot {
            0 => score = Some(c.number().filter(|s| (0.0..=1.0).contains(s))?),
            1 => b = Some(bbox(c)?),
            2 => shape = Some(boundary(c)?),
            3 => object_id = Some(c.plain_str()?),
            _ => class = Some(c.plain_str()?.to_owned()),
        }
        Some(())
    })?;
    let shape = match (b, shape) {
        (Some(b), Some(p)) => DetectionShape::Both(b, p),
        (Some(b), None) => DetectionShape::Box(b),
        (None, Some(p)) => DetectionShape::Boundary(p),
        (None, None) => return None,
    };
    Some((Detection { score: score?, shape, object: None, class }, object_id))
}

fn ego(c: &mut Cursor<'_>) -> Option<Ego> {
    let (mut length, mut width, mut ego_poses) = (0.0, 0.0, Vec::new());
    let seen = fields(c, &["length", "width", "poses"], |c, slot| {
        match slot {
            0 => length = c.non_negative()?,
            1 => width = c.non_negative()?,
            _ => ego_poses = poses(c)?,
        }
        Some(())
    })?;
    (seen == 0b111).then_some(Ego { length_m: length, width_m: width, poses: ego_poses })
}

fn frame(c: &mut Cursor<'_>) -> Option<Frame> {
    let (mut id, mut the_ego, mut gts, mut dets) = (None, None, Vec::new(), Vec::new());
    fields(c, &["id", "ego", "ground_truth", "detections"], |c, slot| match slot {
        0 => {
            id = Some(c.plain_str()?.to_owned());
            Some(())
        }
        1 => {
            the_ego = Some(ego(c)?);
            Some(())
        }
        2 => c.array(|c| {
            gts.push(ground_truth(c)?);
            Some(())
        }),
        _ => c.array(|c| {
            dets.push(detection(c)?);
            Some(())
        }),
    })?;
    let detections = dets
        .into_iter()
        .map(|(mut det, object_id)| {
            if let Some(id) = object_id {
                det.object = Some(gts.iter().position(|g| g.id == id)?);
            }
            Some(det)
        })
        .collect::<Option<Vec<_>>>()?;
    Frame::new(id?, the_ego?, gts, detections).ok()
}
