//! What the ego's planner plans on: obstacles from the tracker, with their predictions, or
//! without a tracker the shapes as perceived.

use super::perceive::Perceived;
use super::track::{MultiTracker, predict};
use crate::road::RoadMap;
use egolab_geom::Vec2;
use egolab_scenario::{Tracker, TrackerKind};

/// One obstacle as the planner sees it, world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its shape now.
    pub shape: Vec<Vec2>,
    /// Its estimated velocity, m/s.
    pub velocity: Vec2,
    /// Its predicted shapes, each with the time ahead, seconds (none for a standing one).
    pub predicted: Vec<(f64, Vec<Vec2>)>,
}

/// Between perception and the planner.
pub enum Tracking {
    /// The multi-object tracker, and how its tracks are predicted.
    Kalman(MultiTracker, egolab_scenario::Prediction),
    /// No tracker: each road user's shape centroid one frame earlier, and when it was seen.
    None(Vec<(usize, Vec2, f64)>),
}

impl Tracking {
    /// Before the first frame.
    pub fn new(config: &Tracker) -> Tracking {
        match config.kind {
            TrackerKind::Kalman => Tracking::Kalman(MultiTracker::new(*config), config.prediction),
            TrackerKind::None => Tracking::None(Vec::new()),
        }
    }

    /// The obstacles of the frame at `t` with `perceived`: the confirmed tracks (predicted
    /// along `road`'s lanes when within `reach` of `ego`), or the shapes themselves.
    pub fn obstacles(
        &mut self,
        t: f64,
        perceived: &[Perceived],
        road: &RoadMap,
        (ego, reach): (Vec2, f64),
    ) -> Vec<Obstacle> {
        match self {
            Tracking::Kalman(tracker, prediction) => {
                let shapes: Vec<Vec<Vec2>> = perceived.iter().map(|p| p.shape.clone()).collect();
                tracker.update(t, &shapes);
                tracker
                    .confirmed()
                    .map(|track| Obstacle {
                        shape: track.shape(),
                        velocity: track.velocity(),
                        predicted: if (track.position() - ego).length() <= reach {
                            predict(track, road, prediction)
                        } else {
                            Vec::new()
                        },
                    })
                    .collect()
            }
            Tracking::None(last) => {
                let mut seen = Vec::new();
                let obstacles = perceived
                    .iter()
                    .map(|p| {
                        let c = vertex_mean(&p.shape);
                        let velocity = p
                            .user
                            .and_then(|user| {
                                last.iter()
                                    .find(|(u, _, _)| *u == user)
                                    .map(|&(_, before, at)| (c - before) * (1.0 / (t - at)))
                            })
                            .unwrap_or(Vec2::ZERO);
                        if let Some(user) = p.user {
                            seen.push((user, c, t));
                        }
                        Obstacle { shape: p.shape.clone(), velocity, predicted: Vec::new() }
                    })
                    .collect();
                *last = seen;
                obstacles
            }
        }
    }

    /// The confirmed tracks' ids and centres (none without a tracker).
    pub fn confirmed(&self) -> Vec<(u64, Vec2)> {
        match self {
            Tracking::Kalman(tracker, _) => {
                tracker.confirmed().map(|t| (t.id, t.position())).collect()
            }
            Tracking::None(_) => Vec::new(),
        }
    }
}

fn vertex_mean(shape: &[Vec2]) -> Vec2 {
    shape.iter().fold(Vec2::ZERO, |acc, &p| acc + p) * (1.0 / shape.len() as f64)
}
