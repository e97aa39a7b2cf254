//! Road users marked `follows_ego`: they see the ego late and drive by the IDM behind it.

use super::idm::idm_accel;
use crate::motion::Follow;
use egolab_scenario::Limits;

/// A road user following the ego (`follows_ego`).
#[derive(Clone, Copy, Debug)]
pub struct Follower {
    /// Its index among the road users.
    pub user: usize,
    /// How it follows.
    pub follows: egolab_scenario::FollowsEgo,
    /// Its desired speed, m/s.
    pub top: f64,
    /// Its drive's limits.
    pub limits: Limits,
    /// From its centre to its front, metres.
    pub front: f64,
}

/// Where a follower saw the ego: its centre's arc length along the route, its speed, and
/// how far its rear is behind its centre.
#[derive(Clone, Copy, Debug)]
pub struct EgoSeen {
    /// Metres.
    pub centre_s: f64,
    /// m/s.
    pub v: f64,
    /// Metres.
    pub rear: f64,
}

impl Follower {
    /// Replan `motion` (this follower's) at `t` on the ego as it was seen (`None`: the ego
    /// was off this follower's route, turned off it, so the road ahead is free).
    pub fn replan(&self, motion: &mut Follow, t: f64, ego: Option<EgoSeen>) {
        let state = motion.state(t);
        let front_s = state.s + motion.axle_to_centre() + self.front;
        let leader = ego.and_then(|ego| {
            let gap = ego.centre_s - ego.rear - front_s;
            (gap > -5.0).then_some((gap, ego.v))
        });
        let a = idm_accel(&self.follows.idm, state.v, self.top, leader);
        let mut limits = self.limits;
        limits.deceleration = self.follows.max_decel.min(limits.deceleration.max(-a));
        motion
            .command(t, state.v + a * self.follows.reaction, self.top, &limits)
            .expect("velocity control always has a solution");
    }
}
