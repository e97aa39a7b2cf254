//! What the network reads and what its losses compare against: a detection's crop of the
//! scan, canonicalised by its box, and the wedge terms of the target points.

use egolab_geom::{Box2, Pose2, Vec2, square_directions, square_wedge, wedge_coefficients};

/// How far beyond each side of the detection box points are cropped (supplement A.1: 30 cm
/// along the length and width).
pub const CROP_PADDING_M: f64 = 0.3;

/// The per-crop inputs besides the points: the box's half length and half width and the
/// direction to the sensor, in the box's frame and units.
pub const EXTRAS: usize = 4;

/// The frame a detection's shape is predicted in: the box's centre and heading, metres per
/// unit (half the longest side, so the radii are the paper's unitless numbers, the square
/// [-1, 1]^2 spanning the longest side), and the box's half sides in those units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxFrame {
    /// The box's centre and heading.
    pub pose: Pose2,
    /// Metres per unit.
    pub scale_m: f64,
    /// Half the length and half the width, in units (the larger is 1).
    pub half: (f64, f64),
}

impl BoxFrame {
    /// The frame of `bbox`.
    pub fn of(bbox: &Box2) -> BoxFrame {
        let scale_m = bbox.length().max(bbox.width()) / 2.0;
        let half = (bbox.length() / 2.0 / scale_m, bbox.width() / 2.0 / scale_m);
        BoxFrame { pose: bbox.pose(), scale_m, half }
    }

    /// A world point in the frame's units.
    pub fn local(&self, world: Vec2) -> Vec2 {
        self.pose.to_local(world) * (1.0 / self.scale_m)
    }

    /// The box's own radius along each of `directions`: where the ray meets its side.
    pub fn box_radii(&self, directions: &[Vec2]) -> Vec<f64> {
        let (hx, hy) = self.half;
        directions.iter().map(|d| (hx / d.x.abs()).min(hy / d.y.abs())).collect()
    }
}

/// A detection's input: `points` canonical points (x, y in the box frame's units) and the
/// [`EXTRAS`].
#[derive(Clone, Debug, PartialEq)]
pub struct Crop {
    /// The box frame.
    pub frame: BoxFrame,
    /// Exactly the configured number of points, flattened x, y.
    pub points: Vec<f32>,
    /// Half length, half width, and the unit direction to the sensor, box frame.
    pub extras: [f32; EXTRAS],
}

impl Crop {
    /// The crop of `scan` (every return of the frame, world frame: other objects' and
    /// clutter included, as a real crop has them) by `bbox` padded by [`CROP_PADDING_M`],
    /// seen from `sensor`, as `count` points.
    ///
    /// # Choices
    /// The points are put in a fixed order (by x, then y, in the box frame) before
    /// subsampling, so the crop, not only the network, ignores the order of the scan. More
    /// than `count` are thinned by an even stride over that order (deterministic: the same
    /// detection always reads the same points); fewer are repeated in turn, which a max-pool
    /// cannot tell from the originals; none give `count` points at the box centre (the network
    /// then predicts from the box and the sensor direction alone).
    pub fn new(bbox: &Box2, scan: &[Vec2], sensor: Vec2, count: usize) -> Crop {
        let frame = BoxFrame::of(bbox);
        let reach = (
            frame.half.0 + CROP_PADDING_M / frame.scale_m,
            frame.half.1 + CROP_PADDING_M / frame.scale_m,
        );
        let mut inside: Vec<Vec2> = scan
            .iter()
            .map(|p| frame.local(*p))
            .filter(|l| l.x.abs() <= reach.0 && l.y.abs() <= reach.1)
            .collect();
        inside.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        let mut points = Vec::with_capacity(2 * count);
        for i in 0..count {
            let p = match inside.len() {
                0 => Vec2::ZERO,
                m if m >= count => inside[i * m / count],
                m => inside[i % m],
            };
            points.extend([p.x as f32, p.y as f32]);
        }
        let to_sensor = frame.pose.to_local(sensor);
        let towards = if to_sensor.length() > 0.0 {
            to_sensor * (1.0 / to_sensor.length())
        } else {
            Vec2::ZERO
        };
        let extras = [frame.half.0 as f32, frame.half.1 as f32, towards.x as f32, towards.y as f32];
        Crop { frame, points, extras }
    }
}

/// Points as the losses see them: for each, the wedge `(r, l)` it falls in and `(p, q)` with
/// `b = p / c_l + q / c_r` (metrics.md's `b(x)`, fixed per point because a point's wedge does
/// not depend on the radii), and its weight in the mean. A fixed number of slots; unused ones
/// weigh 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Terms {
    /// Right directions.
    pub right: Vec<u32>,
    /// Left directions.
    pub left: Vec<u32>,
    /// Coefficients on the left radius.
    pub p: Vec<f32>,
    /// Coefficients on the right radius.
    pub q: Vec<f32>,
    /// 1 / (points used), or 0 for an unused slot.
    pub weight: Vec<f32>,
}

impl Terms {
    /// The terms of `local` (points in the frame's units) in `slots` slots over `directions`:
    /// more points than slots are thinned by an even stride (in their given order).
    pub fn new(local: &[Vec2], directions: &[Vec2], slots: usize) -> Terms {
        let used: Vec<Vec2> = if local.len() > slots {
            (0..slots).map(|i| local[i * local.len() / slots]).collect()
        } else {
            local.to_vec()
        };
        let weight = if used.is_empty() { 0.0 } else { 1.0 / used.len() as f32 };
        let mut terms = Terms {
            right: vec![0; slots],
            left: vec![1; slots],
            p: vec![0.0; slots],
            q: vec![0.0; slots],
            weight: vec![0.0; slots],
        };
        for (k, x) in used.iter().enumerate() {
            let (r, l) = square_wedge(*x, directions.len());
            let (p, q) = wedge_coefficients(*x, directions, (r, l));
            terms.right[k] = r as u32;
            terms.left[k] = l as u32;
            terms.p[k] = p as f32;
            terms.q[k] = q as f32;
            terms.weight[k] = weight;
        }
        terms
    }

    /// Slots.
    pub fn len(&self) -> usize {
        self.weight.len()
    }

    /// Whether there are no slots.
    pub fn is_empty(&self) -> bool {
        self.weight.is_empty()
    }

    /// The terms of the same points mirrored across the box's axis (y to -y), for `n`
    /// directions. The mirror takes direction i to direction (n - i) mod n (arc length s to
    /// 8 - s), so a point in wedge (r, r + 1) lands in wedge (n - r - 1, n - r), and since
    /// `x = p d_l + q d_r` mirrors to `p d'_l + q d'_r` with `d'_l` the new right direction and
    /// `d'_r` the new left one, p and q trade places.
    pub fn mirrored(&self, n: usize) -> Terms {
        let flip = |i: u32| (n as u32 - i) % n as u32;
        Terms {
            right: self.left.iter().map(|&l| flip(l)).collect(),
            left: self.right.iter().map(|&r| flip(r)).collect(),
            p: self.q.clone(),
            q: self.p.clone(),
            weight: self.weight.clone(),
        }
    }
}

/// Target slots: aggregated points for the coverage loss, visible boundary points for the
/// accuracy loss.
pub const COVERAGE_SLOTS: usize = 256;
/// See [`COVERAGE_SLOTS`].
pub const BOUNDARY_SLOTS: usize = 64;

/// One training example: a detection's crop and its targets.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// The input.
    pub crop: Crop,
    /// The object's points aggregated over its episode (supplement A: the coverage target).
    pub coverage: Terms,
    /// This frame's returns on the object (the visible boundary: the accuracy target).
    pub boundary: Terms,
    /// The directions the terms index.
    pub directions: usize,
}

impl Sample {
    /// The same detection mirrored across its box's axis (y to -y): a vehicle seen from its
    /// other side. Vehicles are mirror-symmetric and the training scenes' traffic keeps to one
    /// side of the road, which shows most objects from one side only; training on both
    /// (`TrainOptions::mirror`) keeps the network from learning that side.
    pub fn mirrored(&self) -> Sample {
        let mut pairs: Vec<(f32, f32)> =
            self.crop.points.chunks(2).map(|c| (c[0], -c[1])).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let [hx, hy, sx, sy] = self.crop.extras;
        Sample {
            crop: Crop {
                frame: self.crop.frame,
                points: pairs.into_iter().flat_map(|(x, y)| [x, y]).collect(),
                extras: [hx, hy, sx, -sy],
            },
            coverage: self.coverage.mirrored(self.directions),
            boundary: self.boundary.mirrored(self.directions),
            directions: self.directions,
        }
    }

    /// The example of a detection `bbox` in a frame whose returns are `scan`, seen from
    /// `sensor`, of an object whose aggregated points are `aggregated` and whose returns in
    /// this frame are `visible` (all world frame), for a network reading `points` points and
    /// predicting `directions` radii.
    pub fn new(
        bbox: &Box2,
        (scan, sensor): (&[Vec2], Vec2),
        (aggregated, visible): (&[Vec2], &[Vec2]),
        (points, directions): (usize, usize),
    ) -> Sample {
        let crop = Crop::new(bbox, scan, sensor, points);
        let dirs = square_directions(directions);
        let local =
            |world: &[Vec2]| -> Vec<Vec2> { world.iter().map(|p| crop.frame.local(*p)).collect() };
        let coverage = Terms::new(&local(aggregated), &dirs, COVERAGE_SLOTS);
        let boundary = Terms::new(&local(visible), &dirs, BOUNDARY_SLOTS);
        Sample { crop, coverage, boundary, directions }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crop_keeps_points_within_the_padded_box_in_its_units() {
        // A 4 x 2 box at (10, 0) turned a quarter: scale 2 m per unit, half sides (1, 0.5).
        // Its padded reach is 2.3 m along its heading (world y) and 1.3 m across (world x).
        let bbox = Box2::new(Vec2::new(10.0, 0.0), 4.0, 2.0, std::f64::consts::FRAC_PI_2).unwrap();
        let scan = [
            Vec2::new(10.0, 2.2), // 2.2 m ahead: kept, local (1.1, 0)
            Vec2::new(10.0, 2.4), // beyond the padding
            Vec2::new(8.8, 0.0),  // 1.2 m to its left (west of a box facing north): (0, 0.6)
            Vec2::new(11.4, 0.0), // 1.4 m to its right: beyond
        ];
        let crop = Crop::new(&bbox, &scan, Vec2::ZERO, 4);
        assert_eq!(crop.frame.half, (1.0, 0.5));
        // Two kept, sorted by x: (0, 0.6) then (1.1, 0), repeated to four.
        let want = [0.0, 0.6, 1.1, 0.0, 0.0, 0.6, 1.1, 0.0];
        for (got, want) in crop.points.iter().zip(want) {
            assert!((got - want).abs() < 1e-6, "{:?}", crop.points);
        }
        // The sensor at the origin is 10 m to the box's left (world -x is local +y).
        assert!((crop.extras[2] - 0.0).abs() < 1e-6 && (crop.extras[3] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn terms_reproduce_b_on_the_boxes_own_radii() {
        // On the box's own radii, b(x) is x's fraction of the way to the box's side: a point
        // on the side gives 1, half way 0.5 (any direction).
        let bbox = Box2::new(Vec2::ZERO, 4.0, 2.0, 0.0).unwrap();
        let frame = BoxFrame::of(&bbox);
        let dirs = square_directions(256);
        let radii = frame.box_radii(&dirs);
        let points = [Vec2::new(1.0, 0.3), Vec2::new(0.2, 0.5), Vec2::new(-0.5, -0.125)];
        let terms = Terms::new(&points, &dirs, 4);
        let b: Vec<f64> = (0..3)
            .map(|k| {
                terms.p[k] as f64 / radii[terms.left[k] as usize]
                    + terms.q[k] as f64 / radii[terms.right[k] as usize]
            })
            .collect();
        for (got, want) in b.iter().zip([1.0, 1.0, 0.5]) {
            assert!((got - want).abs() < 1e-6, "{b:?}");
        }
        assert_eq!(terms.weight, vec![1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0]);
    }

    #[test]
    fn mirrored_terms_are_the_terms_of_the_mirrored_points() {
        // Points in wedges all round (one on a direction, one at the origin side): the
        // mirror's terms equal those computed from the mirrored points, up to f32 rounding.
        let dirs = square_directions(32);
        let points: Vec<Vec2> = (0..40)
            .map(|k| Vec2::from_angle(k as f64 * 0.61 + 0.05) * (0.3 + 0.02 * k as f64))
            .chain([Vec2::new(1.0, 0.0), Vec2::new(0.4, 0.4)])
            .collect();
        let flipped: Vec<Vec2> = points.iter().map(|p| Vec2::new(p.x, -p.y)).collect();
        let got = Terms::new(&points, &dirs, 48).mirrored(32);
        let want = Terms::new(&flipped, &dirs, 48);
        // A point on a direction may fall in either wedge beside it; compare b on any radii.
        let radii: Vec<f64> = (0..32).map(|i| 1.0 + 0.3 * (i as f64 * 0.9).sin()).collect();
        let b = |t: &Terms, k: usize| {
            t.p[k] as f64 / radii[t.left[k] as usize] + t.q[k] as f64 / radii[t.right[k] as usize]
        };
        for (k, point) in points.iter().enumerate() {
            assert!(
                (b(&got, k) - b(&want, k)).abs() < 1e-5,
                "point {k}: {point:?}: {} vs {} ({}, {}, {}, {} vs {}, {}, {}, {})",
                b(&got, k),
                b(&want, k),
                got.right[k],
                got.left[k],
                got.p[k],
                got.q[k],
                want.right[k],
                want.left[k],
                want.p[k],
                want.q[k]
            );
        }
    }
}
