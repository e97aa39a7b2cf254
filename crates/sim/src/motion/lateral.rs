//! The lateral plan of lane changes: rest-to-rest offset changes, jerk-limited by Ruckig with a
//! minimum duration, so a change scripted to take 3 s takes exactly 3 s when the limits allow
//! it (and is refused when they do not).

use egolab_scenario::FieldProblem;
use egolab_scenario::Limits;
use rsruckig::prelude::*;

/// One scripted change of lateral offset.
#[derive(Clone, Debug)]
pub struct OffsetChange {
    /// When it begins, seconds.
    pub at: f64,
    /// How long it takes, seconds.
    pub duration: f64,
    /// The offset reached, metres (left positive).
    pub to: f64,
    /// The lane change in the scenario, for errors.
    pub field: String,
}

/// A lateral offset over time: constant between changes.
#[derive(Clone, Debug)]
pub struct LateralPlan {
    initial: f64,
    changes: Vec<(f64, Trajectory<1>)>,
}

impl LateralPlan {
    /// A plan that starts at `initial` and makes `changes` (in time order, not overlapping).
    pub fn new(
        initial: f64,
        changes: &[OffsetChange],
        limits: &Limits,
    ) -> Result<LateralPlan, FieldProblem> {
        let mut plan = LateralPlan { initial, changes: Vec::new() };
        let mut free_from = 0.0;
        for change in changes {
            if change.at < free_from {
                return Err(FieldProblem::new(
                    format!("{}.at", change.field),
                    format!(
                        "starts at {} s, before the previous lane change ends ({free_from} s)",
                        change.at
                    ),
                ));
            }
            let mut input = InputParameter::new(None);
            input.current_position[0] = plan.at(change.at).0;
            input.target_position[0] = change.to;
            input.max_velocity[0] = limits.lateral_velocity;
            input.max_acceleration[0] = limits.lateral_acceleration;
            input.max_jerk[0] = limits.lateral_jerk;
            input.minimum_duration = Some(change.duration);
            let mut trajectory = Trajectory::new(None);
            Ruckig::<1, ThrowErrorHandler>::new(None, 0.01)
                .calculate(&input, &mut trajectory)
                .map_err(|err| {
                    FieldProblem::new(
                        &change.field,
                        format!("no jerk-limited lane change meets the limits ({err})"),
                    )
                })?;
            let needed = trajectory.get_duration();
            if needed > change.duration + 1e-9 {
                return Err(FieldProblem::new(
                    format!("{}.duration", change.field),
                    format!(
                        "a {:.2} m lane change needs {needed:.2} s within the lateral limits, not {} s",
                        (change.to - input.current_position[0]).abs(),
                        change.duration
                    ),
                ));
            }
            free_from = change.at + needed;
            plan.changes.push((change.at, trajectory));
        }
        Ok(plan)
    }

    /// Closed loop: from `at` on (no earlier than the last change's start), move to offset
    /// `to` from the state there, within the lateral `limits` (widened to a state that already
    /// exceeds them), and stay.
    pub fn command(&mut self, at: f64, to: f64, limits: &Limits) -> Result<(), FieldProblem> {
        let (p, v, a) = self.state(at);
        let mut input = InputParameter::new(None);
        input.current_position[0] = p;
        input.current_velocity[0] = v;
        input.current_acceleration[0] = a;
        input.target_position[0] = to;
        input.max_velocity[0] = limits.lateral_velocity.max(v.abs());
        input.max_acceleration[0] = limits.lateral_acceleration.max(a.abs());
        input.max_jerk[0] = limits.lateral_jerk;
        let mut trajectory = Trajectory::new(None);
        Ruckig::<1, ThrowErrorHandler>::new(None, 0.01)
            .calculate(&input, &mut trajectory)
            .map_err(|err| {
                FieldProblem::new("ego.planner", format!("no jerk-limited nudge ({err})"))
            })?;
        let start = self.changes.last().map_or(at, |(start, _)| start.max(at));
        self.changes.push((start, trajectory));
        Ok(())
    }

    /// The offset, its rate and its acceleration at time `t`.
    pub fn state(&self, t: f64) -> (f64, f64, f64) {
        let idx = self.changes.partition_point(|(start, _)| *start <= t);
        if idx == 0 {
            return (self.initial, 0.0, 0.0);
        }
        let (start, trajectory) = &self.changes[idx - 1];
        let mut p = DataArrayOrVec::Stack([0.0]);
        let mut v = DataArrayOrVec::Stack([0.0]);
        let mut a = DataArrayOrVec::Stack([0.0]);
        trajectory.at_time(
            t - start,
            &mut Some(&mut p),
            &mut Some(&mut v),
            &mut Some(&mut a),
            &mut None,
            &mut None,
        );
        (p[0], v[0], a[0])
    }

    /// The offset and its rate at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let (offset, rate, _) = self.state(t);
        (offset, rate)
    }
}
