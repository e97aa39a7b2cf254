//! The scenario's own checks: timing, road, lidar, ground truth, the ego and the objects.

use super::{Check, whole_multiple};
use crate::actor::{Behaviour, Drive, EgoMotion, Vehicle};
use crate::error::FieldProblem;
use crate::perception::PerceptionModel;
use crate::road::Segment;
use crate::scenario::{Scenario, Timing};
use std::collections::{BTreeMap, BTreeSet};

/// Every problem found in `scenario`, in file order where it matters.
pub(crate) fn validate(scenario: &Scenario) -> Vec<FieldProblem> {
    let mut check = Check::default();
    timing(&mut check, &scenario.timing);
    let lanes = road(&mut check, scenario);
    lidar(&mut check, scenario);
    if let PerceptionModel::Detector(detector) = &scenario.perception.model {
        check.non_negative("perception.model.detector.cvc_padding", detector.cvc_padding);
    }
    check.non_negative("ground_truth.box_margin", scenario.ground_truth.box_margin);
    check.non_negative("ground_truth.margin_per_m", scenario.ground_truth.margin_per_m);
    check.non_negative("ground_truth.pose_jitter", scenario.ground_truth.pose_jitter);
    check.non_negative("ground_truth.heading_jitter", scenario.ground_truth.heading_jitter);
    check.non_negative("ground_truth.jitter_per_m", scenario.ground_truth.jitter_per_m);
    check.positive("ground_truth.points_cell", scenario.ground_truth.points_cell);
    vehicle(&mut check, "ego.vehicle", &scenario.ego.vehicle);
    match &scenario.ego.motion {
        EgoMotion::Drive(d) => drive(&mut check, "ego.drive", d, &lanes),
        EgoMotion::Trajectory(t) => {
            trajectory(&mut check, "ego.trajectory.samples", t);
            let (first, last) = (t.samples.first(), t.samples.last());
            let duration = scenario.timing.duration;
            if first.is_some_and(|s| s[0] > 0.0) || last.is_some_and(|s| s[0] < duration) {
                check.fail(
                    "ego.trajectory.samples",
                    format!(
                        "the ego must be in the world from t = 0 to timing.duration ({duration} s): its samples span {} to {} s",
                        first.map_or(0.0, |s| s[0]),
                        last.map_or(0.0, |s| s[0])
                    ),
                );
            }
            if scenario.mode == crate::Mode::ClosedLoop {
                check.fail(
                    "ego.trajectory",
                    "a replayed ego cannot react: closed loop needs an `ego.drive`",
                );
            }
        }
    }
    planner(&mut check, "ego.planner", &scenario.ego.planner);
    tracker(&mut check, "ego.tracker", &scenario.ego.tracker);
    for (k, state) in scenario.ego.goal.iter().flat_map(|g| g.states.iter()).enumerate() {
        let at = format!("ego.goal.states[{k}]");
        for (i, lane) in state.lanes.iter().enumerate() {
            if !scenario.road.lanes.iter().any(|l| &l.id == lane) {
                check.fail(format!("{at}.lanes[{i}]"), format!("no lane {lane:?}"));
            }
        }
        for (name, interval) in
            [("time", state.time), ("speed", state.speed), ("heading", state.heading)]
        {
            if interval.is_some_and(|[lo, hi]| lo.partial_cmp(&hi).is_none_or(|o| o.is_gt())) {
                check.fail(format!("{at}.{name}"), "expected [low, high] with low <= high");
            }
        }
    }
    let driver = &scenario.traffic.driver;
    idm(&mut check, "traffic.driver.idm", &driver.idm);
    check.positive("traffic.driver.reaction", driver.reaction);
    check.positive("traffic.driver.max_decel", driver.max_decel);
    let mut ids = BTreeSet::new();
    for (idx, object) in scenario.objects.iter().enumerate() {
        let at = format!("objects[{idx}]");
        if !ids.insert(object.id.as_str()) {
            check.fail(format!("{at}.id"), format!("duplicate object id {:?}", object.id));
        }
        vehicle(&mut check, &format!("{at}.vehicle"), &object.vehicle);
        behaviour(&mut check, &format!("{at}.behaviour"), &object.behaviour, &lanes, scenario);
        if let Some(follows) = &object.follows_ego {
            let at = format!("{at}.follows_ego");
            idm(&mut check, &format!("{at}.idm"), &follows.idm);
            check.positive(&format!("{at}.reaction"), follows.reaction);
            check.positive(&format!("{at}.max_decel"), follows.max_decel);
            match object.behaviour.drive() {
                Some(drive)
                    if scenario
                        .ego
                        .drive()
                        .is_some_and(|ego| drive.route.first() == ego.route.first()) => {}
                _ => check.fail(
                    at,
                    "a follower of the ego drives a lane-based behaviour on the ego's route \
                     (the same first lane)",
                ),
            }
        }
    }
    check.problems.extend(crate::limits::check(scenario));
    check.problems
}

fn idm(check: &mut Check, at: &str, idm: &crate::Idm) {
    check.positive(&format!("{at}.time_gap"), idm.time_gap);
    check.non_negative(&format!("{at}.min_gap"), idm.min_gap);
    check.positive(&format!("{at}.max_accel"), idm.max_accel);
    check.positive(&format!("{at}.comfort_decel"), idm.comfort_decel);
}

fn planner(check: &mut Check, at: &str, planner: &crate::Planner) {
    idm(check, &format!("{at}.idm"), &planner.idm);
    check.non_negative(&format!("{at}.latency"), planner.latency);
    check.non_negative(&format!("{at}.path_margin"), planner.path_margin);
    if let Some(nudge) = planner.max_nudge {
        check.non_negative(&format!("{at}.max_nudge"), nudge);
    }
    check.positive(&format!("{at}.lookahead"), planner.lookahead);
    check.positive(&format!("{at}.emergency_ttc"), planner.emergency_ttc);
    check.positive(&format!("{at}.emergency_decel"), planner.emergency_decel);
    check.positive(&format!("{at}.emergency_jerk"), planner.emergency_jerk);
    check.positive(&format!("{at}.hard_braking"), planner.hard_braking);
}

fn tracker(check: &mut Check, at: &str, tracker: &crate::Tracker) {
    check.positive(&format!("{at}.acceleration_sd"), tracker.acceleration_sd);
    check.positive(&format!("{at}.position_sd"), tracker.position_sd);
    check.positive(&format!("{at}.gate"), tracker.gate);
    check.non_negative(&format!("{at}.confirm"), tracker.confirm);
    check.non_negative(&format!("{at}.coast"), tracker.coast);
    if !(tracker.shape_weight > 0.0 && tracker.shape_weight <= 1.0) {
        check.fail(
            format!("{at}.shape_weight"),
            format!("expected a weight in (0, 1], got {}", tracker.shape_weight),
        );
    }
    let prediction = &tracker.prediction;
    check.non_negative(&format!("{at}.prediction.horizon"), prediction.horizon);
    check.positive(&format!("{at}.prediction.step"), prediction.step);
}

/// A lane's links, both ways.
struct LaneLinks<'a> {
    successors: BTreeSet<&'a str>,
    predecessors: BTreeSet<&'a str>,
}

impl Check {
    fn lane(&mut self, path: &str, id: &str, lanes: &BTreeMap<&str, LaneLinks<'_>>) -> bool {
        let known = lanes.contains_key(id);
        if !known {
            self.fail(path, format!("no lane {id:?} in road.lanes"));
        }
        known
    }
}

fn timing(check: &mut Check, timing: &Timing) {
    check.positive("timing.dt", timing.dt);
    check.non_negative("timing.duration", timing.duration);
    check.positive("timing.perception_rate", timing.perception_rate);
    check.positive("timing.eval_step", timing.eval_step);
    check.non_negative("timing.eval_horizon", timing.eval_horizon);
    if check.problems.is_empty() {
        let whole = |seconds: f64, unit: f64| whole_multiple(seconds, unit).is_some();
        if !whole(1.0 / timing.perception_rate, timing.dt) {
            check.fail(
                "timing.perception_rate",
                format!(
                    "a frame every {} s is not a whole number of {} s steps",
                    1.0 / timing.perception_rate,
                    timing.dt
                ),
            );
        }
        if !whole(timing.eval_step, timing.dt) {
            check.fail(
                "timing.eval_step",
                format!("{} s is not a whole number of {} s steps", timing.eval_step, timing.dt),
            );
        }
        if !whole(timing.eval_horizon, timing.eval_step) {
            check.fail(
                "timing.eval_horizon",
                format!(
                    "{} s is not a whole number of {} s evaluation steps",
                    timing.eval_horizon, timing.eval_step
                ),
            );
        }
    }
}

fn lidar(check: &mut Check, scenario: &Scenario) {
    let lidar = scenario.lidar;
    check.positive("lidar.range", lidar.range);
    check.non_negative("lidar.range_noise", lidar.range_noise);
    check.non_negative("lidar.range_noise_per_m", lidar.range_noise_per_m);
    check.non_negative("lidar.clutter", lidar.clutter);
    check.non_negative("lidar.dropout_per_m", lidar.dropout_per_m);
    if let Some(height) = lidar.mount.height {
        check.positive("lidar.mount.height", height);
    }
    if let Some(fade) = lidar.fade_range {
        check.positive("lidar.fade_range", fade);
    }
    if !(0.0 < lidar.lowest_beam && lidar.lowest_beam < std::f64::consts::FRAC_PI_2) {
        check.fail(
            "lidar.lowest_beam",
            format!(
                "must be in (0, pi/2) radians below the horizontal, found {}",
                lidar.lowest_beam
            ),
        );
    }
    if !(0.0 < lidar.resolution && lidar.resolution <= std::f64::consts::PI / 2.0) {
        check.fail(
            "lidar.resolution",
            format!("must be in (0, pi/2] radians, found {}", lidar.resolution),
        );
    }
    if !(0.0..1.0).contains(&lidar.dropout) {
        check.fail("lidar.dropout", format!("must be in [0, 1), found {}", lidar.dropout));
    }
    if lidar.rate <= 0.0 {
        check.fail("lidar.rate", format!("must be positive, found {}", lidar.rate));
    } else if scenario.timing.dt > 0.0
        && whole_multiple(1.0 / lidar.rate, scenario.timing.dt).is_none_or(|n| n == 0)
    {
        check.fail(
            "lidar.rate",
            format!(
                "a scan every {} s is not a whole number of {} s steps",
                1.0 / lidar.rate,
                scenario.timing.dt
            ),
        );
    }
}

fn road<'a>(check: &mut Check, scenario: &'a Scenario) -> BTreeMap<&'a str, LaneLinks<'a>> {
    let mut lanes: BTreeMap<&str, LaneLinks<'_>> = BTreeMap::new();
    if scenario.road.lanes.is_empty() {
        check.fail("road.lanes", "a road needs at least one lane");
    }
    for (idx, lane) in scenario.road.lanes.iter().enumerate() {
        let at = format!("road.lanes[{idx}]");
        let links = LaneLinks {
            successors: lane.successors.iter().map(String::as_str).collect(),
            predecessors: lane.predecessors.iter().map(String::as_str).collect(),
        };
        if lanes.insert(lane.id.as_str(), links).is_some() {
            check.fail(format!("{at}.id"), format!("duplicate lane id {:?}", lane.id));
        }
        check.positive(&format!("{at}.width"), lane.width);
        if lane.segments.is_empty() {
            check.fail(format!("{at}.segments"), "a lane needs at least one segment");
        }
        for (seg_idx, segment) in lane.segments.iter().enumerate() {
            let at = format!("{at}.segments[{seg_idx}]");
            match segment {
                Segment::Line(length) => check.positive(&format!("{at}.line"), *length),
                Segment::Arc(arc) => {
                    check.positive(&format!("{at}.arc.radius"), arc.radius);
                    if arc.angle == 0.0 {
                        check.fail(format!("{at}.arc.angle"), "an arc must turn (angle 0)");
                    }
                }
                Segment::Polyline(points) if points.is_empty() => {
                    check.fail(format!("{at}.polyline"), "a polyline needs at least one point")
                }
                Segment::Polyline(_) => {}
            }
        }
    }
    // Links must name lanes (checked after every id is known).
    for (idx, lane) in scenario.road.lanes.iter().enumerate() {
        for (field, ids) in [("successors", &lane.successors), ("predecessors", &lane.predecessors)]
        {
            for (link_idx, id) in ids.iter().enumerate() {
                check.lane(&format!("road.lanes[{idx}].{field}[{link_idx}]"), id, &lanes);
            }
        }
    }
    lanes
}

fn vehicle(check: &mut Check, at: &str, vehicle: &Vehicle) {
    for (field, value) in [
        ("length", vehicle.length),
        ("width", vehicle.width),
        ("front_rounding", vehicle.front_rounding),
        ("rear_rounding", vehicle.rear_rounding),
    ] {
        if let Some(value) = value {
            if field == "length" || field == "width" {
                check.positive(&format!("{at}.{field}"), value);
            } else {
                check.non_negative(&format!("{at}.{field}"), value);
            }
        }
    }
    if let Some(reflectivity) = vehicle.reflectivity
        && !(reflectivity > 0.0 && reflectivity <= 1.0)
    {
        check
            .fail(format!("{at}.reflectivity"), format!("must be in (0, 1], found {reflectivity}"));
    }
    if let Some(taper) = vehicle.taper
        && !(0.0..0.5).contains(&taper)
    {
        check.fail(format!("{at}.taper"), format!("must be in [0, 0.5), found {taper}"));
    }
}

fn drive(check: &mut Check, at: &str, drive: &Drive, lanes: &BTreeMap<&str, LaneLinks<'_>>) {
    if drive.route.is_empty() {
        check.fail(format!("{at}.route"), "a route needs at least one lane");
    }
    let mut known = true;
    for (idx, id) in drive.route.iter().enumerate() {
        known &= check.lane(&format!("{at}.route[{idx}]"), id, lanes);
    }
    if known {
        for (idx, pair) in drive.route.windows(2).enumerate() {
            let (from, to) = (pair[0].as_str(), pair[1].as_str());
            let linked =
                lanes[from].successors.contains(to) || lanes[to].predecessors.contains(from);
            if !linked {
                check.fail(
                    format!("{at}.route[{}]", idx + 1),
                    format!("lane {to:?} does not follow {from:?}: neither lists the other as successor or predecessor"),
                );
            }
        }
    }
    check.non_negative(&format!("{at}.s"), drive.s);
    check.non_negative(&format!("{at}.speed"), drive.speed);
    if let Some(limit) = drive.speed_limit {
        check.positive(&format!("{at}.speed_limit"), limit);
    }
    let limits = drive.limits;
    for (field, value) in [
        ("acceleration", limits.acceleration),
        ("deceleration", limits.deceleration),
        ("jerk", limits.jerk),
        ("lateral_velocity", limits.lateral_velocity),
        ("lateral_acceleration", limits.lateral_acceleration),
        ("lateral_jerk", limits.lateral_jerk),
    ] {
        check.positive(&format!("{at}.limits.{field}"), value);
    }
    for (idx, change) in drive.speed_changes.iter().enumerate() {
        check.non_negative(&format!("{at}.speed_changes[{idx}].at"), change.at);
        check.non_negative(&format!("{at}.speed_changes[{idx}].speed"), change.speed);
    }
    for (idx, stop) in drive.stops.iter().enumerate() {
        check.non_negative(&format!("{at}.stops[{idx}].at"), stop.at);
        if let Some(wait) = stop.wait {
            check.non_negative(&format!("{at}.stops[{idx}].wait"), wait);
        }
    }
    for (idx, change) in drive.lane_changes.iter().enumerate() {
        check.lane(&format!("{at}.lane_changes[{idx}].to"), &change.to, lanes);
        check.non_negative(&format!("{at}.lane_changes[{idx}].at"), change.at);
        check.positive(&format!("{at}.lane_changes[{idx}].duration"), change.duration);
    }
    if let Some(cycle) = drive.stop_and_go {
        check.positive(&format!("{at}.stop_and_go.go"), cycle.go);
        check.positive(&format!("{at}.stop_and_go.stop"), cycle.stop);
    }
}

fn behaviour(
    check: &mut Check,
    at: &str,
    behaviour: &Behaviour,
    lanes: &BTreeMap<&str, LaneLinks<'_>>,
    scenario: &Scenario,
) {
    match behaviour {
        Behaviour::Follow(d) | Behaviour::Oncoming(d) | Behaviour::Crossing(d) => {
            drive(check, &format!("{at}.{}", behaviour.name()), d, lanes)
        }
        Behaviour::LaneChange(d) | Behaviour::CutIn(d) => {
            let at = format!("{at}.{}", behaviour.name());
            drive(check, &at, d, lanes);
            if d.lane_changes.is_empty() {
                check.fail(format!("{at}.lane_changes"), "needs at least one lane change");
            }
            let ego_lanes: BTreeSet<&str> = scenario
                .ego
                .drive()
                .map_or(&[][..], |d| &d.route[..])
                .iter()
                .map(String::as_str)
                .collect();
            if matches!(behaviour, Behaviour::CutIn(_))
                && !d.lane_changes.iter().any(|change| ego_lanes.contains(change.to.as_str()))
            {
                check.fail(
                    format!("{at}.lane_changes"),
                    "a cut-in must change into a lane of the ego's route",
                );
            }
        }
        Behaviour::StopAndGo(d) => {
            let at = format!("{at}.stop-and-go");
            drive(check, &at, d, lanes);
            if d.stop_and_go.is_none() {
                check.fail(
                    format!("{at}.stop_and_go"),
                    "needs a cycle: stop_and_go = { go = .., stop = .. }",
                );
            }
        }
        Behaviour::Parked(parked) => {
            check.lane(&format!("{at}.parked.lane"), &parked.lane, lanes);
            check.non_negative(&format!("{at}.parked.s"), parked.s);
        }
        Behaviour::Trajectory(t) => trajectory(check, &format!("{at}.trajectory.samples"), t),
    }
}

fn trajectory(check: &mut Check, at: &str, trajectory: &crate::actor::Trajectory) {
    if trajectory.samples.is_empty() {
        check.fail(at, "a trajectory needs at least one sample");
    }
    for (idx, pair) in trajectory.samples.windows(2).enumerate() {
        if pair[1][0] <= pair[0][0] {
            check.fail(
                format!("{at}[{}][0]", idx + 1),
                format!("times must increase: {} after {}", pair[1][0], pair[0][0]),
            );
        }
    }
}
