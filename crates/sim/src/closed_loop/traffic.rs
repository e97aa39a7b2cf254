//! Reactive traffic's replanning (`traffic.kind = "reactive"`): each reactive road user, every
//! `reaction` seconds, looks along its script's path for the nearest road user ahead as it
//! was `reaction` seconds before, and falls behind its script when the intelligent driver
//! model brakes harder for it than the script does.

use super::idm::idm_accel;
use crate::motion::Reactive;
use crate::record::Record;
use egolab_geom::Vec2;
use egolab_scenario::FollowsEgo;

/// How far ahead along its path a reactive road user looks, metres: the ego planner's
/// default lookahead.
const REACH: f64 = 60.0;

/// A reactive road user's body.
#[derive(Clone, Copy, Debug)]
pub struct Body {
    /// Half its length (centre to front and to rear), metres.
    pub half_length: f64,
    /// Half its width, metres.
    pub half_width: f64,
}

/// Replan reactive road user `user` (its motion `reactive`) at `t`, on `record` as it was at
/// step `then`, every road user's `bodies` known.
pub fn replan(
    reactive: &mut Reactive,
    user: usize,
    (t, then): (f64, usize),
    record: &Record,
    bodies: &[Body],
    driver: &FollowsEgo,
) {
    let state = reactive.state(t);
    let Some(me) = reactive.pose_at(t) else { return };
    let poses = &record.poses[then];
    let before = then.checked_sub(1).map(|k| &record.poses[k]);
    let body = bodies[user];
    let mut leader: Option<(f64, f64)> = None;
    for (other, pose) in poses.iter().enumerate() {
        let Some(pose) = *pose else { continue };
        if other == user || (pose.position - me.position).length() > REACH + 10.0 {
            continue;
        }
        let reach = body.half_width + bodies[other].half_width;
        let Some((s, along)) = reactive
            .path_ahead(state.s, REACH)
            .find(|(_, p)| (p.position - pose.position).length() <= reach)
        else {
            continue;
        };
        let gap = s - state.s - body.half_length - bodies[other].half_length;
        if gap <= -5.0 {
            continue;
        }
        let velocity = before
            .and_then(|b| b[other])
            .map_or(Vec2::ZERO, |b| (pose.position - b.position) * (1.0 / record.dt));
        let speed = velocity.dot(along.heading()).max(0.0);
        if leader.is_none_or(|(g, _)| gap < g) {
            leader = Some((gap, speed));
        }
    }
    let a = idm_accel(&driver.idm, state.v, reactive.top_speed(), leader);
    let accel = if state.on_script {
        let (_, script_v) = reactive.script_state(t + driver.reaction);
        let scripted = (script_v - state.v) / driver.reaction;
        (a < scripted).then(|| a.max(-driver.max_decel))
    } else {
        Some(a.clamp(-driver.max_decel, driver.idm.max_accel))
    };
    reactive.replan(t, accel);
}
