//! The checks serde cannot make: signs and sizes, ids and links, consistent times.
//!
//! Geometry that needs the road built (a route's lanes meeting end to start, a path leaving the
//! road, a stop that cannot be made) is checked by the simulator, which reports it with a
//! field path the same way.

mod detector;
mod expect;
mod scenario;

pub(crate) use detector::detector;
pub(crate) use expect::expectations;
pub(crate) use scenario::validate;

use crate::error::FieldProblem;

/// The problems found so far, each at its field path.
#[derive(Default)]
struct Check {
    problems: Vec<FieldProblem>,
}

impl Check {
    fn fail(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.problems.push(FieldProblem::new(path, message));
    }

    fn positive(&mut self, path: &str, value: f64) {
        if value <= 0.0 {
            self.fail(path, format!("must be positive, found {value}"));
        }
    }

    fn non_negative(&mut self, path: &str, value: f64) {
        if value < 0.0 {
            self.fail(path, format!("must not be negative, found {value}"));
        }
    }
}

/// `seconds / unit` when it is a whole number to within 1e-9 relative, as `0.1 / 0.05` is
/// (floating-point division gives 2.0000000000000004 for some such pairs).
pub fn whole_multiple(seconds: f64, unit: f64) -> Option<u64> {
    let ratio = seconds / unit;
    let rounded = ratio.round();
    ((ratio - rounded).abs() <= 1e-9 * rounded.max(1.0) && rounded >= 0.0).then_some(rounded as u64)
}
