//! The ego's multi-object tracker: constant-velocity Kalman filters on the perceived shapes'
//! centres, gated greedy association, birth with confirmation, coasting, deletion, shapes
//! smoothed in each track's body frame; and each track's prediction for the planner.
//!
//! # Choices
//! - The measurement is the shape's centre (its convex hull's area centroid), whatever the
//!   shape: a box, a visible contour, a StarPoly. A contour's centre moves as the visible
//!   part changes; `position_sd` is meant to cover that.
//! - Association is greedy on the squared Mahalanobis distance between each track's
//!   predicted centre and each shape's, nearest pair first (ties by track, then shape,
//!   order), within `gate`: an optimal assignment differs only where two pairs compete
//!   within the gate, which at urban separations and 10 Hz is rare.
//! - A new track starts at rest with a velocity standard deviation of 10 m/s (urban speeds);
//!   the second shape then gives it most of its speed.
//! - The tracker never reads which road user a shape came from: that is the perception's
//!   truth, which a real tracker does not have (the `none` tracker uses it, as the planner
//!   did before there was a tracker).

mod kalman;
mod predict;
mod quality;
mod shape;

use egolab_geom::{Pose2, Vec2};
use egolab_scenario::Tracker as Config;
use kalman::Axis;
pub use predict::predict;
pub use quality::{TrackingQuality, TruthFrame, score_frame};
use shape::{Support, body_heading, centre};

/// A new track's velocity standard deviation, m/s.
const INITIAL_SPEED_SD: f64 = 10.0;

/// One track: its filters, body heading and smoothed shape.
#[derive(Clone, Debug)]
pub struct Track {
    /// Unique within a run, in order of birth.
    pub id: u64,
    x: Axis,
    y: Axis,
    heading: f64,
    support: Support,
    /// When its run of frames with a shape began, seconds (a tentative track's birth).
    born: f64,
    confirmed: bool,
    /// When a shape was last associated, seconds.
    last_seen: f64,
}

impl Track {
    /// The estimated centre, world frame.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x.position, self.y.position)
    }

    /// The estimated velocity, m/s.
    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.x.velocity, self.y.velocity)
    }

    /// The velocity's variance per axis (the two axes' mean), m^2/s^2.
    pub fn velocity_variance(&self) -> f64 {
        (self.x.velocity_variance() + self.y.velocity_variance()) / 2.0
    }

    /// The body frame: the estimated centre, the heading of the shape's long side.
    pub fn frame(&self) -> Pose2 {
        Pose2 { position: self.position(), theta: self.heading }
    }

    /// The smoothed shape at the estimated centre, world frame, counter-clockwise.
    pub fn shape(&self) -> Vec<Vec2> {
        self.support.polygon(self.frame())
    }

    /// Whether it has been confirmed (and is shown to the planner).
    pub fn is_confirmed(&self) -> bool {
        self.confirmed
    }
}

/// The tracks between frames.
#[derive(Clone, Debug)]
pub struct MultiTracker {
    config: Config,
    tracks: Vec<Track>,
    next_id: u64,
    last_t: Option<f64>,
}

impl MultiTracker {
    /// No tracks yet.
    pub fn new(config: Config) -> MultiTracker {
        MultiTracker { config, tracks: Vec::new(), next_id: 0, last_t: None }
    }

    /// Every track, tentative or confirmed, in order of birth.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The confirmed tracks, in order of birth.
    pub fn confirmed(&self) -> impl Iterator<Item = &Track> {
        self.tracks.iter().filter(|t| t.confirmed)
    }

    /// The frame at time `t` (after the last one) with `shapes` perceived (world frame).
    pub fn update(&mut self, t: f64, shapes: &[Vec<Vec2>]) {
        let config = self.config;
        let q = config.acceleration_sd * config.acceleration_sd;
        let r = config.position_sd * config.position_sd;
        if let Some(last) = self.last_t {
            let dt = t - last;
            for track in &mut self.tracks {
                track.x.predict(dt, q);
                track.y.predict(dt, q);
            }
        }
        self.last_t = Some(t);
        let centres: Vec<Vec2> = shapes.iter().map(|s| centre(s)).collect();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (ti, track) in self.tracks.iter().enumerate() {
            let (sx, sy) = (track.x.innovation_variance(r), track.y.innovation_variance(r));
            for (si, c) in centres.iter().enumerate() {
                let d = *c - track.position();
                let cost = d.x * d.x / sx + d.y * d.y / sy;
                if cost <= config.gate {
                    pairs.push((cost, ti, si));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut track_shape: Vec<Option<usize>> = vec![None; self.tracks.len()];
        let mut shape_taken = vec![false; shapes.len()];
        for (_, ti, si) in pairs {
            if track_shape[ti].is_none() && !shape_taken[si] {
                track_shape[ti] = Some(si);
                shape_taken[si] = true;
            }
        }
        for (track, matched) in self.tracks.iter_mut().zip(&track_shape) {
            let Some(si) = *matched else { continue };
            track.x.update(centres[si].x, r);
            track.y.update(centres[si].y, r);
            track.heading = body_heading(&shapes[si], Some(track.heading));
            let measured = Pose2 { position: centres[si], theta: track.heading };
            track.support.blend(&Support::of(&shapes[si], measured), config.shape_weight);
            track.confirmed |= t - track.born >= config.confirm - 1e-9;
            track.last_seen = t;
        }
        // A tentative track missed once is gone; a confirmed one coasts up to `coast`.
        let mut matched = track_shape.iter();
        self.tracks.retain(|track| {
            let seen = matched.next().is_some_and(Option::is_some);
            seen || (track.confirmed && t - track.last_seen <= config.coast + 1e-9)
        });
        for (si, shape) in shapes.iter().enumerate().filter(|&(si, _)| !shape_taken[si]) {
            let heading = body_heading(shape, None);
            let frame = Pose2 { position: centres[si], theta: heading };
            self.tracks.push(Track {
                id: self.next_id,
                x: Axis::new(centres[si].x, config.position_sd, INITIAL_SPEED_SD),
                y: Axis::new(centres[si].y, config.position_sd, INITIAL_SPEED_SD),
                heading,
                support: Support::of(shape, frame),
                born: t,
                confirmed: config.confirm <= 0.0,
                last_seen: t,
            });
            self.next_id += 1;
        }
    }
}

#[cfg(test)]
mod tests;
