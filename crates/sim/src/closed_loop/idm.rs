//! The intelligent driver model (Treiber et al.), which the ego's planner and its followers
//! drive by.

use egolab_scenario::Idm;

/// The intelligent driver model's acceleration at speed `v` (desired `v0`), with a leader
/// `gap` metres ahead moving at `leader_v` (`None`: a free road).
pub fn idm_accel(idm: &Idm, v: f64, v0: f64, leader: Option<(f64, f64)>) -> f64 {
    let free = 1.0 - (v / v0.max(1e-9)).powi(4);
    let interaction = leader.map_or(0.0, |(gap, leader_v)| {
        let dv = v - leader_v;
        let wanted = idm.min_gap
            + (v * idm.time_gap + v * dv / (2.0 * (idm.max_accel * idm.comfort_decel).sqrt()))
                .max(0.0);
        (wanted / gap.max(0.1)).powi(2)
    });
    idm.max_accel * (free - interaction)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idm_accelerates_on_a_free_road_and_brakes_behind_a_close_leader() {
        let idm = Idm { time_gap: 1.5, min_gap: 2.0, max_accel: 1.5, comfort_decel: 2.0 };
        // Standing, free road: a_max. At the desired speed: 0.
        assert_eq!(idm_accel(&idm, 0.0, 20.0, None), 1.5);
        assert!(idm_accel(&idm, 20.0, 20.0, None).abs() < 1e-12);
        // v = 10, v0 = 20, a leader 30 m ahead at 10 m/s: s* = 2 + 10 * 1.5 = 17, so
        // a = 1.5 (1 - 0.5^4 - (17 / 30)^2) = 1.5 * 0.6163889 = 0.9245833.
        let a = idm_accel(&idm, 10.0, 20.0, Some((30.0, 10.0)));
        assert!((a - 0.924_583_333_333).abs() < 1e-9, "{a}");
        // Closing at 10 m/s on a standing car 10 m ahead: s* = 2 + 15 + 100 / (2 sqrt 3)
        // = 45.8675, a = 1.5 (1 - 0.0625 - 21.0383) = -30.15: brake (hard).
        let a = idm_accel(&idm, 10.0, 20.0, Some((10.0, 0.0)));
        assert!((a - -30.1512).abs() < 1e-3, "{a}");
    }
}
