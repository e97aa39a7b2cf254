//! The speed plan along a path: jerk-limited pieces computed by Ruckig (rsruckig, the pure-Rust
//! port; it has `min_velocity`, which keeps vehicles from reversing).
//!
//! A plan is a list of pieces, each a time-optimal Ruckig trajectory from the state the
//! previous one reached when it was replaced: a new cruise speed (velocity control), a stop at
//! a line (position control with the cruise speed as the speed limit, so the vehicle keeps
//! its speed and brakes as late as its limits allow), driving off after a stop, and the
//! braking and driving off of a stop-and-go cycle. Planned once, evaluated at any time: no
//! state is integrated while the world steps.

use egolab_scenario::FieldProblem;
use egolab_scenario::{Drive, Limits};
use rsruckig::prelude::*;

/// Position, speed, acceleration and jerk along the path at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Arc length of the reference point, metres.
    pub s: f64,
    /// m/s.
    pub v: f64,
    /// m/s^2.
    pub a: f64,
    /// m/s^3.
    pub j: f64,
}

/// A planned speed profile.
#[derive(Clone, Debug)]
pub struct SpeedPlan {
    /// Each piece with its start time, in time order.
    pieces: Vec<(f64, Trajectory<1>)>,
}

enum Command {
    Cruise(f64),
    Stop { line: f64, wait: Option<f64>, field: String },
    Resume,
    Brake,
    Go,
}

impl SpeedPlan {
    /// The plan of `drive` for a reference point starting at `s0`, until `horizon` seconds;
    /// `front` is how far the vehicle's front is ahead of the reference point (stops are
    /// for the front). `field` names the drive in errors.
    pub fn new(
        drive: &Drive,
        s0: f64,
        front: f64,
        horizon: f64,
        field: &str,
    ) -> Result<SpeedPlan, FieldProblem> {
        let limits = drive.limits;
        let top = drive.top_speed();
        let mut cruise = drive.speed.min(top);
        let mut events: Vec<(f64, usize, Command)> = Vec::new();
        for change in &drive.speed_changes {
            events.push((change.at, events.len(), Command::Cruise(change.speed.min(top))));
        }
        for (idx, stop) in drive.stops.iter().enumerate() {
            let field = format!("{field}.stops[{idx}].s");
            events.push((
                stop.at,
                events.len(),
                Command::Stop { line: stop.s - front, wait: stop.wait, field },
            ));
        }
        if let Some(cycle) = drive.stop_and_go {
            let mut t = cycle.go;
            while t < horizon {
                events.push((t, events.len(), Command::Brake));
                events.push((t + cycle.stop, events.len(), Command::Go));
                t += cycle.go + cycle.stop;
            }
        }
        let start = State { s: s0, v: drive.speed, a: 0.0, j: 0.0 };
        let mut plan =
            SpeedPlan { pieces: vec![(0.0, velocity(start, cruise, top, &limits, field)?)] };
        // Until when a stop holds the vehicle (infinite: for good).
        let mut held_until: Option<f64> = None;
        while let Some(next) = events
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1.0, a.1.1).partial_cmp(&(b.1.0, b.1.1)).expect("finite times"))
            .map(|(idx, _)| idx)
        {
            let (at, _, command) = events.swap_remove(next);
            if at > horizon {
                break;
            }
            let state = plan.at(at);
            let held = held_until.is_some_and(|until| at < until);
            let piece = match command {
                Command::Cruise(speed) => {
                    cruise = speed;
                    (!held).then(|| velocity(state, cruise, top, &limits, field)).transpose()?
                }
                Command::Brake if !held => Some(velocity(state, 0.0, top, &limits, field)?),
                Command::Go if !held => Some(velocity(state, cruise, top, &limits, field)?),
                Command::Brake | Command::Go => None,
                Command::Resume => {
                    held_until = None;
                    Some(velocity(state, cruise, top, &limits, field)?)
                }
                Command::Stop { line, wait, field } => {
                    let piece = stop(state, line, cruise.max(state.v), &limits, &field, at)?;
                    let stopped = at + piece.get_duration();
                    held_until = Some(wait.map_or(f64::INFINITY, |wait| stopped + wait));
                    if let Some(wait) = wait {
                        events.push((stopped + wait, usize::MAX, Command::Resume));
                    }
                    Some(piece)
                }
            };
            if let Some(piece) = piece {
                plan.pieces.push((at, piece));
            }
        }
        Ok(plan)
    }

    /// Closed loop: from `at` on (no earlier than the last piece's start), reach `speed` by
    /// velocity control within `limits`, no faster than `top`. Limits the state already
    /// exceeds (braking harder than `limits` allow) are widened to it, so the command exists.
    pub fn command(
        &mut self,
        at: f64,
        speed: f64,
        top: f64,
        limits: &Limits,
    ) -> Result<(), FieldProblem> {
        let state = self.at(at);
        let mut limits = *limits;
        limits.deceleration = limits.deceleration.max(-state.a);
        limits.acceleration = limits.acceleration.max(state.a);
        let piece = velocity(state, speed.clamp(0.0, top), top, &limits, "ego.planner")?;
        let start = self.pieces.last().map_or(at, |(start, _)| start.max(at));
        self.pieces.push((start, piece));
        Ok(())
    }

    /// The state at time `t` (seconds from the start).
    pub fn at(&self, t: f64) -> State {
        let idx = self.pieces.partition_point(|(start, _)| *start <= t).saturating_sub(1);
        let (start, trajectory) = &self.pieces[idx];
        let mut section = None;
        let mut p = DataArrayOrVec::Stack([0.0]);
        let mut v = DataArrayOrVec::Stack([0.0]);
        let mut a = DataArrayOrVec::Stack([0.0]);
        let mut j = DataArrayOrVec::Stack([0.0]);
        trajectory.at_time(
            (t - start).max(0.0),
            &mut Some(&mut p),
            &mut Some(&mut v),
            &mut Some(&mut a),
            &mut Some(&mut j),
            &mut section,
        );
        State { s: p[0], v: v[0].max(0.0), a: a[0], j: j[0] }
    }
}

/// Below this speed, m/s, a vehicle braking too hard to ease off is taken as standing.
const STANDING: f64 = 0.5;

fn input(state: State, limits: &Limits, top: f64) -> InputParameter<1> {
    let mut input = InputParameter::new(None);
    input.current_position[0] = state.s;
    input.current_velocity[0] = state.v;
    input.current_acceleration[0] = state.a;
    input.max_velocity[0] = top.max(state.v);
    input.max_acceleration[0] = limits.acceleration;
    input.min_acceleration = Some(DataArrayOrVec::Stack([-limits.deceleration]));
    input.max_jerk[0] = limits.jerk;
    input.min_velocity = Some(DataArrayOrVec::Stack([0.0]));
    input
}

fn calculate(input: &InputParameter<1>, field: &str) -> Result<Trajectory<1>, FieldProblem> {
    let mut ruckig = Ruckig::<1, ThrowErrorHandler>::new(None, 0.01);
    let mut trajectory = Trajectory::new(None);
    ruckig.calculate(input, &mut trajectory).map_err(|err| {
        FieldProblem::new(field, format!("no jerk-limited motion meets these limits ({err})"))
    })?;
    Ok(trajectory)
}

/// Velocity control from `state` to `speed`, arriving with zero acceleration.
///
/// A vehicle braking too hard to ease off within the jerk limit before it stands (speed
/// under `a^2 / 2j`: a comfortable command right after an emergency's braking) would be
/// carried by Ruckig's velocity control, which does not hold `min_velocity`, through zero
/// and backwards (the closed-loop ego rolled metres back, replanned every frame from a
/// speed floored at 0). So the jerk limit is widened to `a^2 / 2v`, which eases the
/// braking off exactly as it stands, as the deceleration limit is widened to a state beyond
/// it; below [`STANDING`] it is taken as standing where it is (its brakes stop it; short of
/// Ruckig's stop by at most `v^2 / 2|a|`, 1.6 cm at 8 m/s^2).
fn velocity(
    state: State,
    speed: f64,
    top: f64,
    limits: &Limits,
    field: &str,
) -> Result<Trajectory<1>, FieldProblem> {
    let mut limits = *limits;
    let late = state.a < 0.0 && state.v <= state.a * state.a / (2.0 * limits.jerk);
    let state = if late && state.v < STANDING {
        State { v: 0.0, a: 0.0, ..state }
    } else {
        if late {
            limits.jerk = state.a * state.a / (2.0 * state.v);
        }
        state
    };
    let limits = &limits;
    let mut input = input(state, limits, top);
    input.control_interface = ControlInterface::Velocity;
    input.target_velocity[0] = speed;
    calculate(&input, field)
}

/// Position control from `state` to rest at `line`, no faster than `top`.
fn stop(
    state: State,
    line: f64,
    top: f64,
    limits: &Limits,
    field: &str,
    at: f64,
) -> Result<Trajectory<1>, FieldProblem> {
    // The shortest stop from here: braking at once. A line nearer than that cannot be held.
    let braking = velocity(state, 0.0, top, limits, field)?;
    let mut end = DataArrayOrVec::Stack([0.0]);
    braking.at_time(
        braking.get_duration(),
        &mut Some(&mut end),
        &mut None,
        &mut None,
        &mut None,
        &mut None,
    );
    if end[0] > line + 1e-9 {
        return Err(FieldProblem::new(
            field,
            format!(
                "cannot stop by this line: at t = {at} s the vehicle needs {:.2} m to stop and the line is {:.2} m ahead",
                end[0] - state.s,
                line - state.s
            ),
        ));
    }
    let mut input = input(state, limits, top);
    input.target_position[0] = line;
    calculate(&input, field)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trajectory's position every 10 ms over its duration.
    fn positions(trajectory: &Trajectory<1>) -> Vec<f64> {
        let steps = (trajectory.get_duration() / 0.01).ceil() as usize;
        (0..=steps)
            .map(|k| {
                let mut p = DataArrayOrVec::Stack([0.0]);
                let t = (k as f64 * 0.01).min(trajectory.get_duration());
                trajectory.at_time(
                    t,
                    &mut Some(&mut p),
                    &mut None,
                    &mut None,
                    &mut None,
                    &mut None,
                );
                p[0]
            })
            .collect()
    }

    #[test]
    fn braking_too_hard_to_ease_off_never_rolls_back() {
        // 0.3 m/s at 8 m/s^2 with a 30 m/s^3 jerk limit: easing off takes 8 / 30 = 0.27 s,
        // in which the speed falls by 8^2 / 60 = 1.07 m/s, more than it has; under 0.5 m/s it
        // stands where it is, and the plan to 0 never moves it.
        let limits = Limits { deceleration: 8.0, jerk: 30.0, ..Limits::default() };
        let state = State { s: 5.0, v: 0.3, a: -8.0, j: 0.0 };
        let stop = velocity(state, 0.0, 10.0, &limits, "test").unwrap();
        assert!(positions(&stop).iter().all(|&p| (p - 5.0).abs() < 1e-9));
        // Driving off again from there moves only forwards.
        let go = velocity(state, 3.0, 10.0, &limits, "test").unwrap();
        assert!(positions(&go).windows(2).all(|w| w[1] >= w[0] - 1e-12));
        // At 0.8 m/s the jerk is widened to 64 / 1.6 = 40 m/s^3: it eases off as it stands,
        // after 8 / 40 = 0.2 s and 0.8 x 0.2 / 3 = 0.053 m (the speed falls as a parabola).
        let state = State { v: 0.8, ..state };
        let stop = velocity(state, 0.0, 10.0, &limits, "test").unwrap();
        let p = positions(&stop);
        assert!(p.windows(2).all(|w| w[1] >= w[0] - 1e-12));
        assert!((p.last().unwrap() - 5.0 - 0.8 * 0.2 / 3.0).abs() < 1e-6, "{:?}", p.last());
        // A comfortable command (jerk 2 m/s^3) right after an emergency's 8 m/s^2 at 9 m/s
        // (easing off at 2 m/s^3 would need 16 m/s): widened to 64 / 18 = 3.6 m/s^3, it
        // stands after 2.25 s and 9 x 2.25 / 3 = 6.75 m, never backwards.
        let comfort = Limits { deceleration: 3.0, jerk: 2.0, ..Limits::default() };
        let state = State { v: 9.0, ..state };
        let stop = velocity(state, 0.0, 10.0, &comfort, "test").unwrap();
        let p = positions(&stop);
        assert!(p.windows(2).all(|w| w[1] >= w[0] - 1e-12));
        assert!((p.last().unwrap() - 5.0 - 6.75).abs() < 1e-6, "{:?}", p.last());
    }
}
