//! Vehicle outlines: real-looking 2-D bodies (rounded and tapered, with mirrors), sized from
//! published real-world distributions.
//!
//! Sources of the sizes (length and width of the body, metres, mean +- standard deviation):
//! - Means of sedan, truck, bus, cyclist and pedestrian: the nuScenes class means used as
//!   anchor sizes in mmdetection3d's nuScenes configurations (car 4.63 x 1.97, truck
//!   6.93 x 2.51, bus 10.5 x 2.94, bicycle 1.70 x 0.60, pedestrian 0.73 x 0.67); Caesar et al.,
//!   "nuScenes: A multimodal dataset for autonomous driving", CVPR 2020.
//! - Spreads of sedan and pedestrian: the KITTI per-class standard deviations tabulated with
//!   the KITTI size priors of Frustum PointNets-style detectors (car 0.43 / 0.10, pedestrian
//!   0.22 / 0.15).
//! - SUV, van and pickup, and the spreads of truck, bus and cyclist: no data set splits its
//!   car class by body style, so these are centred on manufacturer specifications of common
//!   models (SUV: Toyota RAV4 4.60 x 1.86, Honda CR-V 4.70 x 1.87, Ford Explorer 5.05 x 2.00;
//!   van: VW Transporter 4.90 x 1.90, Ford Transit 5.53 x 2.03, Mercedes Sprinter 5.93 x 2.02;
//!   pickup: Toyota Tacoma 5.39 x 1.91, Ram 1500 5.82 x 2.08, Ford F-150 5.89 x 2.03) with
//!   spreads that cover them.
//!
//! Draws are normal, truncated to two standard deviations, so that no body is absurd.

use egolab_geom::{Polygon, Vec2};
use egolab_scenario::{Vehicle, VehicleKind, draw};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// The size distribution and shape defaults of one type.
struct Kind {
    length: (f64, f64),
    width: (f64, f64),
    front_rounding: f64,
    rear_rounding: f64,
    taper: f64,
    /// How far a mirror stands out from the side, metres (0: none).
    mirror: f64,
    /// Rear axle (the bicycle model's reference point) from the rear, as a fraction of length.
    rear_axle: f64,
    /// (shoulder, roof, tumblehome), metres: see [`Profile`].
    profile: (f64, f64, f64),
}

fn kind(kind: VehicleKind) -> Kind {
    let k = |length, width, front_rounding, rear_rounding, taper, mirror, rear_axle, profile| {
        Kind { length, width, front_rounding, rear_rounding, taper, mirror, rear_axle, profile }
    };
    match kind {
        VehicleKind::Sedan => {
            k((4.63, 0.43), (1.97, 0.10), 0.45, 0.35, 0.08, 0.18, 0.22, (0.95, 1.45, 0.22))
        }
        VehicleKind::Suv => {
            k((4.80, 0.25), (1.92, 0.07), 0.40, 0.30, 0.06, 0.18, 0.21, (1.05, 1.72, 0.18))
        }
        VehicleKind::Van => {
            k((5.30, 0.40), (2.00, 0.07), 0.30, 0.15, 0.05, 0.20, 0.20, (1.10, 1.95, 0.10))
        }
        VehicleKind::Pickup => {
            k((5.70, 0.30), (2.00, 0.07), 0.35, 0.15, 0.05, 0.20, 0.23, (1.05, 1.85, 0.18))
        }
        VehicleKind::Truck => {
            k((6.93, 1.20), (2.51, 0.12), 0.15, 0.05, 0.02, 0.25, 0.25, (1.50, 3.20, 0.05))
        }
        VehicleKind::Bus => {
            k((10.5, 1.20), (2.94, 0.10), 0.20, 0.10, 0.0, 0.25, 0.22, (1.40, 3.00, 0.05))
        }
        VehicleKind::Cyclist => {
            k((1.70, 0.12), (0.60, 0.06), 0.25, 0.25, 0.30, 0.0, 0.15, (0.95, 1.70, 0.10))
        }
        VehicleKind::Pedestrian => {
            k((0.73, 0.22), (0.67, 0.15), 0.5, 0.5, 0.0, 0.0, 0.5, (1.20, 1.75, 0.12))
        }
    }
}

/// A body in its own frame: x forward, y left, the body's centre at the origin.
#[derive(Clone, Debug)]
pub struct Outline {
    /// The type.
    pub kind: VehicleKind,
    /// Body length, metres (mirrors excluded).
    pub length: f64,
    /// Body width, metres (mirrors excluded).
    pub width: f64,
    /// The outline, a simple polygon (metrics.md rule 13).
    pub polygon: Polygon,
    /// Convex pieces covering the outline exactly (the body, then each mirror), for colliders.
    pub parts: Vec<Vec<Vec2>>,
    /// The rear axle's x, metres (negative: behind the centre).
    pub rear_axle_x: f64,
    /// How far each mirror stands out from the body, metres.
    pub mirror: f64,
    /// The body's height profile, which a lidar mounted high sees near by (see [`Profile`]).
    pub profile: Profile,
    /// The surface's reflectivity in (0, 1], which a lidar's echo strength scales with.
    pub reflectivity: f64,
}

/// How a body narrows with height, in the simplest form that matters to a roof-mounted
/// lidar: full width (the outline, mirrors at the top of it) up to the `shoulder`, then a
/// greenhouse that is the body inset by up to `tumblehome` on every side at the `roof`.
/// Heights from the types' typical dimensions (sedan: beltline about 0.95 m, roof 1.45 m;
/// side glass and pillars lean in by about 0.2 m); the aggregate of many frames sees the
/// full width, while a beam that reaches an adjacent body only above its shoulder sees it
/// narrower: what makes convex visible contours err near the ego (paper Sec. 4.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    /// Top of the full-width body, metres above the ground.
    pub shoulder: f64,
    /// Top of the body, metres.
    pub roof: f64,
    /// How far the body is inset at the roof, metres.
    pub tumblehome: f64,
}

impl Profile {
    /// How far inside the outline the outermost surface at or above `height` lies, metres
    /// (`None`: nothing of the body is that high).
    pub fn inset_above(&self, height: f64) -> Option<f64> {
        if height > self.roof {
            return None;
        }
        let above = ((height - self.shoulder) / (self.roof - self.shoulder)).clamp(0.0, 1.0);
        Some(self.tumblehome * above)
    }
}

impl Outline {
    /// The outline of `vehicle`, sizes not given drawn from its type's distribution with `rng`.
    ///
    /// Within the scenario reader's size range (`egolab_scenario::limits::SIZE_RANGE`) the
    /// outline is simple by construction (tested); the error is the last line of defence
    /// against sizes the geometry cannot draw, so that no accepted file panics.
    pub fn new(vehicle: &Vehicle, rng: &mut ChaCha8Rng) -> Result<Outline, egolab_geom::GeomError> {
        let k = kind(vehicle.kind);
        let mut size = |(mean, sd): (f64, f64)| {
            (mean + sd * draw::standard_normal(rng).clamp(-2.0, 2.0)).max(0.2)
        };
        let length = vehicle.length.unwrap_or_else(|| size(k.length));
        let width = vehicle.width.unwrap_or_else(|| size(k.width));
        let mirror =
            if vehicle.mirrors.unwrap_or(k.mirror > 0.0) { k.mirror.max(0.12) } else { 0.0 };
        let body = body(
            length,
            width,
            vehicle.front_rounding.unwrap_or(k.front_rounding),
            vehicle.rear_rounding.unwrap_or(k.rear_rounding),
            vehicle.taper.unwrap_or(k.taper),
        );
        // Drawn after the sizes, so giving it does not change them.
        let reflectivity = vehicle.reflectivity.unwrap_or_else(|| 0.1 + 0.9 * draw::unit(rng));
        let (ring, parts) = with_mirrors(body, length, width, mirror);
        let polygon = Polygon::new(&ring)?;
        // `with_mirrors` leaves them off when rounded corners leave no straight side for them.
        let mirror = if parts.len() > 1 { mirror } else { 0.0 };
        Ok(Outline {
            kind: vehicle.kind,
            length,
            width,
            polygon,
            parts,
            rear_axle_x: -length / 2.0 + k.rear_axle * length,
            mirror,
            profile: Profile { shoulder: k.profile.0, roof: k.profile.1, tumblehome: k.profile.2 },
            reflectivity,
        })
    }

    /// The tight box's size (length, width): mirrors widen it. Centred on the body's centre.
    pub fn tight_size(&self) -> (f64, f64) {
        (self.length, self.width + 2.0 * self.mirror)
    }

    /// The distance from the rear axle to the front, metres.
    pub fn axle_to_front(&self) -> f64 {
        self.length / 2.0 - self.rear_axle_x
    }
}

/// The convex body: a rectangle whose front narrows by `taper` over its front quarter, with
/// rounded corners; counter-clockwise from the rear right.
fn body(length: f64, width: f64, front_rounding: f64, rear_rounding: f64, taper: f64) -> Vec<Vec2> {
    let (hl, hw) = (length / 2.0, width / 2.0);
    let front_hw = hw * (1.0 - taper);
    let taper_x = hl - 0.25 * length;
    let corners = [
        (Vec2::new(-hl, -hw), rear_rounding),
        (Vec2::new(taper_x, -hw), 0.0),
        (Vec2::new(hl, -front_hw), front_rounding),
        (Vec2::new(hl, front_hw), front_rounding),
        (Vec2::new(taper_x, hw), 0.0),
        (Vec2::new(-hl, hw), rear_rounding),
    ];
    let mut ring = Vec::new();
    for (idx, &(vertex, radius)) in corners.iter().enumerate() {
        let prev = corners[(idx + corners.len() - 1) % corners.len()].0;
        let next = corners[(idx + 1) % corners.len()].0;
        fillet(&mut ring, prev, vertex, next, radius);
    }
    ring
}

/// Points of a circular fillet of `radius` at `vertex` between the edges to `prev` and `next`,
/// the radius shrunk where the edges are too short for it (each edge keeps its middle tenth,
/// so neighbouring fillets never meet).
fn fillet(ring: &mut Vec<Vec2>, prev: Vec2, vertex: Vec2, next: Vec2, radius: f64) {
    const POINTS: usize = 6;
    let (to_prev, to_next) = (prev - vertex, next - vertex);
    let (a, b) = (to_prev * (1.0 / to_prev.length()), to_next * (1.0 / to_next.length()));
    let half = a.dot(b).clamp(-1.0, 1.0).acos() / 2.0;
    let max_t = 0.45 * to_prev.length().min(to_next.length());
    let t = (radius / half.tan()).min(max_t);
    if radius <= 0.0 || t <= 1e-9 {
        ring.push(vertex);
        return;
    }
    let radius = t * half.tan();
    let bisector = (a + b) * (1.0 / (a + b).length());
    let centre = vertex + bisector * (radius / half.sin());
    let (from, to) = (vertex + a * t, vertex + b * t);
    let start = (from - centre).y.atan2((from - centre).x);
    let mut sweep = (to - centre).y.atan2((to - centre).x) - start;
    // A convex corner of a counter-clockwise ring turns left: sweep in (0, pi).
    sweep = sweep.rem_euclid(2.0 * PI);
    // The ends exactly on the edges (a straight side stays exactly straight), the rest on the arc.
    ring.push(from);
    for i in 1..POINTS {
        let angle = start + sweep * i as f64 / POINTS as f64;
        ring.push(centre + Vec2::from_angle(angle) * radius);
    }
    ring.push(to);
}

/// The body with a mirror on each side, 30 % of the length behind the front: the outline
/// ring and the convex parts (body, right mirror, left mirror).
fn with_mirrors(
    body: Vec<Vec2>,
    length: f64,
    width: f64,
    mirror: f64,
) -> (Vec<Vec2>, Vec<Vec<Vec2>>) {
    if mirror <= 0.0 {
        return (body.clone(), vec![body]);
    }
    let hw = width / 2.0;
    let x = length / 2.0 - 0.3 * length;
    let (base, tip) = (0.1_f64.min(0.04 * length), 0.07_f64.min(0.03 * length));
    // The right side runs rear to front along y = -hw; the left front to rear along y = +hw.
    let right = [
        Vec2::new(x - base, -hw),
        Vec2::new(x - tip, -hw - mirror),
        Vec2::new(x + tip, -hw - mirror),
        Vec2::new(x + base, -hw),
    ];
    let left = right.map(|p| Vec2::new(p.x, -p.y));
    let left = [left[3], left[2], left[1], left[0]];
    let mut ring = Vec::with_capacity(body.len() + 8);
    let mut inserted = 0;
    for (idx, &p) in body.iter().enumerate() {
        ring.push(p);
        let next = body[(idx + 1) % body.len()];
        // Insert each mirror into the straight side edge that spans its base.
        if p.y == -hw && next.y == -hw && p.x < x - base && x + base < next.x {
            ring.extend(right);
            inserted += 1;
        }
        if p.y == hw && next.y == hw && next.x < x - base && x + base < p.x {
            ring.extend(left);
            inserted += 1;
        }
    }
    if inserted != 2 {
        // Corners so rounded that no straight side is left: a body without mirrors.
        return (body.clone(), vec![body]);
    }
    // The colliders' mirror pieces reach 5 cm into the body so the union has no seam.
    let part = |side: [Vec2; 4], inward: f64| {
        vec![side[0] + Vec2::new(0.0, inward), side[1], side[2], side[3] + Vec2::new(0.0, inward)]
    };
    let parts = vec![body, part(right, 0.05), part(left, -0.05)];
    (ring, parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_scenario::draw::stream;

    fn vehicle(kind: VehicleKind) -> Vehicle {
        Vehicle {
            kind,
            length: None,
            width: None,
            front_rounding: None,
            rear_rounding: None,
            taper: None,
            mirrors: None,
            reflectivity: None,
        }
    }

    const KINDS: [VehicleKind; 8] = [
        VehicleKind::Sedan,
        VehicleKind::Suv,
        VehicleKind::Van,
        VehicleKind::Pickup,
        VehicleKind::Truck,
        VehicleKind::Bus,
        VehicleKind::Cyclist,
        VehicleKind::Pedestrian,
    ];

    #[test]
    fn every_type_gives_simple_outlines_inside_their_tight_box() {
        for kind in KINDS {
            for episode in 0..50 {
                let outline =
                    Outline::new(&vehicle(kind), &mut stream(3, episode, "size")).unwrap();
                let (length, width) = outline.tight_size();
                let (min, max) = (outline.polygon.min(), outline.polygon.max());
                // The outline touches its tight box on all four sides.
                assert!(
                    (max.x - length / 2.0).abs() < 1e-9 && (min.x + length / 2.0).abs() < 1e-9,
                    "{kind:?}"
                );
                assert!(
                    (max.y - width / 2.0).abs() < 1e-9 && (min.y + width / 2.0).abs() < 1e-9,
                    "{kind:?} {min:?} {max:?}"
                );
                // Rounded corners: the outline covers less than its box.
                assert!(outline.polygon.area() < length * width, "{kind:?}");
            }
        }
    }

    #[test]
    fn a_sedan_with_mirrors_has_them_in_the_ring_and_as_colliders() {
        let mut v = vehicle(VehicleKind::Sedan);
        (v.length, v.width) = (Some(4.6), Some(1.9));
        let outline = Outline::new(&v, &mut stream(0, 0, "size")).unwrap();
        assert_eq!(outline.parts.len(), 3);
        assert_eq!(outline.tight_size(), (4.6, 1.9 + 2.0 * 0.18));
        // Body: 6 corners, 4 rounded with 7 points each, 2 sharp; mirrors: 4 points each.
        assert_eq!(outline.polygon.vertices().len(), 4 * 7 + 2 + 8);
        assert!(!outline.polygon.is_convex());
    }

    #[test]
    fn sizes_follow_the_type_distribution() {
        // 400 sedans: the mean length is 4.63 within 4 standard errors (truncation at 2 sd
        // keeps the mean; the sd shrinks to 0.88 of 0.43).
        let lengths: Vec<f64> = (0..400)
            .map(|e| {
                Outline::new(&vehicle(VehicleKind::Sedan), &mut stream(9, e, "size"))
                    .unwrap()
                    .length
            })
            .collect();
        let mean = lengths.iter().sum::<f64>() / 400.0;
        assert!((mean - 4.63).abs() < 4.0 * 0.43 / 20.0, "{mean}");
        assert!(lengths.iter().all(|l| (4.63 - 0.86..=4.63 + 0.86).contains(l)));
    }
}
